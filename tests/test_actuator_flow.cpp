// ActuatorFlow (closed-form first-order actuators over one tick) and the reduced body dynamics
// (total angular momentum L_B = J w_B + h_B in place of w_B) against independent references:
// fine RK4 of the actuator ODEs, the ODE right-hand side itself, std::sin/std::cos, the full
// right-hand side rhs() with a finite-difference dh/dt, and RK4 on the full 37-state system.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "morpheus/model/actuator_flow.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/integrate/integrator.hpp"
namespace test_actuator_flow {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Non-diagonal inertia (symmetric, positive definite, principal moments about 0.049, 0.061 and
// 0.100 kg m^2: triangle inequality holds) and arms off the x-y plane (lz != 0), unequal.
VehicleParams skewedParams() {
  VehicleParams p;
  p.inertia << 0.06, 0.004, -0.003, 0.004, 0.05, 0.002, -0.003, 0.002, 0.1;
  p.arm_positions = {Eigen::Vector3d(0.21, 0.19, 0.03), Eigen::Vector3d(0.2, -0.22, -0.02),
                     Eigen::Vector3d(-0.18, -0.2, 0.04), Eigen::Vector3d(-0.22, 0.21, -0.01)};
  return p;
}

double uniform(std::mt19937& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }

// Servo step categories, each exercising one branch of the closed form over an interval T.
enum StepKind {
  kSmall,        // |c - a0| < r T_s: exponential from the start
  kLimitEnds,    // rate-limited segment ends inside (0, T)
  kLimitLonger,  // rate-limited segment lasts longer than T
  kTiny,         // |c - a0| ~ 1e-9 .. 1e-6
  kZero,         // c == a0
  kNumKinds
};

// A random actuator start state in x (body entries random too) and a command whose servo
// channel k gets step kind (kind0 + k) % kNumKinds over an interval T.
void randomActuatorCase(std::mt19937& rng, const ServoParams& sv, double T, int kind0, StateVector& x,
                        ActuatorCommand& cmd) {
  x.setZero();
  for (int k = 0; k < idx::kW + 3; ++k) x[k] = uniform(rng, -1, 1);
  x.segment<4>(idx::kQ).normalize();
  const double r = sv.rate_max, knee = sv.rate_max * sv.time_constant;
  for (int k = 0; k < kNumServos; ++k) {
    const double a0 = uniform(rng, -1.2, 1.2);
    const double s = uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
    double d0 = 0.0;
    switch ((kind0 + k) % kNumKinds) {
      case kSmall: d0 = uniform(rng, -0.95, 0.95) * knee; break;
      case kLimitEnds: d0 = s * (knee + r * T * uniform(rng, 0.05, 0.95)); break;
      case kLimitLonger: d0 = s * (knee + r * T * uniform(rng, 1.2, 3.0)); break;
      case kTiny: d0 = s * std::exp(uniform(rng, std::log(1e-9), std::log(1e-6))); break;
      default: d0 = 0.0; break;
    }
    x[idx::kAlpha + k] = a0;
    (k < 4 ? cmd.alpha[k] : cmd.beta[k - 4]) = a0 + d0;
  }
  for (int j = 0; j < kNumRotors; ++j) {
    x[idx::kOmega + j] = uniform(rng, 0, 1000);
    cmd.omega[j] = j == 3 ? x[idx::kOmega + j] : uniform(rng, 0, 1000);  // one rotor already at its command
  }
}

double servoCommand(const ActuatorCommand& cmd, int k) { return k < 4 ? cmd.alpha[k] : cmd.beta[k - 4]; }

// Flow state at t into a full state vector (alpha, beta, omega entries).
StateVector flowState(const ActuatorFlow& f, double t, const StateVector& body) {
  StateVector x = body;
  f.at(t, x.data() + idx::kAlpha, x.data() + idx::kBeta, x.data() + idx::kOmega);
  return x;
}

// Random full state: unit quaternion, w_B, servo angles in range, rotor speeds ~600 rad/s.
StateVector randomState(std::mt19937& rng) {
  StateVector x = StateVector::Zero();
  for (int k = 0; k < 3; ++k) x[idx::kP + k] = uniform(rng, -5, 5);
  for (int k = 0; k < 3; ++k) x[idx::kV + k] = uniform(rng, -3, 3);
  std::normal_distribution<double> g(0, 1);
  for (int k = 0; k < 4; ++k) x[idx::kQ + k] = g(rng);
  x.segment<4>(idx::kQ).normalize();
  for (int k = 0; k < 3; ++k) x[idx::kW + k] = uniform(rng, -3, 3);
  for (int i = 0; i < 4; ++i) {
    x[idx::kAlpha + i] = uniform(rng, -2.5, 2.5);
    x[idx::kBeta + i] = uniform(rng, -1.3, 1.3);
  }
  for (int j = 0; j < kNumRotors; ++j) x[idx::kOmega + j] = uniform(rng, 450, 750);
  return x;
}

// Random command: servo steps from small to rate-limited, rotor commands around 600 rad/s.
ActuatorCommand randomCommand(std::mt19937& rng, const StateVector& x) {
  ActuatorCommand c;
  for (int i = 0; i < 4; ++i) {
    c.alpha[i] = std::clamp(x[idx::kAlpha + i] + uniform(rng, -0.6, 0.6), -3.0, 3.0);
    c.beta[i] = std::clamp(x[idx::kBeta + i] + uniform(rng, -0.3, 0.3), -1.5, 1.5);
  }
  for (int j = 0; j < kNumRotors; ++j) c.omega[j] = uniform(rng, 300, 900);
  return c;
}

}  // namespace

// 1. The closed form against RK4 of actuatorDerivatives with h = 1e-7 s, over 1 ms and 50 ms.
// RK4 error: on the smooth stretches the local error is O(h^5 / T^5) relative (h/T_s = 5e-6:
// below 1e-25, nothing). Where the rate limit stops binding the ODE's right-hand side has a
// kink (its slope in a jumps from 0 to -1/T_s), the solution's second derivative jumps by
// r / T_s, and the one RK4 step straddling it makes an O(h^2 r / T_s) error (5e-12 rad here)
// that the exponential then damps. Rounding: the state is accumulated with Kahan compensation,
// so it stays within a few ulp; each stage's rounded argument perturbs the slope by ulp/T, which
// integrates to (T_total / T) ulp. The flow is evaluated at t = t0 + s h, whose rounding shifts
// tau by up to eps (t0 + T_total): that times the largest rate (r, |W|max/T_m) adds to each bound.
// Tolerances: servo h^2 r/T_s + (16 + 4 T_total/T_s) eps |a|max + eps (t0 + T_total) r,
// rotor (16 + 4 T_total/T_m) eps |W|max + eps (t0 + T_total) |W|max / T_m.
TEST(ActuatorFlow, MatchesFineRk4OfTheActuatorOdes) {
  const Model m{VehicleParams{}};
  const ServoParams& sv = m.params.servo;
  const double Ts = sv.time_constant, Tm = m.params.rotor.time_constant, r = sv.rate_max;
  std::mt19937 rng(7);
  const double h = 1e-7;
  double worst_servo = 0, worst_rotor = 0, worst_kink = 0, worst_ratio = 0;
  int kinks_inside = 0, longer = 0;
  for (const double T : {1e-3, 50e-3}) {
    const int cases = T < 2e-3 ? 10 : 3;
    for (int cs = 0; cs < cases; ++cs) {
      StateVector x0;
      ActuatorCommand cmd;
      randomActuatorCase(rng, sv, T, cs, x0, cmd);
      const double t0 = uniform(rng, 0.0, 1.0);
      ActuatorFlow flow;
      flow.begin(m, cmd, x0.data(), t0);
      double amax = 1.0, wmax = 1.0;
      for (int k = 0; k < kNumServos; ++k) {
        amax = std::max({amax, std::abs(x0[idx::kAlpha + k]), std::abs(servoCommand(cmd, k))});
        const double d = std::abs(servoCommand(cmd, k) - x0[idx::kAlpha + k]);
        if (d > r * Ts) ((d - r * Ts) / r < T ? kinks_inside : longer) += 1;
      }
      for (int j = 0; j < kNumRotors; ++j) wmax = std::max({wmax, x0[idx::kOmega + j], cmd.omega[j]});
      const double tol_servo = h * h * r / Ts + (16 + 4 * T / Ts) * kEps * amax + kEps * (t0 + T) * r;
      const double tol_rotor = (16 + 4 * T / Tm) * kEps * wmax + kEps * (t0 + T) * wmax / Tm;

      const long n = std::lround(T / h);
      StateVector x = x0, comp = StateVector::Zero(), k1 = StateVector::Zero(), k2 = k1, k3 = k1, k4 = k1, tmp;
      auto compare = [&](long s) {
        const StateVector xf = flowState(flow, t0 + s * h, x0);
        for (int k = idx::kAlpha; k < idx::kAlpha + 8; ++k) {
          const double d = std::abs(xf[k] - x[k]);
          EXPECT_LE(d, tol_servo) << "servo " << k - idx::kAlpha << ", tau = " << s * h << ", T = " << T;
          worst_servo = std::max(worst_servo, d);
          worst_ratio = std::max(worst_ratio, d / tol_servo);
          const int ch = k - idx::kAlpha;
          const double dd = std::abs(servoCommand(cmd, ch) - x0[k]);
          if (dd > r * Ts && (dd - r * Ts) / r < s * h) worst_kink = std::max(worst_kink, d);
        }
        for (int k = idx::kOmega; k < idx::kSize; ++k) {
          const double d = std::abs(xf[k] - x[k]);
          EXPECT_LE(d, tol_rotor) << "rotor " << k - idx::kOmega << ", tau = " << s * h << ", T = " << T;
          worst_rotor = std::max(worst_rotor, d);
          worst_ratio = std::max(worst_ratio, d / tol_rotor);
        }
      };
      const long every = n / 20;
      for (long s = 0; s < n; ++s) {
        if (s % every == 0) compare(s);
        actuatorDerivatives(m, cmd, x.data(), k1.data());
        tmp = x;
        for (int k = idx::kAlpha; k < idx::kSize; ++k) tmp[k] = x[k] + 0.5 * h * k1[k];
        actuatorDerivatives(m, cmd, tmp.data(), k2.data());
        for (int k = idx::kAlpha; k < idx::kSize; ++k) tmp[k] = x[k] + 0.5 * h * k2[k];
        actuatorDerivatives(m, cmd, tmp.data(), k3.data());
        for (int k = idx::kAlpha; k < idx::kSize; ++k) tmp[k] = x[k] + h * k3[k];
        actuatorDerivatives(m, cmd, tmp.data(), k4.data());
        for (int k = idx::kAlpha; k < idx::kSize; ++k) {
          const double inc = (h / 6.0) * (k1[k] + 2.0 * k2[k] + 2.0 * k3[k] + k4[k]) - comp[k];
          const double sum = x[k] + inc;
          comp[k] = (sum - x[k]) - inc;
          x[k] = sum;
        }
      }
      compare(n);
    }
  }
  // Every branch was exercised: kinks inside the interval and segments longer than it.
  EXPECT_GE(kinks_inside, 10);
  EXPECT_GE(longer, 10);
  std::printf("[flow] vs RK4 (h = 1e-7 s): worst servo |diff| %.3g rad (after a knee %.3g), rotor %.3g rad/s, "
              "worst diff/tol %.3g; %d knees inside the interval, %d segments longer than it\n",
              worst_servo, worst_kink, worst_rotor, worst_ratio, kinks_inside, longer);
}

// 2. rates(t) is the ODE's right-hand side at the flow's state: the closed form solves the ODE.
// The ODE side computes (c - a)/T from the rounded state a: |c - a| carries an absolute error
// up to 2 eps (|c| + |a|), so the tolerance is 4 eps (|c| + |a|)/T + 4 eps |rate|. Also: a and
// a' continuous across the end of the rate-limited segment, and |a'| <= r.
TEST(ActuatorFlow, RatesSatisfyTheActuatorOde) {
  const Model m{VehicleParams{}};
  const ServoParams& sv = m.params.servo;
  const double Ts = sv.time_constant, Tm = m.params.rotor.time_constant, r = sv.rate_max;
  std::mt19937 rng(11);
  double worst = 0, worst_abs = 0, worst_abs_rotor = 0, worst_jump_a = 0, worst_jump_rate = 0;
  int kinks = 0;
  for (int cs = 0; cs < 40; ++cs) {
    StateVector x0;
    ActuatorCommand cmd;
    randomActuatorCase(rng, sv, 0.05, cs, x0, cmd);
    const double t0 = uniform(rng, 0, 10);
    ActuatorFlow flow;
    flow.begin(m, cmd, x0.data(), t0);
    for (int i = 0; i <= 100; ++i) {
      const double t = t0 + 0.12 * i / 100.0;
      const StateVector x = flowState(flow, t, x0);
      StateVector xdot = StateVector::Zero();
      actuatorDerivatives(m, cmd, x.data(), xdot.data());
      double rt[16];
      flow.rates(t, rt, rt + 4, rt + 8);
      for (int k = 0; k < kNumServos; ++k) {
        const double c = servoCommand(cmd, k), a = x[idx::kAlpha + k], ode = xdot[idx::kAlpha + k];
        const double tol = 4 * kEps * (std::abs(c) + std::abs(a)) / Ts + 4 * kEps * std::abs(ode);
        EXPECT_NEAR(rt[k], ode, tol) << "servo " << k << " tau = " << t - t0;
        EXPECT_LE(std::abs(rt[k]), r * (1 + 4 * kEps));
        worst = std::max(worst, std::abs(rt[k] - ode) / tol);
        worst_abs = std::max(worst_abs, std::abs(rt[k] - ode));
      }
      for (int j = 0; j < kNumRotors; ++j) {
        const double c = cmd.omega[j], W = x[idx::kOmega + j], ode = xdot[idx::kOmega + j];
        const double tol = 4 * kEps * (std::abs(c) + std::abs(W)) / Tm + 4 * kEps * std::abs(ode);
        EXPECT_NEAR(rt[8 + j], ode, tol) << "rotor " << j << " tau = " << t - t0;
        worst = std::max(worst, std::abs(rt[8 + j] - ode) / tol);
        worst_abs_rotor = std::max(worst_abs_rotor, std::abs(rt[8 + j] - ode));
      }
    }
    // Continuity at the end of each rate-limited segment (tau1 = (|d0| - r T_s)/r): over
    // +-delta the angle moves at most r delta each side, the rate at most (r/T_s) delta.
    for (int k = 0; k < kNumServos; ++k) {
      const double d0 = servoCommand(cmd, k) - x0[idx::kAlpha + k];
      if (std::abs(d0) <= r * Ts) continue;
      ++kinks;
      const double tau1 = (std::abs(d0) - r * Ts) / r, delta = 1e-9;
      double a_lo[8], b_lo[8], w_lo[8], a_hi[8], b_hi[8], w_hi[8], ra_lo[8], rb_lo[8], ra_hi[8], rb_hi[8];
      flow.at(t0 + tau1 - delta, a_lo, b_lo, w_lo);
      flow.at(t0 + tau1 + delta, a_hi, b_hi, w_hi);
      flow.rates(t0 + tau1 - delta, ra_lo, rb_lo, w_lo);
      flow.rates(t0 + tau1 + delta, ra_hi, rb_hi, w_hi);
      const double ja = std::abs((k < 4 ? a_hi[k] - a_lo[k] : b_hi[k - 4] - b_lo[k - 4]));
      const double jr = std::abs((k < 4 ? ra_hi[k] - ra_lo[k] : rb_hi[k - 4] - rb_lo[k - 4]));
      // rounding of t0 + tau1 +- delta (t0 <= 10: 2 ulp = 3.6e-15 s) times r, and of the angle
      EXPECT_LE(ja, 2 * r * delta + r * 4e-15 + 8 * kEps * 4) << "servo " << k;
      EXPECT_LE(jr, (r / Ts) * (delta + 4e-15) + 8 * kEps * r) << "servo " << k;
      worst_jump_a = std::max(worst_jump_a, ja);
      worst_jump_rate = std::max(worst_jump_rate, jr);
    }
  }
  EXPECT_GE(kinks, 40);
  std::printf("[flow] rates vs ODE: worst |diff| servo %.3g rad/s, rotor %.3g rad/s^2 (worst diff/tol %.3g); "
              "across %d knees (+-1 ns) |jump a| %.3g rad, |jump a'| %.3g rad/s\n",
              worst_abs, worst_abs_rotor, worst, kinks, worst_jump_a, worst_jump_rate);
}

// 3. trigAt: angle addition from values taken at begin(). Against std::sin/std::cos of at()'s
// angles: at() rounds the angle (half an ulp of |a| < 4: 2.2e-16, |sin'| <= 1), std::sin/cos of
// c or a0 and of a are each within an ulp (<= 1.1e-16 for values below 1), and the angle
// addition rounds three times (<= 3.3e-16): below 1e-15 in total. The rotor speeds come from the
// same expression as at()'s: equal exactly.
TEST(ActuatorFlow, TrigAtMatchesStdSinCosOfTheAngles) {
  const Model m{VehicleParams{}};
  std::mt19937 rng(13);
  double worst = 0;
  for (int cs = 0; cs < 40; ++cs) {
    StateVector x0;
    ActuatorCommand cmd;
    randomActuatorCase(rng, m.params.servo, 0.05, cs, x0, cmd);
    // spread the angles over the whole range, up to |a| ~ 3 (sin and cos of every sign)
    const double shift = uniform(rng, -1.8, 1.8);
    for (int k = 0; k < kNumServos; ++k) x0[idx::kAlpha + k] += shift;
    cmd.alpha.array() += shift;
    cmd.beta.array() += shift;
    const double t0 = uniform(rng, 0, 10);
    ActuatorFlow flow;
    flow.begin(m, cmd, x0.data(), t0);
    for (int i = 0; i <= 60; ++i) {
      const double t = t0 + 0.2 * i / 60.0;
      double a[4], b[4], w[8], w2[8];
      GimbalTrig g;
      flow.at(t, a, b, w);
      flow.trigAt(t, g, w2);
      for (int k = 0; k < 4; ++k) {
        const double e[4] = {g.sa[k] - std::sin(a[k]), g.ca[k] - std::cos(a[k]), g.sb[k] - std::sin(b[k]),
                             g.cb[k] - std::cos(b[k])};
        for (double d : e) {
          EXPECT_LE(std::abs(d), 1e-15) << "arm " << k << " tau = " << t - t0;
          worst = std::max(worst, std::abs(d));
        }
      }
      for (int j = 0; j < 8; ++j) EXPECT_EQ(w2[j], w[j]);
    }
  }
  std::printf("[flow] trigAt vs std::sin/cos: worst |diff| %.3g\n", worst);
}

// 4. sinCosSmall: Taylor polynomials for |a| <= 0.25 (truncation < 7e-22). Against std::sin/cos:
// the polynomial's last rounding is half an ulp (<= 5.6e-17 for cos in [0.96, 1]) plus glibc's
// error of under an ulp (1.1e-16): within 2e-16 absolute. Relative for sin near 0: the a * (1 +
// ...) form keeps the relative error to a few eps (4 eps allowed). Beyond 0.25: std functions.
TEST(ActuatorFlow, SinCosSmallMatchesStdFunctions) {
  const int n = 100001;
  double worst_s = 0, worst_c = 0, worst_rel = 0, bias_s = 0, bias_c = 0;
  for (int i = 0; i < n; ++i) {
    const double a = -0.25 + 0.5 * i / (n - 1);
    double s = 0, c = 0;
    sinCosSmall(a, s, c);
    const double ds = std::abs(s - std::sin(a)), dc = std::abs(c - std::cos(a));
    bias_s += (s - std::sin(a)) * (a < 0 ? -1.0 : 1.0) / n;  // sin is odd: fold the sign
    bias_c += (c - std::cos(a)) / n;
    EXPECT_LE(ds, 2e-16) << "a = " << a;
    EXPECT_LE(dc, 2e-16) << "a = " << a;
    if (a != 0) {
      EXPECT_LE(ds, 4 * kEps * std::abs(std::sin(a))) << "a = " << a;
      worst_rel = std::max(worst_rel, ds / (kEps * std::abs(std::sin(a))));
    }
    worst_s = std::max(worst_s, ds);
    worst_c = std::max(worst_c, dc);
  }
  // The short polynomial of |a| <= 1/64, densely (step 3e-8), and its edge.
  for (int i = 0; i <= 1000000; ++i) {
    for (const double a : {-1.0 / 64 + (1.0 / 32) * i / 1000000, std::nextafter(1.0 / 64, 1.0),
                           -std::nextafter(1.0 / 64, 1.0)}) {
      double s = 0, c = 0;
      sinCosSmall(a, s, c);
      const double ds = std::abs(s - std::sin(a)), dc = std::abs(c - std::cos(a));
      ASSERT_LE(dc, 2e-16) << "a = " << a;
      if (a != 0) {
        ASSERT_LE(ds, 4 * kEps * std::abs(std::sin(a))) << "a = " << a;
      }
    }
  }
  for (double a : {1e-300, -1e-12, 3e-9, 0.0, 3e-8, -1e-5}) {
    double s = 0, c = 0;
    sinCosSmall(a, s, c);
    EXPECT_NEAR(s, std::sin(a), kEps * std::abs(a)) << a;
    EXPECT_NEAR(c, std::cos(a), 2e-16) << a;
    if (std::abs(a) < 1e-8) {
      EXPECT_EQ(c, 1.0) << a;  // a^2/2 < 5e-17, under half an ulp below 1
    }
  }
  // No systematic error: the mean signed difference is what the rounding of two correctly
  // rounded-ish results leaves, about ulp / sqrt(n) ~ 4e-19; a coefficient wrong by even half an
  // ulp of the result shows up as a bias of order 1e-17. Bound: 2e-18.
  EXPECT_LE(std::abs(bias_s), 2e-18);
  EXPECT_LE(std::abs(bias_c), 2e-18);
  // Beyond 0.25: exactly std::sin/std::cos (dense, so that a polynomial used further out, which
  // is accurate to about an ulp there too, would still differ in the last bit somewhere).
  long fallback_mismatch = 0;
  for (int i = 0; i <= 20000; ++i) {
    const double a = std::nextafter(0.25, 1.0) + (3.5 - 0.25) * i / 20000.0;
    for (const double sa : {a, -a}) {
      double s = 0, c = 0;
      sinCosSmall(sa, s, c);
      fallback_mismatch += (s != std::sin(sa)) + (c != std::cos(sa));
    }
  }
  EXPECT_EQ(fallback_mismatch, 0);
  for (double a : {0.3, -0.3, std::nextafter(0.25, 1.0), -2.0, 10.0, 3.14159, -1e3}) {
    double s = 0, c = 0;
    sinCosSmall(a, s, c);
    EXPECT_EQ(s, std::sin(a)) << a;
    EXPECT_EQ(c, std::cos(a)) << a;
  }
  std::printf("[flow] sinCosSmall on [-0.25, 0.25] (%d points): worst |sin diff| %.3g, |cos diff| %.3g, "
              "worst sin relative %.3g eps, mean signed diff sin %.3g cos %.3g\n",
              n, worst_s, worst_c, worst_rel, bias_s, bias_c);
}

namespace {

struct RhsWorst {
  double v = 0, q = 0, L = 0, L_tol = 0;
};

// 5. reducedRhs at (t, toReduced(x_t)) against rhs at x_t, where x_t holds the flow's actuator
// state at t. Tolerances (all from rounding, except the finite difference):
//  - p' is v copied: equal exactly.
//  - v': the flow's sines/cosines differ from std's by <= 1e-15 (test 3), each u component by
//    <= 2e-15, so f_B by 2e-15 sum|thrust_i|, plus 8 eps of it for the sums: 4e-15 sum|t_i|/m.
//  - q' = q (x) w / 2 with w = J^-1 (L - h): |dw| <= |J^-1| (8 eps (|J||w| + H) + 1e-14 H)
//    with H = sum I_r |W_j| (h from the flow vs h from std::sin/cos as for f_B), |dq'| <= |dw|.
//  - L' against J w' + dh/dt, dh/dt = (h(x + e x') - h(x - e x'))/(2e): the central difference
//    errs by e^2/6 max|h'''| (truncation) + 16 eps H / e (rounding of h, 8 eps H each), with
//    |h'''| <= sum_ij I_r (|W_j| rho_i^3 + 3 |W_j'| rho_i^2), rho_i = |alpha_i'| + |beta_i'|
//    (each e-derivative of u brings at most rho_i); e minimises the sum. The rest rounds to
//    16 eps kappa(J) (|tau| + |w||Jw| + |w||L|) + |dw| |L|.
void checkReducedAgainstFull(const Model& m, const ActuatorCommand& cmd, const ActuatorFlow& flow, double t,
                             const StateVector& x, RhsWorst& worst) {
  double y[ridx::kSize], ydot[ridx::kSize];
  toReduced(m, x.data(), y);
  reducedRhs(m, flow, t, y, ydot);
  StateVector xdot;
  BodyWrench wr;
  rhs(m, cmd, x.data(), xdot.data(), &wr);

  const double Ir = m.params.rotor.inertia, ct = m.params.rotor.thrust_coefficient;
  double H = 0, thrust = 0, H3 = 0;
  for (int i = 0; i < kNumArms; ++i) {
    const double rho = std::abs(xdot[idx::kAlpha + i]) + std::abs(xdot[idx::kBeta + i]);
    for (int j = 2 * i; j < 2 * i + 2; ++j) {
      const double W = std::abs(x[idx::kOmega + j]), Wd = std::abs(xdot[idx::kOmega + j]);
      H += Ir * W;
      thrust += ct * W * W;
      H3 += Ir * ((W + 1e-4 * Wd) * rho * rho * rho + 3 * Wd * rho * rho);
    }
  }
  const Eigen::Map<const Eigen::Vector3d> w(x.data() + idx::kW);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.J_B);
  const double jmax = es.eigenvalues().maxCoeff(), jinv = 1.0 / es.eigenvalues().minCoeff();
  const Eigen::Map<const Eigen::Vector3d> L(y + ridx::kL);

