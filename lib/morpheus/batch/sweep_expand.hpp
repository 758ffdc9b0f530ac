// Expanding a scenario's sweep into runs (docs/batch.md "Sweeps"). Run i's parameters depend only
// on (seed, i): every random draw comes from a counter-based generator (SplitMix64 of a hash of
// seed, i and the parameter's index), never from a stream, so a shard computes run i alone and
// gets what the whole list would give. The distributions are this file's own (inverse CDF):
// std:: distributions are implementation-defined.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "morpheus/scenario/sweep.hpp"

namespace morpheus {

// SplitMix64's output function (Steele, Lea, Flood 2014) of x.
std::uint64_t splitMix64(std::uint64_t x);
// A uniform number in the open interval (0, 1), from (seed, run, parameter) alone.
double sweepUniform(std::uint64_t seed, std::uint64_t run, std::uint64_t parameter);
// The standard normal CDF and its inverse (p in (0, 1); |error| < 1e-15 after the refinement).
double normalCdf(double z);
double normalQuantile(double p);

// One parameter's value in one run.
struct SweepValue {
  std::string column;   // batch.csv column: the path, or "scale:PATH" for a scale parameter
  double number = 0.0;  // the value (or factor) when numeric
  bool numeric = true;
  std::string text;     // the value as --set takes it (a YAML scalar or flow sequence)
  std::string set;      // "PATH=TEXT"
};

// The number of runs: the product of the grid sizes times count (when a parameter is random).
long sweepRunCount(const SweepSpec& spec);
// Run i's values, one per parameter in the spec's order. The grid's first parameter varies
// slowest; run i is grid point i / count, draw i (the draws depend on the global i).
std::vector<SweepValue> sweepPoint(const SweepSpec& spec, long i);
// The draw of parameter `index` (random kinds) for run i: the value, or the factor with scale.
double sweepDraw(const SweepParameter& p, std::uint64_t seed, long i, std::size_t index);

// Wilson score interval for k successes in n trials at z (1.96: 95 %).
struct Interval {
  double lo = 0.0, hi = 1.0;
};
Interval wilsonInterval(long k, long n, double z = 1.959963984540054);

}  // namespace morpheus
