// Continuous rotations across the alpha seam (docs/control.md, "Planning across the seam"), with
// default actuators: constant-rate rotations about pitch, roll, yaw and oblique axes, pitching
// back from upside down, and the seam machine's transitions (control/seam.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "morpheus/control/controller.hpp"
#include "test_util.hpp"
namespace test_seam {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Scenario closedLoop(double duration) {
  Scenario s = test::baseScenario(duration);
  s.mode = Scenario::ControlMode::kGeometric;
  s.schedule.points.clear();
  s.allocator.control_period = 1.0 / s.control_rate;
  return s;
}

// R_d(t) = exp(t [w]x) about the fixed point (0, 0, 2), starting at the desired state (w_B = w).
Scenario constantRate(const Eigen::Vector3d& w, double duration = 20.0) {
  Scenario s = closedLoop(duration);
  const Eigen::Vector3d p(0, 0, 2);
  s.initial.p_W = p;
  s.initial.w_B = w;
  s.trajectory.type = Trajectory::Type::kConstantRate;
  s.trajectory.rate_D = w;
  s.trajectory.poses = {{0.0, p, Eigen::Matrix3d::Identity()}};
  return s;
}

struct Flight {
  bool ok = true;
  double max_ep = 0.0, final_ep = 0.0, max_psi = 0.0;
  double max_alpha_step = 0.0;  // rad per tick, after the first tick
  double max_residual = 0.0;
  double max_df = 0.0;          // N, |f_B(actuators' state) - f_B commanded| (the force residual)
  double max_excess = -INFINITY;  // m, max over ticks of |e_p| - z (ErrorBound): <= 0 when explained
  long transits = 0, abandoned = 0;
};

// The body force the actuators' state gives: sum_i c_t (W_i1^2 + W_i2^2) u(alpha_i, beta_i).
Eigen::Vector3d actualForce_B(const Scenario& s, const StateVector& x) {
  const double ct = s.vehicle.rotor.thrust_coefficient;
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    const double w1 = x[idx::kOmega + 2 * i], w2 = x[idx::kOmega + 2 * i + 1];
    f += ct * (w1 * w1 + w2 * w2) * thrustDirection(x[idx::kAlpha + i], x[idx::kBeta + i]);
  }
  return f;
}

// The position error explained by the force residual. The translation law leaves
//   m e_p'' + k_v e_p' + k_p e_p = R df_B   (df_B: the body force the actuators' state gives less
// the commanded one; exactly, since the law uses the measured R and nothing else is unmodelled),
// so from e_p = e_p' = 0, e_p = h * (R df_B) with h = exp(-a t) sin(w_d t) / (m w_d), a = zeta w_n.
// With |h(t)| <= exp(-a t) / (m w_d) (triangle inequality on the vector convolution, isotropic
// gains): |e_p(t)| <= z(t), z' = -a z + |df_B| / (m w_d), z(0) = 0 (zeta < 1). Integrated per tick
// exactly for |df| held over the tick.
struct ErrorBound {
  double a = 0.0, gain = 0.0, decay = 1.0;
  double z = 0.0;
  explicit ErrorBound(const Scenario& s) {
    const double m = s.vehicle.mass, kp = s.gains.kp.x(), kv = s.gains.kv.x();
    const double wn = std::sqrt(kp / m), zeta = kv / (2.0 * std::sqrt(kp * m));
    a = zeta * wn;
    const double wd = wn * std::sqrt(std::max(1e-12, 1.0 - zeta * zeta));
    const double dt = 1.0 / s.control_rate;
    decay = std::exp(-a * dt);
    gain = (1.0 - decay) / (a * m * wd);
  }
  void step(double df) { z = z * decay + gain * df; }
};