  for (int k = 0; k < 3; ++k) EXPECT_EQ(ydot[ridx::kP + k], xdot[idx::kP + k]);
  const double tol_v = 4e-15 * thrust / m.mass + 4 * kEps * m.g_W.norm();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(ydot[ridx::kV + k], xdot[idx::kV + k], tol_v) << "v' " << k;
    worst.v = std::max(worst.v, std::abs(ydot[ridx::kV + k] - xdot[idx::kV + k]));
  }
  const double dw = jinv * (8 * kEps * (jmax * w.norm() + H) + 1e-14 * H);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(ydot[ridx::kQ + k], xdot[idx::kQ + k], dw + 4 * kEps * w.norm()) << "q' " << k;
    worst.q = std::max(worst.q, std::abs(ydot[ridx::kQ + k] - xdot[idx::kQ + k]));
  }

  // dh/dt by central difference along x'
  const double e = std::min(1e-4, std::cbrt(48 * kEps * H / std::max(H3, 1e-300)));
  const StateVector xp = x + e * xdot, xm = x - e * xdot;
  const Eigen::Vector3d h_dot = (rotorMomentum(m, xp.data()) - rotorMomentum(m, xm.data())) / (2 * e);
  const Eigen::Vector3d L_dot_ref = m.J_B * xdot.segment<3>(idx::kW) + h_dot;
  const double tau = wr.tau_lever_B.norm() + wr.tau_drag_B.norm() + wr.tau_rotor_B.norm();
  const double tol_L = e * e / 6 * H3 + 16 * kEps * H / e +
                       16 * kEps * jmax * jinv * (tau + w.norm() * (jmax * w.norm() + L.norm())) + dw * L.norm();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(ydot[ridx::kL + k], L_dot_ref[k], tol_L) << "L' " << k << " (|L'| " << L_dot_ref.norm() << ")";
    worst.L = std::max(worst.L, std::abs(ydot[ridx::kL + k] - L_dot_ref[k]));
  }
  worst.L_tol = std::max(worst.L_tol, tol_L);
  // The check has teeth: L' differs from J w' by h' (spin-up and gimbal turning), far above tol.
  EXPECT_GT(h_dot.norm(), 1e3 * tol_L);
}

}  // namespace

