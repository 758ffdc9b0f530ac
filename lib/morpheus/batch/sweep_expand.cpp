#include "morpheus/batch/sweep_expand.hpp"

#include <cmath>
#include <stdexcept>

#include "morpheus/io/yaml_reader.hpp"

namespace morpheus {

std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double sweepUniform(std::uint64_t seed, std::uint64_t run, std::uint64_t parameter) {
  // Chained: each input passes through the full mixing function before the next is folded in.
  const std::uint64_t h = splitMix64(splitMix64(splitMix64(seed) ^ run) ^ (parameter + 0x632BE59BD9B4E019ull));
  // The top 53 bits, centred in their cell: (k + 1/2) 2^-53, never 0 or 1.
  return (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
}

double normalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double normalQuantile(double p) {
  if (!(p > 0.0 && p < 1.0)) throw std::domain_error("normalQuantile: p outside (0, 1)");
  // Acklam's rational approximation (relative error < 1.2e-9), then one Halley step on
  // normalCdf(x) - p, which brings it to double precision.
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01,  -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double p_low = 0.02425;
  double x = 0.0;
  if (p < p_low || p > 1.0 - p_low) {
    const double q = std::sqrt(-2.0 * std::log(p < p_low ? p : 1.0 - p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    if (p > 1.0 - p_low) x = -x;
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  const double e = normalCdf(x) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(x * x / 2.0);
  return x - u / (1.0 + x * u / 2.0);
}

long sweepRunCount(const SweepSpec& spec) {
  if (spec.empty()) return 1;
  long n = spec.hasRandom() ? spec.count : 1;
  for (const SweepParameter& p : spec.parameters) {
    if (p.grid()) n *= static_cast<long>(p.gridSize());
  }
  return n;
}

double sweepDraw(const SweepParameter& p, std::uint64_t seed, long i, std::size_t index) {
  const double u = sweepUniform(seed, static_cast<std::uint64_t>(i), index);
  switch (p.kind) {
    case SweepParameter::Kind::kUniform:
      return p.lo + (p.hi - p.lo) * u;
    case SweepParameter::Kind::kLogUniform:
      return std::exp(std::log(p.lo) + (std::log(p.hi) - std::log(p.lo)) * u);
    case SweepParameter::Kind::kNormal: {
      // Truncated to [lo, hi] by inverse CDF on the kept probability range (no rejection loop).
      const double f_lo = std::isfinite(p.lo) ? normalCdf((p.lo - p.mean) / p.stddev) : 0.0;
      const double f_hi = std::isfinite(p.hi) ? normalCdf((p.hi - p.mean) / p.stddev) : 1.0;
      const double q = f_lo + (f_hi - f_lo) * u;
      double x = p.mean + p.stddev * normalQuantile(std::min(std::max(q, 0x1.0p-1074), 1.0 - 0x1.0p-53));
      // Rounding at the ends may step a hair outside the bounds; they are hard bounds.
      if (x < p.lo) x = p.lo;
      if (x > p.hi) x = p.hi;
      return x;
    }
    case SweepParameter::Kind::kValues:
      break;
  }
  throw std::logic_error("sweepDraw: a grid parameter");
}

namespace {

// The nominal value scaled by f, as YAML text: a number, [a, b, c] or [[..], [..]].
std::string scaledText(const SweepParameter& p, double f) {
  if (p.rank == 0) return formatNumber(p.nominal[0] * f);
  std::string text = "[";
  for (int r = 0; r < p.rows; ++r) {
    if (p.rank == 2) text += r == 0 ? "[" : ", [";
    for (int c = 0; c < p.cols; ++c) {
      text += (c == 0 ? "" : ", ") + formatNumber(p.nominal[static_cast<std::size_t>(r) * static_cast<std::size_t>(p.cols) + static_cast<std::size_t>(c)] * f);
    }
    if (p.rank == 2) text += "]";
  }
  return text + "]";
}

SweepValue valueOf(const SweepParameter& p, double x) {
  SweepValue v;
  v.column = p.scale ? "scale:" + p.path : p.path;
  v.number = x;
  v.text = p.scale ? scaledText(p, x) : formatNumber(x);
  return v;
}

}  // namespace

std::vector<SweepValue> sweepPoint(const SweepSpec& spec, long i) {
  const long n = sweepRunCount(spec);
  if (i < 0 || i >= n) throw std::out_of_range("sweepPoint: run index outside the sweep");
  long grid = i / (spec.hasRandom() ? spec.count : 1);
  // Mixed radix, the last grid parameter fastest: peel the digits from the end.
  std::vector<long> digit(spec.parameters.size(), 0);
  for (std::size_t k = spec.parameters.size(); k-- > 0;) {
    const SweepParameter& p = spec.parameters[k];
    if (!p.grid()) continue;
    const long size = static_cast<long>(p.gridSize());
    digit[k] = grid % size;
    grid /= size;
  }
  std::vector<SweepValue> out;
  for (std::size_t k = 0; k < spec.parameters.size(); ++k) {
    const SweepParameter& p = spec.parameters[k];
    SweepValue v;
    if (!p.grid()) {
      v = valueOf(p, sweepDraw(p, spec.seed, i, k));
    } else if (p.scale) {
      v = valueOf(p, p.factors[static_cast<std::size_t>(digit[k])]);
    } else {
      v.column = p.path;
      v.text = p.values[static_cast<std::size_t>(digit[k])];
      char* end = nullptr;
      v.number = std::strtod(v.text.c_str(), &end);
      v.numeric = !v.text.empty() && end == v.text.c_str() + v.text.size() && std::isfinite(v.number);
    }
    v.set = p.path + "=" + v.text;
    out.push_back(std::move(v));
  }
  return out;
}

Interval wilsonInterval(long k, long n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  // At k = 0 and k = n one bound is exactly 0 or 1 (centre - half cancels to it up to rounding).
  return {k == 0 ? 0.0 : std::max(0.0, centre - half), k == n ? 1.0 : std::min(1.0, centre + half)};
}

}  // namespace morpheus
