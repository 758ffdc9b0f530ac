// Two independent integrators agree: CVODE and ARKODE (full 37-state integration restarted at
// every tick with a stop time, or exact actuators with the 13 body states) against fixed-step
// RK4 on the full state with 100 substeps per tick, on an open-loop manoeuvre whose commands
// change at every 1 kHz tick.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "test_util.hpp"
namespace test_integration {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using morpheus::test::baseScenario;
using morpheus::test::simulate;
using morpheus::test::uniformCommand;

namespace {

Scenario manoeuvre(IntegratorMethod method) {
  Scenario s = baseScenario(4.0);
  s.integrator.method = method;
  s.integrator.substeps = 100;
  s.schedule.interpolation = OpenLoopSchedule::Interpolation::kLinear;  // new command every tick
  // A flight-like open-loop manoeuvre: every arm tilted alike (a net force, no lever torque),
  // the collective speed around hover, and a co-axial speed difference that yaws the body.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ua(-0.15, 0.15), uw(598.0, 615.0), ud(-8.0, 8.0);
  for (int n = 0; n <= 8; ++n) {
    ActuatorCommand c;
    const double a = ua(rng), b = ua(rng), w = uw(rng), d = ud(rng);
    c.alpha.setConstant(a);
    c.beta.setConstant(b);
    for (int j = 0; j < 8; ++j) c.omega[j] = w + (j % 2 == 0 ? d : -d);
    s.schedule.points.push_back({0.5 * n, c});
  }
  s.schedule.points.erase(s.schedule.points.begin());  // drop baseScenario's zero point
  return s;
}

}  // namespace

TEST(CvodeVsRk4, OpenLoopManoeuvreAgreesWithinMicrometre) {
  const auto ref = simulate(manoeuvre(IntegratorMethod::kRk4));
  ASSERT_TRUE(ref.ok);
  // The manoeuvre must actually move and turn the vehicle.
  EXPECT_GT(ref.x.back().segment<3>(idx::kP).norm(), 1.0);
  EXPECT_GT(ref.x.back().segment<3>(idx::kW).norm(), 0.01);
  std::printf("manoeuvre: final p_W = [%g, %g, %g] m, |w_B| = %g rad/s\n", ref.x.back()[0], ref.x.back()[1],
              ref.x.back()[2], ref.x.back().segment<3>(idx::kW).norm());
  for (IntegratorMethod method :
       {IntegratorMethod::kCvodeAdams, IntegratorMethod::kCvodeBdf, IntegratorMethod::kArkodeErk}) {
    for (bool exact : {true, false}) {
      Scenario sc = manoeuvre(method);  // default tolerances
      sc.integrator.exact_actuators = exact;
      const auto tr = simulate(sc);
      ASSERT_TRUE(tr.ok);
      ASSERT_EQ(tr.x.size(), ref.x.size());
      double max_dp = 0.0;
      for (std::size_t k = 0; k < tr.x.size(); ++k) {
        max_dp = std::max(max_dp, (tr.x[k].segment<3>(idx::kP) - ref.x[k].segment<3>(idx::kP)).norm());
      }
      std::printf("%s, exact_actuators %d: max |dp| = %.3g m, %.2f RHS/tick, %ld restarts\n", methodName(method), exact,
                  max_dp, double(tr.stats.rhs_evals) / double(tr.stats.ticks), tr.stats.restarts);
      EXPECT_LE(max_dp, 1e-6) << methodName(method) << " exact_actuators " << exact;
      EXPECT_EQ(tr.stats.ticks, 4000);
      EXPECT_EQ(tr.stats.exact_actuators, exact);
      // The input changes at every tick: the full-state CVODE restarts at each and ARKODE resets
      // at each; with exact actuators both keep one history from start to end (ARKODE: 6 RHS
      // evaluations per tick, Dormand-Prince's first stage the last one's).
      const bool keeps = exact;
      EXPECT_EQ(tr.stats.restarts, keeps ? 1 : 4000) << methodName(method) << " exact_actuators " << exact;
      EXPECT_GT(tr.stats.rhs_evals, tr.stats.ticks);  // statistics accumulate across restarts
    }
  }
  // CVODE's own first-step estimate at every restart (reuse_initial_step off) meets it too.
  Scenario plain = manoeuvre(IntegratorMethod::kCvodeAdams);
  plain.integrator.reuse_initial_step = false;
  plain.integrator.exact_actuators = false;  // (with exact actuators there is a single start)
  const auto tr = simulate(plain);
  ASSERT_TRUE(tr.ok);
  double max_dp = 0.0;
  for (std::size_t k = 0; k < tr.x.size(); ++k) {
    max_dp = std::max(max_dp, (tr.x[k].segment<3>(idx::kP) - ref.x[k].segment<3>(idx::kP)).norm());
  }
  EXPECT_LE(max_dp, 1e-6) << "reuse_initial_step = false";
}

// Keeping CVODE's history across ticks with an unchanged input gives the same trajectory as
// restarting at every tick (to integration tolerance), with far fewer RHS evaluations.
TEST(CvodeHistory, ContinuingEqualsRestartingUnderHeldInput) {
  Scenario s = baseScenario(3.0);
  s.schedule.points.front().cmd = uniformCommand(0.05, -0.04, 610.0);
  s.initial.w_B = Eigen::Vector3d(0.2, -0.1, 0.3);
  Scenario r = s;
  r.integrator.continue_history = false;
  const auto a = simulate(s), b = simulate(r);
  ASSERT_TRUE(a.ok && b.ok);
  double max_dp = 0.0;
  for (std::size_t k = 0; k < a.x.size(); ++k) {
    max_dp = std::max(max_dp, (a.x[k].segment<3>(idx::kP) - b.x[k].segment<3>(idx::kP)).norm());
  }
  EXPECT_LT(max_dp, 1e-6);
  EXPECT_LT(a.stats.restarts, b.stats.restarts / 10);
  EXPECT_LT(a.stats.rhs_evals, b.stats.rhs_evals);
}

// RK4's global error falls as h^4: halving h cuts the difference to a finer reference ~16x.
TEST(Rk4, FourthOrderConvergence) {
  auto run = [](int substeps) {
    Scenario s = manoeuvre(IntegratorMethod::kRk4);
    s.duration = 1.0;
    s.integrator.substeps = substeps;
    return simulate(s).x.back();
  };
  const StateVector fine = run(64);
  const double e1 = (run(2) - fine).segment<3>(idx::kP).norm();
  const double e2 = (run(4) - fine).segment<3>(idx::kP).norm();
  ASSERT_GT(e2, 0.0);
  EXPECT_GT(e1 / e2, 10.0);
  EXPECT_LT(e1 / e2, 24.0);
}

// The error control is translation invariant (the position's error weight does not grow with the
// distance from the world origin): the same manoeuvre flown 1 km away follows the same relative
// trajectory. With a relative tolerance on |p_W| it would be allowed 1000 times the error per step.
TEST(CvodeExactActuators, TrajectoryRelativeToStartDoesNotDependOnTheOrigin) {
  Scenario near = manoeuvre(IntegratorMethod::kCvodeAdams);
  Scenario far = near;
  const Eigen::Vector3d offset(1000.0, -2000.0, 500.0);
  far.initial.p_W += offset;
  const auto a = simulate(near), b = simulate(far);
  ASSERT_TRUE(a.ok && b.ok);
  const auto ref = simulate(manoeuvre(IntegratorMethod::kRk4));
  double max_d = 0.0, max_ref = 0.0;
  for (std::size_t k = 0; k < a.x.size(); ++k) {
    const Eigen::Vector3d pa = a.x[k].segment<3>(idx::kP), pb = b.x[k].segment<3>(idx::kP) - offset;
    max_d = std::max(max_d, (pa - pb).norm());
    max_ref = std::max(max_ref, (pb - ref.x[k].segment<3>(idx::kP)).norm());
  }
  std::printf("1 km from the origin: max |dp| against the same flight at the origin %.3g m, against RK4 %.3g m\n",
              max_d, max_ref);
  // Both runs carry the integration error of the default tolerances (< 1e-6 m, above); the far one
  // must take the same steps: only rounding of the larger coordinates separates them.
  EXPECT_LE(max_ref, 1e-6);
  EXPECT_LE(max_d, 1e-8);  // measured 2e-10 m: rounding of coordinates ~2000 m (ulp 4.5e-13 m)
}
}  // namespace test_integration