TEST(ReducedDynamics, RhsMatchesFullRhsWithTotalAngularMomentum) {
  std::mt19937 rng(17);
  for (const VehicleParams& p : {VehicleParams{}, skewedParams()}) {
    EXPECT_NO_THROW(validateVehicle(p, "test"));
    const Model m(p);
    ASSERT_TRUE(hasExactActuatorFlow(m));
    RhsWorst worst;
    for (int cs = 0; cs < 40; ++cs) {
      const StateVector x0 = randomState(rng);
      const ActuatorCommand cmd = randomCommand(rng, x0);
      const double t0 = uniform(rng, 0, 5);
      ActuatorFlow flow;
      flow.begin(m, cmd, x0.data(), t0);
      // At t0 (x as given) and later in the tick, with the actuators where the flow has them.
      checkReducedAgainstFull(m, cmd, flow, t0, x0, worst);
      for (const double tau : {3e-3, 0.04}) {
        StateVector xt = x0;
        flow.writeState(t0 + tau, xt.data());
        checkReducedAgainstFull(m, cmd, flow, t0 + tau, xt, worst);
      }
    }
    std::printf("[reduced] %s: worst |v' diff| %.3g, |q' diff| %.3g, |L' - (J w' + dh/dt)| %.3g (largest tol %.3g)\n",
                p.inertia(0, 1) == 0 ? "default" : "skewed", worst.v, worst.q, worst.L, worst.L_tol);
  }
}