Flight fly(const Scenario& s) {
  Simulation sim(s);
  Flight r;
  ErrorBound bound(s);
  ActuatorCommand prev;
  for (long k = 0;; ++k) {
    if (!sim.prepareTick()) {
      r.ok = false;
      break;
    }
    const ActuatorCommand& c = sim.command();
    if (k > 0) r.max_alpha_step = std::max(r.max_alpha_step, (c.alpha - prev.alpha).cwiseAbs().maxCoeff());
    prev = c;
    r.max_ep = std::max(r.max_ep, sim.errors().e_p.norm());
    r.max_psi = std::max(r.max_psi, sim.errors().psi);
    r.max_residual = std::max(r.max_residual, sim.allocation().residual);
    const double df = (actualForce_B(s, sim.state()) - sim.wrenchCommand().f_B).norm();
    r.max_df = std::max(r.max_df, df);
    r.max_excess = std::max(r.max_excess, sim.errors().e_p.norm() - bound.z);
    bound.step(df);
    if (k == s.numTicks()) break;
    if (!sim.integrateTick()) {
      r.ok = false;
      break;
    }
  }
  r.final_ep = sim.errors().e_p.norm();
  r.transits = sim.seam().transits;
  r.abandoned = sim.seam().abandoned;
  return r;
}

void report(const char* name, const Flight& f) {
  std::printf("%-28s max |e_p| %.4f m, final %.2e m, max Psi %.2e, max alpha step %.2e rad, max residual %.3f, "
              "max |df| %.3f N, max |e_p| - bound %.2e m, transits %ld, abandoned %ld\n",
              name, f.max_ep, f.final_ep, f.max_psi, f.max_alpha_step, f.max_residual, f.max_df, f.max_excess,
              f.transits, f.abandoned);
}

// What every rotation asserts: no alpha command step beyond the servo's rate_max dt, no transit
// abandoned, and the position error within the bound the force residual gives through the error
// dynamics (ErrorBound; 0.1 mm for the zero-order hold of the 1 kHz command).
void expectHonest(const Scenario& s, const Flight& f, const char* name) {
  EXPECT_LE(f.max_alpha_step, s.vehicle.servo.rate_max / s.control_rate * (1.0 + 1e-9)) << name;
  EXPECT_EQ(f.abandoned, 0) << name;
  EXPECT_LE(f.max_excess, 1e-4) << name;
}

}  // namespace

// Constant-rate rotations, 20 s, default actuators. About yaw the thrust stays along +z_B and
// about roll the directions cross the seam through gimbal lock (where alpha walks freely): no
// transit. About pitch and oblique axes every arm crosses once per revolution: the look-ahead
// starts each transit one fade-out plus one full ramp before the crossing; the arm's share fades
// to the others, which follow within their servo rate (the rate-limited allocation). Asserted:
// expectHonest (rate limit, no abandoned transit, the error explained by the force residual)
// and the 5 cm goal, which [-0.6 0.8 0.3] misses (0.085 m: asserted at the 10 cm of 1 rad/s;
// docs/control.md, "Planning across the seam").
TEST(ContinuousRotation, HalfRadianPerSecondAboutEveryAxis) {
  struct Case {
    const char* name;
    Eigen::Vector3d axis;
    bool crosses;  // the directions cross the seam away from lock: transits
    double goal;   // m
  };
  const Case cases[] = {{"pitch 0.5 rad/s", {0, 1, 0}, true, 0.05},
                        {"roll 0.5 rad/s", {1, 0, 0}, false, 0.05},
                        {"yaw 0.5 rad/s", {0, 0, 1}, false, 0.05},
                        {"oblique [0.6 0.8 0] 0.5", {0.6, 0.8, 0}, true, 0.05},
                        {"oblique [-0.6 0.8 0.3] 0.5", {-0.6, 0.8, 0.3}, true, 0.10}};
  for (const Case& c : cases) {
    const Scenario s = constantRate(0.5 * c.axis.normalized());
    const Flight f = fly(s);
    report(c.name, f);
    ASSERT_TRUE(f.ok) << c.name;
    expectHonest(s, f, c.name);
    EXPECT_LE(f.max_ep, c.goal) << c.name;
    EXPECT_EQ(f.transits > 0, c.crosses) << c.name;
  }
}

// 1 rad/s about pitch, roll, yaw and an oblique axis, 20 s: the 10 cm goal everywhere.
TEST(ContinuousRotation, OneRadianPerSecond) {
  const Eigen::Vector3d axes[] = {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}, {0.6, 0.8, 0}};
  for (const Eigen::Vector3d& a : axes) {
    const Scenario s = constantRate(a.normalized());
    const Flight f = fly(s);
    char name[64];
    std::snprintf(name, sizeof name, "[%.1f %.1f %.1f] 1 rad/s", a.x(), a.y(), a.z());
    report(name, f);
    ASSERT_TRUE(f.ok) << name;
    expectHonest(s, f, name);
    EXPECT_LE(f.max_ep, 0.10) << name;
  }
}

