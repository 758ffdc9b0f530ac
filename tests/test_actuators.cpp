// Servo and rotor responses against their analytic solutions, and their limits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "test_util.hpp"
namespace test_actuators {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using morpheus::test::baseScenario;
using morpheus::test::simulate;
using morpheus::test::uniformCommand;

namespace {

// A scenario that holds the body still (gravity off, rotors off) and steps servo commands.
Scenario servoStep(double a0, double a1, double b0, double b1, double t_step, double duration) {
  Scenario s = baseScenario(duration);
  s.gravity_W.setZero();
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-10;
  s.schedule.points = {{0.0, uniformCommand(a0, b0, 0.0)}, {t_step, uniformCommand(a1, b1, 0.0)}};
  return s;
}

// First-order servo with rate limit r and time constant T, step from a0 to c at t = 0:
// a ramps at r while |c - a| > r T, then decays exponentially with T.
double firstOrderRateLimited(double a0, double c, double T, double r, double t) {
  const double e0 = c - a0, sgn = e0 >= 0 ? 1.0 : -1.0;
  const double e_knee = r * T;
  if (std::abs(e0) <= e_knee) return c - e0 * std::exp(-t / T);
  const double t_knee = (std::abs(e0) - e_knee) / r;
  if (t <= t_knee) return a0 + sgn * r * t;
  return c - sgn * e_knee * std::exp(-(t - t_knee) / T);
}

}  // namespace

TEST(Servo, FirstOrderSmallStepIsExponential) {
  const double t_step = 0.1;
  Scenario s = servoStep(0.0, 0.1, 0.0, -0.1, t_step, 0.5);  // 0.1 rad < r T = 0.2 rad: no rate limit
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  const double T = s.vehicle.servo.time_constant;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k] - t_step;
    const double a_ref = t <= 0 ? 0.0 : 0.1 * (1.0 - std::exp(-t / T));
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(tr.x[k][idx::kAlpha + i], a_ref, 1e-8);
      EXPECT_NEAR(tr.x[k][idx::kBeta + i], -a_ref, 1e-8);
    }
  }
}

TEST(Servo, FirstOrderLargeStepIsRateLimited) {
  const double t_step = 0.05;
  Scenario s = servoStep(-1.0, 2.5, 1.2, -1.4, t_step, 1.0);
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  const ServoParams& sv = s.vehicle.servo;
  double max_rate = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k] - t_step;
    const double a_ref = t <= 0 ? -1.0 : firstOrderRateLimited(-1.0, 2.5, sv.time_constant, sv.rate_max, t);
    const double b_ref = t <= 0 ? 1.2 : firstOrderRateLimited(1.2, -1.4, sv.time_constant, sv.rate_max, t);
    EXPECT_NEAR(tr.x[k][idx::kAlpha], a_ref, 1e-7) << "t = " << tr.t[k];
    EXPECT_NEAR(tr.x[k][idx::kBeta], b_ref, 1e-7) << "t = " << tr.t[k];
    if (k > 0) {
      const double dt = tr.t[k] - tr.t[k - 1];
      max_rate = std::max(max_rate, std::abs(tr.x[k][idx::kAlpha] - tr.x[k - 1][idx::kAlpha]) / dt);
      max_rate = std::max(max_rate, std::abs(tr.x[k][idx::kBeta] - tr.x[k - 1][idx::kBeta]) / dt);
    }
  }
  EXPECT_LE(max_rate, sv.rate_max * (1 + 1e-6));
  EXPECT_GT(max_rate, sv.rate_max * 0.999);  // the limit was actually reached
}

// Second order, rate limit not reached: a(t) = c - e0 exp(-z wn t) (cos wd t + z/sqrt(1-z^2) sin wd t).
TEST(Servo, SecondOrderSmallStepMatchesAnalytic) {
  const double t_step = 0.02;
  Scenario s = servoStep(0.0, 0.05, 0.0, 0.0, t_step, 0.3);
  s.vehicle.servo.response = ServoResponse::kSecondOrder;
  s.vehicle.servo.natural_frequency = 40.0;
  s.vehicle.servo.damping = 0.5;  // peak rate 0.05 * wn * exp(...) ~ 1.2 rad/s < 10 rad/s
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  const double wn = 40.0, z = 0.5, wd = wn * std::sqrt(1 - z * z);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k] - t_step;
    const double a_ref =
        t <= 0 ? 0.0 : 0.05 - 0.05 * std::exp(-z * wn * t) * (std::cos(wd * t) + z / std::sqrt(1 - z * z) * std::sin(wd * t));
    const double v_ref = t <= 0 ? 0.0 : 0.05 * wn / std::sqrt(1 - z * z) * std::exp(-z * wn * t) * std::sin(wd * t);
    EXPECT_NEAR(tr.x[k][idx::kAlpha], a_ref, 1e-8);
    EXPECT_NEAR(tr.x[k][idx::kAlphaRate], v_ref, 1e-6);
  }
}

