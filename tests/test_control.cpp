// Closed loop: the geometric controller's error dynamics, its region of attraction, the
// gimbal-lock hybrid, trajectory derivatives, and the paper's scenarios with default actuators.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <random>

#include "morpheus/control/controller.hpp"
#include "morpheus/control/trajectory.hpp"
#include "test_util.hpp"
namespace test_control {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

const std::string kScenarios = std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/";

Scenario closedLoop(double duration) {
  Scenario s = test::baseScenario(duration);
  s.mode = Scenario::ControlMode::kGeometric;
  s.schedule.points.clear();
  s.allocator.control_period = 1.0 / s.control_rate;
  return s;
}

Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The paper's printed law (eq. des_force_moment), to show that it does not give the error dynamics.
WrenchCommand paperLaw(const Model& m, const ControllerGains& k, const StateVector& x, const DesiredState& d) {
  const TrackingErrors e = trackingErrors(x, d);
  const Eigen::Matrix3d R = rotationWB(x);
  const Eigen::Vector3d w = x.segment<3>(idx::kW);
  WrenchCommand u;
  u.f_B = -R.transpose() * (-k.kp.cwiseProduct(e.e_p) - k.kv.cwiseProduct(e.e_v) - m.mass * m.g_W + m.mass * d.a_W);
  const Eigen::Matrix3d RtRd = R.transpose() * d.R_WD;
  u.tau_B = -k.kR.cwiseProduct(e.e_R) - k.kw.cwiseProduct(e.e_w) + w.cross(m.J_B * w) -
            (m.J_B * w).cross(RtRd * d.w_D) - RtRd * d.dw_D;
  return u;
}

struct ErrorDynamicsResidual {
  double force = 0.0;   // |m e_v' + K_v e_v + K_p e_p|, N
  double torque = 0.0;  // |J e_w' + K_R e_R + K_w e_w|, N m
};

// Residual of the closed-loop error dynamics at a state, for a wrench command realised through
// the allocator with ideal actuators: the derivatives are the plant's at that instant.
ErrorDynamicsResidual residual(const Model& m, const Allocator& alloc, const ControllerGains& k, const StateVector& x0,
                               const DesiredState& d, const WrenchCommand& u) {
  Vector6 w;
  w << u.f_B, u.tau_B;
  const AllocationResult a = alloc.allocate(w, x0);
  StateVector x = x0;
  setActuatorsToCommand(a.cmd, x);
  StateVector xdot;
  rhs(m, a.cmd, x.data(), xdot.data());
  const TrackingErrors e = trackingErrors(x, d);
  const Eigen::Matrix3d R = rotationWB(x);
  const Eigen::Vector3d wB = x.segment<3>(idx::kW);
  const Eigen::Vector3d wd_B = R.transpose() * d.R_WD * d.w_D;
  // d/dt (R^T R_d w_d) = -w x (R^T R_d w_d) + R^T R_d w_d'
  const Eigen::Vector3d dwd_B = -wB.cross(wd_B) + R.transpose() * d.R_WD * d.dw_D;
  const Eigen::Vector3d dev = xdot.segment<3>(idx::kV) - d.a_W;
  const Eigen::Vector3d dew = xdot.segment<3>(idx::kW) - dwd_B;
  ErrorDynamicsResidual r;
  r.force = (m.mass * dev + k.kv.cwiseProduct(e.e_v) + k.kp.cwiseProduct(e.e_p)).norm();
  r.torque = (m.J_B * dew + k.kR.cwiseProduct(e.e_R) + k.kw.cwiseProduct(e.e_w)).norm();
  return r;
}

}  // namespace