// Upside down by pitch (the arms split between the ends), then upright in 4 s (rest-to-rest
// quintic about y), then held: the arms at the end the directions turn away from need a transit,
// which the look-ahead starts as the rotation begins.
TEST(ContinuousRotation, PitchingBackFromUpsideDown) {
  for (const double sign : {1.0, -1.0}) {
    Scenario s = closedLoop(9.0);
    const Eigen::Vector3d p(0, 0, 2);
    s.initial.p_W = p;
    s.initial.q_WB = Eigen::Quaterniond(rpy(0, sign * (M_PI - 1e-6), 0));
    s.trajectory.type = Trajectory::Type::kPoses;
    s.trajectory.poses = {{0.0, p, rpy(0, sign * (M_PI - 1e-6), 0)}, {2.0, p, rpy(0, sign * (M_PI - 1e-6), 0)},
                          {6.0, p, rpy(0, 0, 0)}};
    const Flight f = fly(s);
    const char* name = sign > 0 ? "pitch back from +pi" : "pitch back from -pi";
    report(name, f);
    ASSERT_TRUE(f.ok);
    expectHonest(s, f, name);
    EXPECT_LE(f.max_ep, 0.05);  // the goal (0.73 m before the look-ahead)
    EXPECT_LE(f.final_ep, 1e-2);
  }
}


// A transit that cannot finish: pitching back from upside down (PitchingBackFromUpsideDown), the
// transit arm's alpha servo sticks where it is in the middle of its ramp (faults.events
// servo_stuck). Two ways:
//  - undetected (detection 1000 s): the allocation and the seam machine run as for a healthy
//    vehicle; the ramp's command reaches the far end, the servo does not, kSettle overruns twice
//    its budget (seamPhaseBudget: 8 servo time constants + 20 ms) and the transit is abandoned,
//    counted and warned about (SeamState::warn, which the run prints), the arm back in the
//    allocation at once (not excluded for the rest of the flight; not knowing of the fault, the
//    machine may start another transit of it, abandoned in turn, and the flight is lost:
//    the allocation drives an arm that does not move);
//  - detected after 20 ms: the run keeps the nominal allocation with the arm held at its stuck
//    angle (AlphaHolds: its thrust in that angle's half plane, the others carry the rest, the seam
//    guard and the gimbal-lock blend still on) and the machine abandons the transit at the next
//    tick (abandoned_held); the flight goes on and settles upright (final |e_p| < 1 cm).
struct StuckTransit {
  double t_stuck = -1.0, t_warn = -1.0, stuck_alpha = NAN, max_thrust_after = 0.0, final_ep = NAN, max_ep = 0.0;
  int arm = -1;
  long abandoned = 0, warnings = 0;
  bool held = false, rejoined = false, excluded_after = false;
};

StuckTransit flyStuckTransit(const Scenario& base, double detection_delay, const StuckTransit& when) {
  Scenario s = base;
  FaultEvent e;
  e.kind = FaultEvent::Kind::kServoStuck;
  e.t = when.t_stuck;
  e.arm = when.arm;
  e.servo = 0;  // alpha, stuck where it is
  e.detection_delay = detection_delay;
  s.faults.events.push_back(e);
  Simulation sim(s);
  StuckTransit r = when;
  const double dt = 1.0 / s.control_rate;
  for (long k = 0;; ++k) {
    EXPECT_TRUE(sim.prepareTick()) << sim.failure();
    if (!sim.failure().empty()) break;
    const double t = sim.time();
    const SeamState& st = sim.seam();
    if (st.warn) {
      ++r.warnings;
      if (r.t_warn < 0.0) {
        r.t_warn = t;
        r.held = st.abandoned_held;
        r.rejoined = !st.excludes(r.arm);  // back in the allocation at once
        EXPECT_EQ(st.abandoned_arm, r.arm);
      }
    }
    if (t >= r.t_stuck + dt && std::isnan(r.stuck_alpha)) r.stuck_alpha = sim.state()[idx::kAlpha + r.arm];
    if (r.t_warn >= 0.0 && t > r.t_warn + dt) {
      r.excluded_after = r.excluded_after || st.excludes(r.arm);
      r.max_thrust_after = std::max(r.max_thrust_after, sim.allocation().seam.thrust_cmd[r.arm]);
    }
    r.max_ep = std::max(r.max_ep, sim.errors().e_p.norm());
    if (k == s.numTicks()) break;
    EXPECT_TRUE(sim.integrateTick()) << sim.failure();
    if (!sim.failure().empty()) break;
  }
  r.final_ep = sim.errors().e_p.norm();
  r.abandoned = sim.seam().abandoned;
  return r;
}