// 6. fromReduced(toReduced(x)) at t0 reproduces x. p, v, q are copied: exactly. The actuators
// come back from the flow at tau = 0 as c - (c - a0) (exponential branch) or a0 (rate-limited)
// and c + (W0 - c): within eps (|c| + |x0|) (two roundings). The servo-rate entries are zero.
// w = J^-1 (J w + h - h') with h' from the flow's trig: |dw| <= |J^-1| (8 eps (|J||w| + H)
// + 1e-14 H), H = sum I_r |W_j| (test 5).
TEST(ReducedDynamics, RoundTripReproducesTheFullState) {
  std::mt19937 rng(19);
  double worst_w_rel = 0, worst_act = 0;
  for (const VehicleParams& p : {VehicleParams{}, skewedParams()}) {
    const Model m(p);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.J_B);
    const double jmax = es.eigenvalues().maxCoeff(), jinv = 1.0 / es.eigenvalues().minCoeff();
    for (int cs = 0; cs < 200; ++cs) {
      StateVector x = randomState(rng);
      for (int k = 0; k < 8; ++k) x[idx::kAlphaRate + k] = uniform(rng, -5, 5);  // ignored, returned as 0
      const ActuatorCommand cmd = randomCommand(rng, x);
      const double t0 = uniform(rng, 0, 5);
      ActuatorFlow flow;
      flow.begin(m, cmd, x.data(), t0);
      double y[ridx::kSize];
      toReduced(m, x.data(), y);
      StateVector back;
      back.setConstant(std::nan(""));
      fromReduced(m, flow, t0, y, back.data());
      for (int k = 0; k < 10; ++k) EXPECT_EQ(back[k], x[k]) << k;
      double H = 0;
      for (int j = 0; j < kNumRotors; ++j) H += m.params.rotor.inertia * std::abs(x[idx::kOmega + j]);
      const double wn = x.segment<3>(idx::kW).norm();
      const double tol_w = jinv * (8 * kEps * (jmax * wn + H) + 1e-14 * H);
      for (int k = idx::kW; k < idx::kW + 3; ++k) {
        EXPECT_NEAR(back[k], x[k], tol_w) << k;
        worst_w_rel = std::max(worst_w_rel, std::abs(back[k] - x[k]) / wn);
      }
      for (int k = 0; k < kNumServos; ++k) {
        const double a0 = x[idx::kAlpha + k], c = servoCommand(cmd, k);
        EXPECT_NEAR(back[idx::kAlpha + k], a0, kEps * (std::abs(c) + std::abs(a0))) << "servo " << k;
        EXPECT_EQ(back[idx::kAlphaRate + k], 0.0);
        worst_act = std::max(worst_act, std::abs(back[idx::kAlpha + k] - a0) / std::max(std::abs(a0), 1e-300));
      }
      for (int j = 0; j < kNumRotors; ++j) {
        const double W0 = x[idx::kOmega + j], c = cmd.omega[j];
        EXPECT_NEAR(back[idx::kOmega + j], W0, kEps * (c + W0)) << "rotor " << j;
        worst_act = std::max(worst_act, std::abs(back[idx::kOmega + j] - W0) / W0);
      }
    }
  }
  std::printf("[reduced] round trip: worst |dw|/|w| %.3g, worst actuator relative %.3g\n", worst_w_rel, worst_act);
}

