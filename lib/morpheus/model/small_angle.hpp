// sin and cos of a small angle without a libm call, for the right-hand sides' angle additions.
#pragma once

#include <cmath>

namespace morpheus {

// sin and cos of a, exact to rounding: Taylor series in Horner form, and std::sin/std::cos beyond
// |a| = 0.25. tests/test_actuator_flow.cpp checks both tiers densely.
//  - |a| <= 1/64 (a servo's step within one tick): to a^7 (sin) and a^6 (cos). With x = a^2 <=
//    2^-12 the first omitted terms relative to the result are x^4/9! < 1e-20 and x^4/8! < 9e-20.
//  - |a| <= 0.25: to a^13 and a^14; the first omitted terms, a^15/15! < 7e-22 and a^16/16! <
//    2e-23, are below rounding.
inline void sinCosSmall(double a, double& s, double& c) {
  const double abs_a = std::abs(a);
  if (abs_a > 0.25) {
    s = std::sin(a);
    c = std::cos(a);
    return;
  }
  const double x = a * a;
  if (abs_a <= 1.0 / 64) {
    s = a * (1.0 + x * (-1.0 / 6 + x * (1.0 / 120 + x * (-1.0 / 5040))));
    c = 1.0 + x * (-0.5 + x * (1.0 / 24 + x * (-1.0 / 720)));
    return;
  }
  s = a * (1.0 + x * (-1.0 / 6 + x * (1.0 / 120 + x * (-1.0 / 5040 + x * (1.0 / 362880 + x * (-1.0 / 39916800 + x * (1.0 / 6227020800)))))));
  c = 1.0 + x * (-0.5 + x * (1.0 / 24 + x * (-1.0 / 720 + x * (1.0 / 40320 + x * (-1.0 / 3628800 + x * (1.0 / 479001600 + x * (-1.0 / 87178291200)))))));
}

}  // namespace morpheus
