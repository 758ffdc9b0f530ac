// The alpha seam (issue 16, item 1; docs/control.md, "The alpha seam"): upside down every arm's
// thrust points along -z_B, where alpha = +-pi meet at the ends of the default servo range. With
// default actuators: inverted hover with offsets in several directions and with yaw, a slow roll
// through 180 degrees and back, and the region of attraction over 200 attitudes.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>

#include "morpheus/control/controller.hpp"
#include "test_util.hpp"
namespace test_inverted {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Closed loop, default actuators and gains (kp = 12, kv = 8, m = 3 kg), 1 kHz.
Scenario closedLoop(double duration) {
  Scenario s = test::baseScenario(duration);
  s.mode = Scenario::ControlMode::kGeometric;
  s.schedule.points.clear();
  s.allocator.control_period = 1.0 / s.control_rate;
  s.trajectory.type = Trajectory::Type::kSetpoints;
  return s;
}

struct SeamRun {
  bool ok = true;
  double max_ep = 0.0, final_ep = 0.0, final_psi = 0.0;
  double max_alpha_step = 0.0;   // rad per tick, after the first tick
  double max_step_ratio = 0.0;   // alpha step / the servo's rate_max dt, or near lock / (rate_max dt / s_i)
  double max_alpha_span = 0.0;   // rad, largest (max - min) of one arm's alpha command over the run
  double max_residual = 0.0;
  long transits = 0;
};

SeamRun run(const Scenario& s) {
  Simulation sim(s);
  SeamRun r;
  ActuatorCommand prev;
  Vector4 lo = Vector4::Constant(INFINITY), hi = Vector4::Constant(-INFINITY);
  for (long k = 0;; ++k) {
    if (!sim.prepareTick()) {
      r.ok = false;
      break;
    }
    const ActuatorCommand& c = sim.command();
    if (k > 0) {
      r.max_alpha_step = std::max(r.max_alpha_step, (c.alpha - prev.alpha).cwiseAbs().maxCoeff());
      const double rate_dt = s.vehicle.servo.rate_max / s.control_rate;
      for (int i = 0; i < kNumArms; ++i) {
        const double blend = sim.allocation().arm_blend[i];
        const double limit = blend > 0.0 ? rate_dt / blend : rate_dt;
        r.max_step_ratio = std::max(r.max_step_ratio, std::abs(c.alpha[i] - prev.alpha[i]) / limit);
      }
    }
    prev = c;
    lo = lo.cwiseMin(c.alpha);
    hi = hi.cwiseMax(c.alpha);
    r.max_ep = std::max(r.max_ep, sim.errors().e_p.norm());
    r.max_residual = std::max(r.max_residual, sim.allocation().residual);
    if (k == s.numTicks()) break;
    if (!sim.integrateTick()) {
      r.ok = false;
      break;
    }
  }
  r.final_ep = sim.errors().e_p.norm();
  r.final_psi = sim.errors().psi;
  r.max_alpha_span = (hi - lo).maxCoeff();
  r.transits = sim.seam().transits;
  return r;
}

Scenario invertedHover(const Eigen::Vector3d& offset, double yaw, double duration = 6.0) {
  Scenario s = closedLoop(duration);
  const Eigen::Vector3d p_d(0, 0, 1);
  s.initial.p_W = p_d + offset;
  s.initial.q_WB = Eigen::Quaterniond(rpy(M_PI, 0, yaw));
  s.trajectory.poses = {{0.0, p_d, rpy(M_PI, 0, yaw)}};
  return s;
}

}  // namespace