// Second order, large underdamped step towards the end of the range: the rate never exceeds
// rate_max and the overshoot stops at the hard stop, never beyond the range.
TEST(Servo, SecondOrderRespectsRateAndAngleLimits) {
  Scenario s = servoStep(-1.0, 1.55, 0.0, 1.55, 0.0, 1.0);
  s.vehicle.servo.response = ServoResponse::kSecondOrder;
  s.vehicle.servo.damping = 0.3;
  s.vehicle.servo.natural_frequency = 60.0;
  s.schedule.points = {{0.0, uniformCommand(-1.0, -1.0, 0.0)}, {0.01, uniformCommand(3.1, 1.55, 0.0)}};
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  const ServoParams& sv = s.vehicle.servo;
  double max_alpha = -10, max_beta = -10, max_v = 0;
  for (const auto& x : tr.x) {
    max_alpha = std::max(max_alpha, x[idx::kAlpha]);
    max_beta = std::max(max_beta, x[idx::kBeta]);
    max_v = std::max({max_v, std::abs(x[idx::kAlphaRate]), std::abs(x[idx::kBetaRate])});
  }
  EXPECT_LE(max_v, sv.rate_max * (1 + 1e-6));
  EXPECT_GT(max_v, sv.rate_max * 0.99);
  EXPECT_LE(max_alpha, sv.alpha_max + 1e-6);
  EXPECT_LE(max_beta, sv.beta_max + 1e-6);
  EXPECT_GT(max_alpha, 3.1);  // it did overshoot the command of 3.1 rad and reach the stop region
  EXPECT_NEAR(tr.x.back()[idx::kAlpha], 3.1, 1e-4);
  EXPECT_NEAR(tr.x.back()[idx::kBeta], 1.55, 1e-4);
}

// Rotor speed step: W(t) = c + (W0 - c) exp(-t / T_m), every rotor independently.
TEST(Rotor, StepMatchesFirstOrderLag) {
  Scenario s = baseScenario(0.3);
  s.gravity_W.setZero();
  s.vehicle.rotor.thrust_coefficient = 1e-12;  // keep the body (nearly) still; irrelevant to the lag
  s.integrator.rtol = 1e-10;
  s.integrator.atol = 1e-10;
  ActuatorCommand c0 = uniformCommand(0, 0, 100.0), c1 = c0;
  for (int j = 0; j < 8; ++j) c1.omega[j] = 100.0 + 110.0 * j;
  s.schedule.points = {{0.0, c0}, {0.05, c1}};
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  const double T = s.vehicle.rotor.time_constant;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k] - 0.05;
    for (int j = 0; j < 8; ++j) {
      const double ref = t <= 0 ? 100.0 : c1.omega[j] + (100.0 - c1.omega[j]) * std::exp(-t / T);
      EXPECT_NEAR(tr.x[k][idx::kOmega + j], ref, 1e-6 * std::max(1.0, ref));
    }
  }
}

// Ideal actuators follow the command at the tick itself.
TEST(Actuators, IdealFollowCommandsInstantly) {
  Scenario s = baseScenario(0.1);
  s.gravity_W.setZero();
  s.ideal_actuators = true;
  s.schedule.points = {{0.0, uniformCommand(0, 0, 0)}, {0.05, uniformCommand(1.0, -0.5, 800.0)}};
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const bool after = tr.t[k] >= 0.05 - 1e-12;
    EXPECT_EQ(tr.x[k][idx::kAlpha + 2], after ? 1.0 : 0.0);
    EXPECT_EQ(tr.x[k][idx::kBeta + 1], after ? -0.5 : 0.0);
    EXPECT_EQ(tr.x[k][idx::kOmega + 5], after ? 800.0 : 0.0);
  }
}

