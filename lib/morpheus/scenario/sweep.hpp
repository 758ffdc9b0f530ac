// A scenario's `sweep:` (README "Batch runs and sweeps", docs/batch.md): parameters over paths
// that `--set` accepts, each a grid of values or a seeded random draw. Read by sweep_yaml.cpp at
// scenario load; expanded into runs by batch/sweep_expand.hpp.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace morpheus {

struct SweepParameter {
  enum class Kind { kValues, kUniform, kLogUniform, kNormal };
  std::string path;  // as --set takes it ("vehicle.mass", "controller.gains.kp")
  std::string where; // file:line:column of the parameter's key, for messages
  Kind kind = Kind::kValues;
  // true: every value or draw is a factor on the scenario's nominal value at `path` (a number, or
  // every element of a numeric sequence: a vector or a matrix).
  bool scale = false;
  std::vector<std::string> values;  // kValues: each value as YAML text (flow style), as --set takes it
  std::vector<double> factors;      // kValues with scale: the factors
  double lo = -INFINITY, hi = INFINITY;  // kUniform / kLogUniform: the range; kNormal: optional bounds
  double mean = 0.0, stddev = 1.0;       // kNormal
  // The nominal value (scale only): its numbers row by row and its shape (rank 0 a number, 1 a
  // sequence of `cols`, 2 `rows` sequences of `cols`).
  std::vector<double> nominal;
  int rank = 0, rows = 1, cols = 1;

  bool grid() const { return kind == Kind::kValues; }
  std::size_t gridSize() const { return scale ? factors.size() : values.size(); }
};

struct SweepSpec {
  std::uint64_t seed = 0;  // default: the scenario's seed
  long count = 1;          // random draws per grid point (1 when there is no random parameter)
  std::vector<SweepParameter> parameters;  // in file order
  bool empty() const { return parameters.empty(); }
  bool hasRandom() const {
    for (const SweepParameter& p : parameters) {
      if (!p.grid()) return true;
    }
    return false;
  }
};

}  // namespace morpheus