namespace {

// Largest |a - b| / (rtol |b| + atol) over entries [lo, hi).
double weightedError(const StateVector& a, const StateVector& b, int lo, int hi, double rtol, double atol) {
  double e = 0;
  for (int k = lo; k < hi; ++k) e = std::max(e, std::abs(a[k] - b[k]) / (rtol * std::abs(b[k]) + atol));
  return e;
}
double maxAbs(const StateVector& a, const StateVector& b, int lo, int hi) {
  double e = 0;
  for (int k = lo; k < hi; ++k) e = std::max(e, std::abs(a[k] - b[k]));
  return e;
}

IntegratorConfig rk4Reference() {
  IntegratorConfig c;
  c.method = IntegratorMethod::kRk4;
  c.substeps = 2000;
  return c;
}

// Does a servo's rate-limited segment end inside (0, T) when the tick starts from x with cmd?
bool kneeInside(const Model& m, const StateVector& x, const ActuatorCommand& cmd, double T) {
  const double r = m.params.servo.rate_max, knee = r * m.params.servo.time_constant;
  for (int k = 0; k < kNumServos; ++k) {
    const double d = std::abs(servoCommand(cmd, k) - x[idx::kAlpha + k]);
    if (d > knee && (d - knee) / r < T) return true;
  }
  return false;
}

// Error of an integrator's result x against the RK4 reference, in units of the integrator's own
// error weights rtol |y| + atol: the reduced state y = toReduced(x) with L_B's atol times the
// smallest principal moment (reducedAbsoluteTolerances in integrator.cpp) when `reduced`, else
// the 13 body entries of the full state.
double bodyError(const Model& m, const StateVector& x, const StateVector& ref, bool reduced) {
  double a[ridx::kSize], b[ridx::kSize];
  if (reduced) {
    toReduced(m, x.data(), a);
    toReduced(m, ref.data(), b);
  } else {
    for (int k = 0; k < ridx::kSize; ++k) {
      a[k] = x[k];
      b[k] = ref[k];
    }
  }
  const double j_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.J_B).eigenvalues().minCoeff();
  double e = 0;
  for (int k = 0; k < ridx::kSize; ++k) {
    const double atol = reduced && k >= ridx::kL ? 1e-10 * j_min : 1e-10;
    e = std::max(e, std::abs(a[k] - b[k]) / (1e-10 * std::abs(b[k]) + atol));
  }
  return e;
}