// Along a simulated run on a smooth pose-to-pose trajectory (feed-forward a_d, w_d, w_d' all
// nonzero), with ideal actuators and no saturation, the plant's derivatives at every control tick
// satisfy m e_v' = -K_p e_p - K_v e_v and J e_w' = -K_R e_R - K_w e_w exactly (the allocation is
// exact to ~1e-12 and equal co-axial speeds leave no drag or gyroscopic torque). The paper's
// printed law, evaluated at the same states, leaves residuals of tens of newtons.
TEST(ErrorDynamics, HoldWithCorrectedSignsAndFailWithPaperSigns) {
  Scenario s = closedLoop(4.0);
  s.ideal_actuators = true;
  s.vehicle.inertia << 0.06, 0.002, -0.001, 0.002, 0.05, 0.003, -0.001, 0.003, 0.1;  // full inertia
  s.gains.kp = Eigen::Vector3d(10, 12, 14);
  s.gains.kv = Eigen::Vector3d(6, 7, 8);
  s.gains.kR = Eigen::Vector3d(1.2, 1.5, 1.0);
  s.gains.kw = Eigen::Vector3d(0.4, 0.5, 0.3);
  s.initial.p_W = Eigen::Vector3d(0.1, -0.2, 1.0);
  s.initial.q_WB = Eigen::Quaterniond(rpy(0.2, -0.1, 0.3));
  s.initial.w_B = Eigen::Vector3d(0.3, -0.2, 0.1);
  s.trajectory.type = Trajectory::Type::kPoses;
  s.trajectory.poses = {{0.0, Eigen::Vector3d(0, 0, 1), rpy(0, 0, 0)},
                        {3.0, Eigen::Vector3d(1.0, 0.5, 1.5), rpy(0.6, -0.4, 1.2)}};
  Simulation sim(s);
  const Model& m = sim.model();
  const Allocator& alloc = *sim.allocator();
  double max_f = 0, max_t = 0, min_paper_f = INFINITY, max_paper_f = 0, max_paper_t = 0;
  for (long k = 0; k < s.numTicks(); ++k) {
    ASSERT_TRUE(sim.prepareTick());
    ASSERT_FALSE(sim.allocation().saturated);
    const StateVector& x = sim.state();
    const DesiredState d = s.trajectory.at(sim.time());
    const auto r = residual(m, alloc, s.gains, x, d, geometricControl(m, s.gains, x, d));
    max_f = std::max(max_f, r.force);
    max_t = std::max(max_t, r.torque);
    const auto rp = residual(m, alloc, s.gains, x, d, paperLaw(m, s.gains, x, d));
    min_paper_f = std::min(min_paper_f, rp.force);
    max_paper_f = std::max(max_paper_f, rp.force);
    max_paper_t = std::max(max_paper_t, rp.torque);
    ASSERT_TRUE(sim.integrateTick());
  }
  // Allocation and IK are exact to ~1e-12 relative on wrenches of ~30 N.
  EXPECT_LT(max_f, 1e-9);
  EXPECT_LT(max_t, 1e-9);
  // The paper's force sign flips gravity compensation: residual about 2 m g.
  EXPECT_GT(min_paper_f, 1.5 * m.mass * 9.81);
  std::printf("error dynamics: corrected law residual %.2e N, %.2e N m; paper's printed law %.2f N, %.3f N m\n", max_f,
              max_t, min_paper_f, max_paper_t);
  EXPECT_GT(max_paper_t, 0.1);  // w_d' reaches ~1 rad/s^2 here: the w_d' term alone is off by ~1 N m
  // The run tracked: the controller actually closed the loop.
  EXPECT_LT(sim.errors().e_p.norm(), 0.05);
}