// Upside down, default actuators, 1 cm off the setpoint along +x, -x, a diagonal (and z), and with
// yaw 0.7 rad. Bound: with an exact allocation the error obeys m e'' + kv e' + kp e = 0 per axis,
// w_n = sqrt(kp / m) = 2 rad/s, zeta = kv / (2 sqrt(kp m)) = 0.667: from rest the error never
// exceeds e0 (overshoot exp(-zeta pi / sqrt(1 - zeta^2)) = 6 %, below the start) and its
// envelope is e0 exp(-zeta w_n t) / sqrt(1 - zeta^2) = 1.34 e0 exp(-1.33 t): 4.5e-4 e0 at 6 s.
// The servo and rotor lags (20 and 30 ms) are 25x faster than 1 / w_n = 0.5 s and add a few
// per cent: max |e_p| <= 1.1 e0, final |e_p| <= 2e-3 e0. Every alpha command step is within the
// servo's rate_max dt, and no arm's alpha command moves by more than the seam margin (a sweep
// across the range would be 2 pi). Without the seam guard (the old allocation) the +x case loses
// the vehicle.
TEST(InvertedHover, HoldsWithDefaultActuators) {
  const double e0 = 0.01, rate_dt = VehicleParams{}.servo.rate_max * 1e-3;
  const double d = e0 / std::sqrt(2.0);
  struct Case {
    const char* name;
    Eigen::Vector3d offset;
    double yaw;
  };
  const Case cases[] = {{"+x", {e0, 0, 0}, 0.0},        {"-x", {-e0, 0, 0}, 0.0},     {"+y", {0, e0, 0}, 0.0},
                        {"diagonal", {d, -d, 0}, 0.0},  {"-x-y", {-d, -d, 0}, 0.0},   {"z", {0, 0, e0}, 0.0},
                        {"+x, yaw 0.7", {e0, 0, 0}, 0.7}, {"diagonal, yaw -2", {-d, d, 0}, -2.0}};
  for (const Case& c : cases) {
    const SeamRun r = run(invertedHover(c.offset, c.yaw));
    ASSERT_TRUE(r.ok) << c.name;
    EXPECT_LE(r.max_ep, 1.1 * e0) << c.name;
    EXPECT_LE(r.final_ep, 2e-3 * e0) << c.name;
    EXPECT_LE(r.max_alpha_step, rate_dt * (1 + 1e-9)) << c.name;
    EXPECT_LE(r.max_alpha_span, AllocatorConfig{}.seam_margin) << c.name;
    EXPECT_EQ(r.transits, 0) << c.name;  // the arms start split between the ends: no transit needed
    std::printf("inverted hover %-18s max |e_p| %.5f m, final %.2e m, max alpha step %.2e rad, span %.2e rad\n", c.name,
                r.max_ep, r.final_ep, r.max_alpha_step, r.max_alpha_span);
  }
  Scenario old = invertedHover(Eigen::Vector3d(e0, 0, 0), 0.0, 3.0);
  old.allocator.seam_guard = false;
  old.allocator.alpha_step_limit = false;  // the nearest-solution IK as it was
  const SeamRun r = run(old);
  EXPECT_GT(r.max_ep, 1.0);                      // the defect: tens of metres
  EXPECT_GT(r.max_alpha_step, 2 * M_PI - 0.1);  // alpha_cmd jumps from -pi to +pi in one tick
  std::printf("inverted hover +x without the seam guard: max |e_p| %.2f m, max alpha step %.3f rad\n", r.max_ep,
              r.max_alpha_step);
}

namespace {

// Roll about x_B from `r0` to `r1` and back through 90 degree rest-to-rest quintic segments of
// `seg` seconds, holding `hold` seconds at the far end, position fixed at (0, 0, 1).
Scenario slowRoll(double r1, double seg, double hold) {
  const Eigen::Vector3d p(0, 0, 1);
  Scenario s = closedLoop(4 * seg + hold + 3.0);
  s.initial.p_W = p;
  s.trajectory.type = Trajectory::Type::kPoses;
  const double h = r1 / 2;
  s.trajectory.poses = {{0.0, p, rpy(0, 0, 0)},          {seg, p, rpy(h, 0, 0)},
                        {2 * seg, p, rpy(r1, 0, 0)},     {2 * seg + hold, p, rpy(r1, 0, 0)},
                        {3 * seg + hold, p, rpy(h, 0, 0)}, {4 * seg + hold, p, rpy(0, 0, 0)}};
  return s;
}

}  // namespace