// Tolerances for 7. Reference: RK4 with h = 5e-7 s on the full state. Its own error: body states
// vary on time scales >= 10 ms (|w| <= 3 rad/s, actuator lags): (h/10 ms)^4 ~ 6e-18 relative,
// nothing; a servo knee inside the tick costs h^2 r/T_s = 1.25e-10 rad (test 1); 2000 additions
// round to at most 2000 ulp/2 of each entry (1.1e-10 rad/s at 1000 rad/s, 2.2e-13 rad).
//  - Actuators with the exact flow: within those, 2 (h^2 r/T_s + 2000 eps |x|), about 5e-10.
//  - Integrated states (the body; the actuators too with exact_actuators = false), in units of
//    the integrator's weights rtol |y| + atol: SUNDIALS keeps each step's estimated local error
//    at <= 1 in the weighted RMS norm; the max norm may be sqrt(13) = 3.6 (sqrt(37) = 6.1) times
//    the RMS norm, and the local errors of a tick's few effective steps add (over 1 ms the flow
//    hardly amplifies them, |df/dy| 1 ms << 1): we allow 20 units.
//  - A servo knee inside the tick (rate limit ending) makes the right-hand side non-smooth
//    (reduced: the third derivative of y jumps; full state: the second) without a step boundary
//    there, and the error estimators, which assume smoothness, can underestimate the error of
//    the step across it: we allow 100 units then (1e-8 relative; 200 random ticks measured at
//    most 34 units for ERK, 15 for CVODE exact, 66 for CVODE on the full state).
constexpr double kSmoothBound = 20.0, kKneeBound = 100.0;