// Region of attraction (Lee et al.'s attitude result, which holds here because translation
// decouples): 1000 random initial attitudes with Psi(0) < 2 (a quarter of them > 1.9),
// |e_w(0)|^2 inside 2 kR / lambda_max(J) (2 - Psi(0)), ideal actuators, no saturation: every run
// converges to Psi < 1e-6 within 10 s and W = 1/2 e_w' J e_w + kR Psi does not increase beyond
// the zero-order-hold bound: W' = -kw |e_w|^2 + e_w . (tau_held - tau_d(t)), and over one tick
// |tau_held - tau_d(t)| <= |tau_d(t_{k+1}) - tau_d(t_k)|, so W may rise by at most
// max|e_w| |delta tau_d| dt per tick (plus RK4 error, far below 1e-12 W(0)).
TEST(RegionOfAttraction, ThousandRandomAttitudesConverge) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  Scenario s = closedLoop(10.0);
  s.ideal_actuators = true;
  // The premise is an exact allocation: the hybrid's alpha step limit near gimbal lock models the
  // servo rate, which ideal actuators do not have, so it is off here (and the residual checked).
  s.allocator.gimbal_lock_hybrid = false;
  s.integrator.method = IntegratorMethod::kRk4;
  s.integrator.substeps = 1;  // 1 ms RK4: local error ~ (w dt)^5 << tolerance used below
  const double kR = 1.5, kw = 0.5;
  s.gains.kR.setConstant(kR);
  s.gains.kw.setConstant(kw);
  s.initial.p_W = Eigen::Vector3d(0, 0, 5);
  s.trajectory.type = Trajectory::Type::kSetpoints;
  s.trajectory.poses = {{0.0, Eigen::Vector3d(0, 0, 5), Eigen::Matrix3d::Identity()}};
  const Eigen::Matrix3d J = s.vehicle.inertia;
  const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J).eigenvalues().maxCoeff();
  int n_high = 0;
  double worst_time = 0.0, worst_rise = 0.0;
  for (int run = 0; run < 1000; ++run) {
    // Rotation angle: a quarter near pi (Psi > 1.9 <=> theta > 2.69 rad), the rest uniform.
    const double theta = run % 4 == 0 ? 2.70 + (M_PI - 1e-3 - 2.70) * u01(rng) : (M_PI - 1e-3) * u01(rng);
    const Eigen::Vector3d axis = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    const double psi0 = 1.0 - std::cos(theta);
    n_high += psi0 > 1.9 ? 1 : 0;
    const double wmax = std::sqrt(2.0 * kR / lmax * (2.0 - psi0));
    const Eigen::Vector3d wdir = Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
    s.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
    s.initial.w_B = 0.9 * wmax * u01(rng) * wdir;
    Simulation sim(s);
    const double W0 = 0.5 * s.initial.w_B.dot(J * s.initial.w_B) + kR * psi0;
    double W_prev = W0, ew_prev = 0.0;
    Eigen::Vector3d tau_prev = Eigen::Vector3d::Zero();
    bool converged = false;
    for (long k = 0; k < s.numTicks(); ++k) {
      ASSERT_TRUE(sim.prepareTick());
      ASSERT_FALSE(sim.allocation().saturated) << "run " << run;
      ASSERT_LT(sim.allocation().residual, 1e-9) << "run " << run;
      const TrackingErrors& e = sim.errors();
      const double W = 0.5 * e.e_w.dot(J * e.e_w) + kR * e.psi;
      const Eigen::Vector3d tau = sim.wrenchCommand().tau_B;
      if (k > 0) {
        const double zoh = (ew_prev + e.e_w.norm()) * (tau - tau_prev).norm() * sim.dt();
        worst_rise = std::max(worst_rise, (W - W_prev) / W0);
        ASSERT_LE(W, W_prev + zoh + 1e-12 * W0) << "run " << run << ", t = " << sim.time() << " W_prev " << W_prev
                                                 << " |ew| " << e.e_w.norm() << " dtau " << (tau - tau_prev).norm()
                                                 << " psi " << e.psi << " sat " << sim.allocation().saturated
                                                 << " res " << sim.allocation().residual << " blend " << sim.allocation().lock_blend;
      }
      W_prev = W;
      ew_prev = e.e_w.norm();
      tau_prev = tau;
      if (e.psi < 1e-6) {
        converged = true;
        worst_time = std::max(worst_time, sim.time());
        break;
      }
      ASSERT_TRUE(sim.integrateTick());
    }
    ASSERT_TRUE(converged) << "run " << run << ": Psi(0) = " << psi0;
  }
  EXPECT_GE(n_high, 100);
  std::printf("region of attraction: 1000 runs, slowest to Psi < 1e-6: %.3f s, largest W rise per tick %.2e W(0)\n",
              worst_time, worst_rise);
}