// A slow roll 0 -> 180 -> 0 degrees (90 degrees per 4 s segment, 2 s upside down), default
// actuators. Through 90 degrees each arm passes gimbal lock (beta = -+pi/2) and its alpha walks
// from 0 to the arm's preferred end (arms 1, 3 to +pi, arms 2, 4 to -pi) and back; upside down
// the arms are split between the ends, so any force along x_B is exact. Bound: the commanded
// wrench is met (residual ~0 away from lock), and what moves the position is the servo lag: a
// thrust direction turning at the roll rate w_r lags by w_r T_s, a force error of m g w_r T_s
// (quintic peak w_r = 1.875 (pi/2) / 4 s = 0.74 rad/s: 29.4 x 0.74 x 0.02 = 0.43 N), and a
// force error r moves the position by at most 1.06 r / kp (the step response of the error
// system, 6 % overshoot): 0.038 m. The hybrid's transient residual at lock adds its own
// r / kp; the test allows 0.05 m in all. Alpha steps stay within rate_max dt, except in the
// hybrid's blend near lock, whose limit is rate_max dt / s_i (s_i < 1: there alpha barely moves
// the thrust); a sweep across the range would show as an alpha command span of 2 pi, the walk
// through lock spans pi. The old allocation (seam guard off) jumps 2 pi and loses metres.
TEST(InvertedHover, SlowRollThrough180AndBack) {
  const double rate_dt = VehicleParams{}.servo.rate_max * 1e-3;
  const SeamRun r = run(slowRoll(M_PI, 4.0, 2.0));
  ASSERT_TRUE(r.ok);
  std::printf("slow roll 0 -> 180 -> 0 deg: max |e_p| %.4f m, final %.2e m, final Psi %.1e, max alpha step %.2e rad, "
              "span %.3f rad, max residual %.3f, transits %ld\n",
              r.max_ep, r.final_ep, r.final_psi, r.max_alpha_step, r.max_alpha_span, r.max_residual, r.transits);
  EXPECT_LE(r.max_ep, 0.05);
  EXPECT_LE(r.final_ep, 1e-3);
  EXPECT_LE(r.final_psi, 1e-6);
  EXPECT_LE(r.max_step_ratio, 1 + 1e-9);
  EXPECT_LE(r.max_alpha_step, 1.01 * rate_dt);
  EXPECT_LE(r.max_alpha_span, M_PI + AllocatorConfig{}.seam_margin);
  EXPECT_EQ(r.transits, 0);
  Scenario old = slowRoll(M_PI, 4.0, 2.0);
  old.allocator.seam_guard = false;
  old.allocator.alpha_step_limit = false;
  const SeamRun o = run(old);
  std::printf("slow roll without the seam guard: max |e_p| %.4f m, max alpha step %.3f rad, span %.3f rad\n", o.max_ep,
              o.max_alpha_step, o.max_alpha_span);
  EXPECT_GT(o.max_alpha_step, 2 * M_PI - 0.1);  // the old allocation jumps across the range
  EXPECT_GT(o.max_ep, 1.0);
}

// Region of attraction with default actuators: 240 random initial attitudes drawn as in
// RegionOfAttraction.ThousandRandomAttitudesConverge (a quarter with theta > 2.70 rad, Psi(0) >
// 1.9, i.e. near upside down about a random axis, plus 24 within 0.05 rad of rolled or pitched
// upside down), |e_w(0)| up to 0.9 of Lee et al.'s bound, position held at (0, 0, 5). The
// Lyapunov bound does not apply (actuator lag, the seam's redistribution and transits), so the
// test asks for what it protects: every run converges to Psi < 1e-6 and |e_p| < 1 mm within 10 s,
// no run leaves 1 m of the setpoint, and reports the slowest. RK4, one step per 1 ms tick (the
// actuator time constants are 20-30 dt).
TEST(InvertedHover, RegionOfAttractionWithDefaultActuators) {
  std::mt19937 rng(2025);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  Scenario s = closedLoop(10.0);
  s.integrator.method = IntegratorMethod::kRk4;
  s.integrator.substeps = 1;
  const double kR = s.gains.kR.x();
  s.initial.p_W = Eigen::Vector3d(0, 0, 5);
  s.trajectory.poses = {{0.0, s.initial.p_W, Eigen::Matrix3d::Identity()}};
  const Eigen::Matrix3d J = s.vehicle.inertia;
  const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J).eigenvalues().maxCoeff();
  const int runs = 240;
  double slowest = 0.0, worst_ep = 0.0, psi_slowest = 0.0;
  int n_high = 0;
  long transits = 0;
  for (int run = 0; run < runs; ++run) {
    double theta = run % 4 == 0 ? 2.70 + (M_PI - 1e-3 - 2.70) * u01(rng) : (M_PI - 1e-3) * u01(rng);
    Eigen::Vector3d axis = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    if (run % 10 == 5) {  // near rolled or pitched upside down: the seam itself
      theta = M_PI - 0.05 * u01(rng);
      axis = (run % 20 == 5 ? Eigen::Vector3d(1, 0.05 * n01(rng), 0.05 * n01(rng))
                            : Eigen::Vector3d(0.05 * n01(rng), 1, 0.05 * n01(rng)))
                 .normalized();
    }
    const double psi0 = 1.0 - std::cos(theta);
    n_high += psi0 > 1.9 ? 1 : 0;
    const double wmax = std::sqrt(2.0 * kR / lmax * (2.0 - psi0));
    s.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
    s.initial.w_B = 0.9 * wmax * u01(rng) * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    Simulation sim(s);
    bool converged = false;
    for (long k = 0; k < s.numTicks(); ++k) {
      ASSERT_TRUE(sim.prepareTick()) << "run " << run;
      worst_ep = std::max(worst_ep, sim.errors().e_p.norm());
      if (sim.errors().psi < 1e-6 && sim.errors().e_p.norm() < 1e-3) {
        converged = true;
        if (sim.time() > slowest) {
          slowest = sim.time();
          psi_slowest = psi0;
        }
        break;
      }
      ASSERT_TRUE(sim.integrateTick()) << "run " << run;
    }
    transits += sim.seam().transits;
    ASSERT_TRUE(converged) << "run " << run << ": Psi(0) = " << psi0 << ", Psi " << sim.errors().psi << ", |e_p| "
                           << sim.errors().e_p.norm();
  }
  EXPECT_GE(n_high, 60);
  EXPECT_LT(worst_ep, 1.0);
  std::printf("region of attraction, default actuators: %d runs (%d with Psi(0) > 1.9), slowest to Psi < 1e-6 and "
              "|e_p| < 1 mm: %.3f s (Psi(0) = %.4f), largest |e_p| %.3f m, %ld transits\n",
              runs, n_high, slowest, psi_slowest, worst_ep, transits);
  ::testing::Test::RecordProperty("slowest_convergence_s", std::to_string(slowest));
}