double actuatorBound(const Model& m, const StateVector& x) {
  const double h = 1e-3 / 2000;
  return 2 * (h * h * m.params.servo.rate_max / m.params.servo.time_constant +
              2000 * kEps * x.segment<24>(idx::kAlpha).cwiseAbs().maxCoeff());
}

}  // namespace

// 7. One tick [0, 1 ms] with the default CVODE Adams + exact actuators, ARKODE ERK + exact
// actuators, and CVODE on the full state, against RK4 on the full state. Odd cases have a servo
// whose rate limit ends inside the tick; even cases none.
TEST(ReducedDynamics, OneTickMatchesRk4OnTheFullState) {
  std::mt19937 rng(23);
  IntegratorConfig adams;  // defaults: CVODE Adams, exact actuators, rtol = atol = 1e-10
  IntegratorConfig erk;
  erk.method = IntegratorMethod::kArkodeErk;
  IntegratorConfig full;
  full.exact_actuators = false;
  const IntegratorConfig* configs[] = {&adams, &erk, &full};
  const char* names[] = {"cvode_adams exact", "arkode_erk exact", "cvode_adams full state"};
  const double T = 1e-3;
  for (const VehicleParams& p : {VehicleParams{}, skewedParams()}) {
    const Model m(p);
    double worst_body[2][3] = {}, worst_act[2][3] = {};
    int with_knee = 0, without = 0;
    for (int cs = 0; cs < 6; ++cs) {
      const StateVector x0 = randomState(rng);
      ActuatorCommand cmd = randomCommand(rng, x0);
      if (cs % 2) {
        // |d0| = r T_s + r * 0.5 ms: the rate-limited segment ends mid-tick
        cmd.beta[cs % 4] = x0[idx::kBeta + cs % 4] + (cs % 4 == 1 ? 1 : -1) * 0.205;
      } else {
        // keep every servo off the knee: steps either below r T_s or rate-limited all tick
        for (int k = 0; k < kNumServos; ++k) {
          double& c = k < 4 ? cmd.alpha[k] : cmd.beta[k - 4];
          const double d = c - x0[idx::kAlpha + k];
          if (std::abs(d) > 0.19 && std::abs(d) < 0.22) c = x0[idx::kAlpha + k] + (d > 0 ? 0.25 : -0.25);
        }
      }
      const bool knee = kneeInside(m, x0, cmd, T);
      ASSERT_EQ(knee, cs % 2 == 1);
      (knee ? with_knee : without) += 1;
      const double bound = knee ? kKneeBound : kSmoothBound;
      StateVector ref = x0;
      Integrator rk4(m, rk4Reference());
      ASSERT_TRUE(rk4.advance(0.0, T, cmd, ref));
      for (int c = 0; c < 3; ++c) {
        Integrator integ(m, *configs[c]);
        const bool exact = c < 2;
        EXPECT_EQ(integ.stats().exact_actuators, exact) << names[c];
        StateVector x = x0;
        ASSERT_TRUE(integ.advance(0.0, T, cmd, x)) << names[c] << ": " << integ.error();
        const double eb = bodyError(m, x, ref, exact);
        EXPECT_LE(eb, bound) << names[c] << ", case " << cs;
        worst_body[knee][c] = std::max(worst_body[knee][c], eb);
        if (exact) {
          const double ea = maxAbs(x, ref, idx::kAlpha, idx::kSize);
          EXPECT_LE(ea, actuatorBound(m, ref)) << names[c] << ", case " << cs;
          worst_act[knee][c] = std::max(worst_act[knee][c], ea);
        } else {
          const double ew = weightedError(x, ref, idx::kAlpha, idx::kSize, 1e-10, 1e-10);
          EXPECT_LE(ew, bound) << names[c] << ", case " << cs;
          worst_act[knee][c] = std::max(worst_act[knee][c], ew);
        }
      }
    }
    EXPECT_EQ(with_knee, 3);
    EXPECT_EQ(without, 3);
    for (int knee = 0; knee < 2; ++knee) {
      for (int c = 0; c < 3; ++c) {
        std::printf("[tick] %s, %-22s vs RK4, %s: body %.3g weighted units; actuators %s %.3g\n",
                    p.inertia(0, 1) == 0 ? "default" : "skewed ", names[c], knee ? "knee in tick" : "no knee     ",
                    worst_body[knee][c], c < 2 ? "max |diff|" : "weighted units", worst_act[knee][c]);
      }
    }
  }
}