namespace {

// Second-order servo against its hard stops (issue 16, item 2): alpha in [-pi, 1], beta in
// [-1, pi/2]. alpha is commanded from -1 to the stop at 1 at t = 0.01 s: rate-limited at 10 rad/s
// it reaches the stop at about 0.21 s still moving at the rate limit, and the underdamped
// response (zeta 0.3) would carry it beyond; beta does the mirror image to its lower stop. At
// t_in = 0.215 s both commands move 0.01 rad back inside the range.
constexpr double kStopTIn = 0.215, kStopBack = 0.01;

Scenario hardStopScenario(IntegratorMethod method) {
  Scenario s = servoStep(0, 0, 0, 0, 0, 0.4);
  s.integrator.method = method;
  ServoParams& sv = s.vehicle.servo;
  sv.response = ServoResponse::kSecondOrder;
  sv.natural_frequency = 60.0;
  sv.damping = 0.3;
  sv.alpha_max = 1.0;
  sv.beta_min = -1.0;
  s.schedule.points = {{0.0, uniformCommand(-1.0, 1.0, 0.0)},
                       {0.01, uniformCommand(sv.alpha_max, sv.beta_min, 0.0)},
                       {kStopTIn, uniformCommand(sv.alpha_max - kStopBack, sv.beta_min + kStopBack, 0.0)}};
  return s;
}

// Second-order step response from rest at a0 to the command c, tau after the step (no limit
// reached): a = c + (a0 - c) e^{-z wn tau} (cos wd tau + z / sqrt(1 - z^2) sin wd tau).
double secondOrderFromRest(double a0, double c, double wn, double z, double tau) {
  const double wd = wn * std::sqrt(1 - z * z);
  return c + (a0 - c) * std::exp(-z * wn * tau) * (std::cos(wd * tau) + z / std::sqrt(1 - z * z) * std::sin(wd * tau));
}

}  // namespace

// At the stop the servo is at rest (a' = 0 and its rate state 0: a plastic stop), so when the
// command re-enters the range it leaves at once, along the second-order response from rest at the
// stop; the angle never leaves the range and the rate never exceeds rate_max, for every method
// (second-order servos always run the full state, whatever exact_actuators says).
TEST(Servo, SecondOrderLeavesHardStopAtOnce) {
  for (IntegratorMethod method :
       {IntegratorMethod::kCvodeAdams, IntegratorMethod::kCvodeBdf, IntegratorMethod::kArkodeErk, IntegratorMethod::kRk4}) {
    SCOPED_TRACE(methodName(method));
    const Scenario s = hardStopScenario(method);
    const ServoParams& sv = s.vehicle.servo;
    const auto tr = simulate(s);
    ASSERT_TRUE(tr.ok);
    double max_over = -1.0, max_v = 0.0, max_err = 0.0;
    long k_in = -1;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const StateVector& x = tr.x[k];
      for (int i = 0; i < 4; ++i) {
        max_over = std::max({max_over, x[idx::kAlpha + i] - sv.alpha_max, sv.beta_min - x[idx::kBeta + i]});
        max_v = std::max({max_v, std::abs(x[idx::kAlphaRate + i]), std::abs(x[idx::kBetaRate + i])});
      }
      if (std::abs(tr.t[k] - kStopTIn) < 1e-9) k_in = static_cast<long>(k);
      const double tau = tr.t[k] - kStopTIn;
      if (tau >= 0.0 && tau <= 0.1) {
        // From rest at the stop; the response stays within 0.01 rad of the command (below the
        // stop: its next peak is 0.01 e^{-2 pi z / sqrt(1 - z^2)} past it) and its rate within
        // 0.01 wn = 0.6 rad/s, so neither limit is reached again.
        const double a_ref = secondOrderFromRest(sv.alpha_max, sv.alpha_max - kStopBack, 60.0, 0.3, tau);
        const double b_ref = secondOrderFromRest(sv.beta_min, sv.beta_min + kStopBack, 60.0, 0.3, tau);
        max_err = std::max({max_err, std::abs(x[idx::kAlpha] - a_ref), std::abs(x[idx::kBeta] - b_ref)});
      }
    }
    ASSERT_GT(k_in, 0);
    std::printf("%s: max |a - a_ref| = %.3g rad, max beyond range %.3g rad, max |v| = %.17g rad/s, %ld restarts\n",
                methodName(method), max_err, max_over, max_v, tr.stats.restarts);
    // It did reach the stop: at rest there when the command re-enters.
    EXPECT_EQ(tr.x[k_in][idx::kAlpha], sv.alpha_max);
    EXPECT_EQ(tr.x[k_in][idx::kBeta], sv.beta_min);
    EXPECT_EQ(tr.x[k_in][idx::kAlphaRate], 0.0);
    EXPECT_EQ(tr.x[k_in][idx::kBetaRate], 0.0);
    // Off the stop one tick later, by what the response from rest has moved in that tick.
    const double moved = sv.alpha_max - secondOrderFromRest(sv.alpha_max, sv.alpha_max - kStopBack, 60.0, 0.3, 1e-3);
    EXPECT_LT(tr.x[k_in + 1][idx::kAlpha], sv.alpha_max - 0.9 * moved);
    EXPECT_GT(tr.x[k_in + 1][idx::kBeta], sv.beta_min + 0.9 * moved);
    // Global error of the integration at rtol = atol = 1e-10 (RK4, 0.1 ms steps: ~1e-15).
    EXPECT_LT(max_err, 1e-8);
    EXPECT_LE(max_over, 1e-12);
    EXPECT_LE(max_v, sv.rate_max);
    EXPECT_GT(max_v, sv.rate_max * 0.99);  // the rate limit was reached
  }
}
}  // namespace test_actuators