// Trajectory derivatives are analytic: compare with central differences.
TEST(Trajectory, PosesDerivativesMatchFiniteDifferences) {
  Trajectory tr;
  tr.type = Trajectory::Type::kPoses;
  tr.poses = {{1.0, Eigen::Vector3d(0, 0, 1), rpy(0.1, 0.2, 0.3)}, {3.0, Eigen::Vector3d(2, -1, 2), rpy(-0.5, 0.4, 2.0)}};
  const double h = 1e-5;
  for (double t = 1.05; t < 3.0; t += 0.17) {
    const DesiredState d = tr.at(t), dp = tr.at(t + h), dm = tr.at(t - h);
    EXPECT_LT((d.v_W - (dp.p_W - dm.p_W) / (2 * h)).norm(), 1e-8);
    EXPECT_LT((d.a_W - (dp.v_W - dm.v_W) / (2 * h)).norm(), 1e-6);
    const Eigen::Matrix3d dR = (dp.R_WD - dm.R_WD) / (2 * h);
    const Eigen::Matrix3d W = d.R_WD.transpose() * dR;  // = [w_D]x
    EXPECT_LT((vee(W) - d.w_D).norm(), 1e-8);
    EXPECT_LT((d.dw_D - (dp.w_D - dm.w_D) / (2 * h)).norm(), 1e-6);
  }
  // Rest to rest: zero velocity at both ends, the end pose reached.
  EXPECT_LT(tr.at(1.0).v_W.norm() + tr.at(3.0).v_W.norm() + tr.at(3.0).w_D.norm(), 1e-12);
  EXPECT_LT((tr.at(3.0 - 1e-12).R_WD - tr.poses[1].R_WD).norm(), 1e-9);
}

TEST(Trajectory, ConstantRateRotation) {
  Trajectory tr;
  tr.type = Trajectory::Type::kConstantRate;
  tr.poses = {{0.0, Eigen::Vector3d(1, 2, 3), rpy(0.1, 0.2, 0.3)}};
  tr.rate_D = Eigen::Vector3d(0.2, -0.5, 1.0);
  const DesiredState d = tr.at(2.0);
  const Eigen::Matrix3d ref = tr.poses[0].R_WD * Eigen::AngleAxisd(2.0 * tr.rate_D.norm(), tr.rate_D.normalized()).toRotationMatrix();
  EXPECT_LT((d.R_WD - ref).norm(), 1e-12);
  EXPECT_EQ(d.w_D, tr.rate_D);
  EXPECT_EQ(d.p_W, tr.poses[0].p_W);
}

namespace {

struct LockRun {
  double max_alpha_step_locked = 0.0;  // rad per tick while lock_blend == 1
  double max_alpha_step = 0.0;         // rad per tick, any
  double max_ep = 0.0, final_theta = 0.0, max_theta_after_settle = 0.0;
};

LockRun runLock(bool hybrid) {
  Scenario s = loadScenario(kScenarios + "gimbal_lock.yaml");
  s.allocator.gimbal_lock_hybrid = hybrid;
  s.allocator.alpha_step_limit = hybrid;  // without both: the nearest-solution IK the hybrid replaces
  Simulation sim(s);
  LockRun r;
  ActuatorCommand prev;
  for (long k = 0;; ++k) {
    EXPECT_TRUE(sim.prepareTick());
    if (k > 0) {
      const double step = (sim.command().alpha - prev.alpha).cwiseAbs().maxCoeff();
      r.max_alpha_step = std::max(r.max_alpha_step, step);
      if (sim.allocation().lock_blend >= 1.0) r.max_alpha_step_locked = std::max(r.max_alpha_step_locked, step);
    }
    prev = sim.command();
    r.max_ep = std::max(r.max_ep, sim.errors().e_p.norm());
    // 2.5 s after each step (at 3, 6, 9 s) the attitude has settled.
    const double tm = std::fmod(sim.time(), 3.0);
    if (sim.time() > 3.0 && tm > 2.5) r.max_theta_after_settle = std::max(r.max_theta_after_settle, sim.errors().theta);
    if (k == s.numTicks()) break;
    EXPECT_TRUE(sim.integrateTick());
  }
  r.final_theta = sim.errors().theta;
  return r;
}

}  // namespace