TEST(ContinuousRotation, StuckServoMidTransitIsAbandonedWithAWarning) {
  Scenario s = closedLoop(9.0);
  const Eigen::Vector3d p(0, 0, 2);
  s.initial.p_W = p;
  s.initial.q_WB = Eigen::Quaterniond(rpy(0, M_PI - 1e-6, 0));
  s.trajectory.type = Trajectory::Type::kPoses;
  s.trajectory.poses = {{0.0, p, rpy(0, M_PI - 1e-6, 0)}, {2.0, p, rpy(0, M_PI - 1e-6, 0)}, {6.0, p, rpy(0, 0, 0)}};
  // The healthy flight: when the first transit is halfway through its ramp (300 of its ~630 ticks).
  StuckTransit when;
  {
    Simulation sim(s);
    for (long k = 0; k < s.numTicks() && when.arm < 0; ++k) {
      ASSERT_TRUE(sim.prepareTick());
      const SeamState& st = sim.seam();
      if (st.phase == SeamState::Phase::kRamp && st.phase_ticks == 300) {
        when.t_stuck = sim.time();
        when.arm = st.transit_arm;
      }
      ASSERT_TRUE(sim.integrateTick());
    }
  }
  ASSERT_GE(when.arm, 0) << "no transit in the healthy flight";
  const Model model(s.vehicle);
  const AllocatorConfig cfg = s.allocator;
  const double settle = seamPhaseBudget(SeamState::Phase::kSettle, model, cfg),
               ramp = seamPhaseBudget(SeamState::Phase::kRamp, model, cfg), dt = 1.0 / s.control_rate;
  const ServoParams& sv = s.vehicle.servo;
  for (const double delay : {1e3, 0.02}) {
    SCOPED_TRACE(delay);
    const StuckTransit f = flyStuckTransit(s, delay, when);
    std::printf("alpha of arm %d stuck at %.3f s (%.3f rad, mid-ramp), detection %g s: abandoned at %.3f s (%s), "
                "%ld abandoned; the arm's thrust command after: up to %.2f N; max |e_p| %.4f m, final %.2e m\n",
                f.arm + 1, f.t_stuck, f.stuck_alpha, delay, f.t_warn, f.held ? "held" : "overrun", f.abandoned,
                f.max_thrust_after, f.max_ep, f.final_ep);
    ASSERT_GE(f.t_warn, 0.0) << "the transit was never abandoned";
    EXPECT_GT(f.stuck_alpha, sv.alpha_min + 0.1);  // stuck inside the range, away from its ends
    EXPECT_LT(f.stuck_alpha, sv.alpha_max - 0.1);
    EXPECT_EQ(f.abandoned, f.warnings);  // one warning per abandoned transit
    EXPECT_GE(f.abandoned, 1);
    EXPECT_TRUE(f.rejoined);
    if (delay > 1.0) {  // overrun: the ramp's command reaches the end, then kSettle overruns 2 budgets
      EXPECT_FALSE(f.held);
      EXPECT_GT(f.t_warn, f.t_stuck + 2.0 * settle);
      EXPECT_LT(f.t_warn, f.t_stuck + ramp + 2.0 * settle + 2.0 * dt);
      EXPECT_GT(f.max_thrust_after, 0.5);  // N: back in the allocation
    } else {  // held: abandoned at the tick after the controller learns of it
      EXPECT_TRUE(f.held);
      EXPECT_FALSE(f.excluded_after);  // a held arm never transits again
      EXPECT_NEAR(f.t_warn, f.t_stuck + delay + dt, 1.5 * dt);
      EXPECT_LT(f.final_ep, 1e-2);  // upright on three arms: it settles (as PitchingBackFromUpsideDown)
    }
  }
}
}  // namespace test_seam