// A transit: pitched 1.5 rad with the setpoint at 3.1 rad (nearly upside down by pitch), every
// arm's alpha walks to -pi together, all four then sit at the same end, where a force along
// +x_B is out of reach. One arm (arm 1, preferred end +pi) leaves the allocation, its rotors go
// to speed_min and, once its thrust is below 1 % of T_max, its alpha command ramps at rate_max dt
// to +pi; then it rejoins. While any arm's alpha command moves in transit its thrust is below
// 1 % T_max (no sweep with the thrust on), the transit takes about 2 pi / rate_max = 0.63 s plus
// the spin-down and spin-up, and the position is held (the attitude step itself moves it by a few cm).
TEST(InvertedHover, TransitCrossesTheSeamWithTheThrustOff) {
  Scenario s = closedLoop(6.0);
  const Eigen::Vector3d p(0, 0, 1);
  s.initial.p_W = p;
  s.initial.q_WB = Eigen::Quaterniond(rpy(0, 1.5, 0));
  s.trajectory.poses = {{0.0, p, rpy(0, 3.1, 0)}};
  Simulation sim(s);
  const Allocator& alloc = *sim.allocator();
  const double ct = s.vehicle.rotor.thrust_coefficient, t_max = alloc.maxArmThrust();
  long transit_ticks = 0;
  double max_ep = 0.0, max_thrust_moving = 0.0;
  ActuatorCommand prev = sim.command();
  for (long k = 0; k < s.numTicks(); ++k) {
    ASSERT_TRUE(sim.prepareTick());
    const int j = sim.allocation().transit_arm;
    // Out of the allocation (kRamp, kSettle) the arm turns; in kSpinDown and kSpinUp its share
    // fades out and in, and its alpha follows that share within the servo's rate.
    const SeamState::Phase ph = sim.seam().phase;
    if (j >= 0 && (ph == SeamState::Phase::kRamp || ph == SeamState::Phase::kSettle)) {
      ++transit_ticks;
      const StateVector& x = sim.state();
      const double w1 = x[idx::kOmega + 2 * j], w2 = x[idx::kOmega + 2 * j + 1];
      if (sim.command().alpha[j] != prev.alpha[j]) {
        max_thrust_moving = std::max(max_thrust_moving, ct * (w1 * w1 + w2 * w2));
        EXPECT_LE(std::abs(sim.command().alpha[j] - prev.alpha[j]), s.vehicle.servo.rate_max * 1e-3 * (1 + 1e-9));
      }
    }
    prev = sim.command();
    max_ep = std::max(max_ep, sim.errors().e_p.norm());
    ASSERT_TRUE(sim.integrateTick());
  }
  ASSERT_TRUE(sim.prepareTick());
  std::printf("transit: %ld transits, %ld ticks with an arm out, thrust while turning <= %.3f N, max |e_p| %.4f m, "
              "final |e_p| %.2e m, final Psi %.1e\n",
              sim.seam().transits, transit_ticks, max_thrust_moving, max_ep, sim.errors().e_p.norm(), sim.errors().psi);
  EXPECT_GE(sim.seam().transits, 1);
  EXPECT_GT(transit_ticks, 630);               // 2 pi / (rate_max dt) ramp ticks at least
  EXPECT_LE(max_thrust_moving, 0.01 * t_max);  // the spin-down criterion
  EXPECT_LT(max_ep, 0.15);
  EXPECT_LT(sim.errors().e_p.norm(), 1e-3);
  EXPECT_LT(sim.errors().psi, 1e-6);
}
}  // namespace test_inverted