// Rolled 90 degrees (thrust along y_B, every beta at -90 degrees), yaw steps of 5 degrees about
// z_B: with the hybrid the yaw tracks and the commanded alpha never moves faster than the servo
// can (rate_max dt per tick); without it the commands ask for large alpha swings.
TEST(GimbalLock, HybridTracksYawStepsWithinServoRate) {
  const double dt = 1e-3, rate = VehicleParams{}.servo.rate_max;
  const LockRun h = runLock(true);
  EXPECT_LE(h.max_alpha_step_locked, rate * dt * (1 + 1e-9));
  EXPECT_LE(h.max_alpha_step, rate * dt * (1 + 1e-9));
  EXPECT_LT(h.final_theta, 1e-3);
  EXPECT_LT(h.max_theta_after_settle, 5e-3);
  EXPECT_LT(h.max_ep, 0.02);
  const LockRun n = runLock(false);
  std::printf("gimbal lock: hybrid max alpha_cmd step %.4f rad/tick, max |e_p| %.4f m; without: %.4f rad/tick, %.4f m\n",
              h.max_alpha_step, h.max_ep, n.max_alpha_step, n.max_ep);
  EXPECT_GT(n.max_alpha_step, 10 * rate * dt);  // what the hybrid prevents
}

// The paper's scenarios with the default (non-ideal) servos and rotors.
TEST(DefaultActuators, HoverHoldsWithinAMillimetre) {
  // Start 3 cm off the setpoint and tilted, so that holding is not the trivial equilibrium.
  const Scenario s = loadScenario(kScenarios + "hover.yaml",
                                  {"initial_state.position=[0.02, -0.02, 0.98]", "initial_state.rpy=[0.1, -0.1, 0.2]"});
  Simulation sim(s);
  double max_ep = 0, max_psi = 0;
  for (long k = 0;; ++k) {
    ASSERT_TRUE(sim.prepareTick());
    if (sim.time() > 5.0) {
      max_ep = std::max(max_ep, sim.errors().e_p.norm());
      max_psi = std::max(max_psi, sim.errors().psi);
    }
    if (k == s.numTicks()) break;
    ASSERT_TRUE(sim.integrateTick());
  }
  EXPECT_LT(max_ep, 1e-3);
  EXPECT_LT(max_psi, 1e-6);
}

TEST(DefaultActuators, FlipConvergesAndPoseStepsSettle) {
  for (const char* name : {"flip.yaml", "pose_steps.yaml"}) {
    const Scenario s = loadScenario(kScenarios + name);
    ASSERT_FALSE(s.ideal_actuators);
    Simulation sim(s);
    for (long k = 0; k < s.numTicks(); ++k) {
      ASSERT_TRUE(sim.prepareTick());
      ASSERT_TRUE(sim.integrateTick());
    }
    ASSERT_TRUE(sim.prepareTick());
    EXPECT_LT(sim.errors().psi, 1e-6) << name;
    EXPECT_LT(sim.errors().e_p.norm(), 2e-3) << name;
  }
}
}  // namespace test_control