// Two consecutive ticks with different commands: with exact actuators CVODE keeps its history
// (one restart, at the first tick) and the result still matches RK4; on the full state the new
// command forces a second restart. Same bounds as above (the knee bound if either tick has a
// knee inside).
TEST(ReducedDynamics, TwoTicksWithNewCommandKeepCvodeHistory) {
  std::mt19937 rng(29);
  for (const VehicleParams& p : {VehicleParams{}, skewedParams()}) {
    const Model m(p);
    const StateVector x0 = randomState(rng);
    const ActuatorCommand c1 = randomCommand(rng, x0), c2 = randomCommand(rng, x0);
    ASSERT_FALSE(sameCommand(c1, c2));
    StateVector ref = x0;
    Integrator rk4(m, rk4Reference());
    ASSERT_TRUE(rk4.advance(0.0, 1e-3, c1, ref));
    const bool knee = kneeInside(m, x0, c1, 1e-3) || kneeInside(m, ref, c2, 1e-3);
    ASSERT_TRUE(rk4.advance(1e-3, 2e-3, c2, ref));
    const double bound = knee ? kKneeBound : kSmoothBound;
    for (const bool exact : {true, false}) {
      IntegratorConfig cfg;
      cfg.exact_actuators = exact;
      Integrator integ(m, cfg);
      EXPECT_EQ(integ.keepsHistoryAcrossInputChanges(), exact);
      StateVector x = x0;
      ASSERT_TRUE(integ.advance(0.0, 1e-3, c1, x)) << integ.error();
      ASSERT_TRUE(integ.advance(1e-3, 2e-3, c2, x)) << integ.error();
      EXPECT_EQ(integ.stats().restarts, exact ? 1 : 2);
      EXPECT_EQ(integ.stats().ticks, 2);
      const double eb = bodyError(m, x, ref, exact);
      EXPECT_LE(eb, bound);
      double ea = 0;
      if (exact) {
        ea = maxAbs(x, ref, idx::kAlpha, idx::kSize);
        EXPECT_LE(ea, 2 * actuatorBound(m, ref));  // two ticks of RK4 error
      } else {
        ea = weightedError(x, ref, idx::kAlpha, idx::kSize, 1e-10, 1e-10);
        EXPECT_LE(ea, bound);
      }
      std::printf("[tick] %s, two ticks, %-15s: restarts %ld, steps %ld, body %.3g weighted units, actuators %s %.3g%s\n",
                  p.inertia(0, 1) == 0 ? "default" : "skewed ", exact ? "exact actuators" : "full state",
                  integ.stats().restarts, integ.stats().steps, eb, exact ? "max |diff|" : "weighted units", ea,
                  knee ? " (knee in a tick)" : "");
    }
  }
}

// 8. The closed form exists only for first-order servos with actuator dynamics.
TEST(ActuatorFlow, ExactFlowOnlyForFirstOrderNonIdealActuators) {
  VehicleParams p;
  EXPECT_TRUE(hasExactActuatorFlow(Model(p)));
  EXPECT_FALSE(hasExactActuatorFlow(Model(p, true)));
  p.servo.response = ServoResponse::kSecondOrder;
  EXPECT_FALSE(hasExactActuatorFlow(Model(p)));
  EXPECT_FALSE(hasExactActuatorFlow(Model(p, true)));
  // And the integrators fall back to the full state for them.
  const Model second(p);
  EXPECT_FALSE(Integrator(second, IntegratorConfig{}).stats().exact_actuators);
  const Model ideal(VehicleParams{}, true);
  IntegratorConfig erk;
  erk.method = IntegratorMethod::kArkodeErk;
  EXPECT_FALSE(Integrator(ideal, erk).stats().exact_actuators);
  EXPECT_TRUE(Integrator(Model(VehicleParams{}), erk).stats().exact_actuators);
}
}  // namespace test_actuator_flow
