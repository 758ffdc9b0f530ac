// sin and cos of a small angle without a libm call, for the right-hand sides' angle additions.
#pragma once

#include <cmath>

namespace morpheus {

// sin and cos of a, exact to rounding: Taylor series in Horner form to a^13 (sin) and a^14 (cos)
// for |a| <= 0.25 (the first omitted terms, a^15/15! < 7e-22 and a^16/16! < 2e-23, are below
// rounding), and std::sin/std::cos beyond. tests/test_actuator_flow.cpp checks it densely.
inline void sinCosSmall(double a, double& s, double& c) {
  if (std::abs(a) > 0.25) {
    s = std::sin(a);
    c = std::cos(a);
    return;
  }
  const double x = a * a;
  s = a * (1.0 + x * (-1.0 / 6 + x * (1.0 / 120 + x * (-1.0 / 5040 + x * (1.0 / 362880 + x * (-1.0 / 39916800 + x * (1.0 / 6227020800)))))));
  c = 1.0 + x * (-0.5 + x * (1.0 / 24 + x * (-1.0 / 720 + x * (1.0 / 40320 + x * (-1.0 / 3628800 + x * (1.0 / 479001600 + x * (-1.0 / 87178291200)))))));
}

}  // namespace morpheus
