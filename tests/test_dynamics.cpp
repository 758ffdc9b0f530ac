// Rigid-body and wrench-map properties of lib/morpheus/model/dynamics.cpp, against closed forms,
// conservation laws and an independent per-rotor computation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "morpheus/model/dynamics.hpp"
#include "test_util.hpp"
namespace test_dynamics {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using morpheus::test::baseScenario;
using morpheus::test::simulate;
using morpheus::test::uniformCommand;

namespace {

Eigen::Vector3d angularMomentumW(const Model& m, const StateVector& x) {
  // R_WB (J w_B + sum_j h_j), h_j = I_r s_j W_j u_i
  Eigen::Vector3d h_B = m.J_B * x.segment<3>(idx::kW);
  for (int j = 0; j < kNumRotors; ++j) {
    const int i = j / 2;
    h_B += m.params.rotor.inertia * m.spin[j] * x[idx::kOmega + j] *
           thrustDirection(x[idx::kAlpha + i], x[idx::kBeta + i]);
  }
  return rotationWB(x) * h_B;
}

double rotationalEnergy(const Model& m, const StateVector& x) {
  const Eigen::Vector3d w = x.segment<3>(idx::kW);
  return 0.5 * w.dot(m.J_B * w);
}

}  // namespace

// Torque-free tumbling about a near-intermediate axis of an asymmetric body, rotors off and
// gravity off: L_W and E are invariants of Euler's equations; the intermediate axis is unstable
// (Dzhanibekov effect), so w_y must change sign during the run.
class TumblingTest : public ::testing::TestWithParam<IntegratorMethod> {};

TEST_P(TumblingTest, ConservesMomentumAndEnergyAndFlips) {
  Scenario s = baseScenario(60.0, 100.0);
  s.gravity_W.setZero();
  s.vehicle.inertia = Eigen::Vector3d(0.05, 0.08, 0.11).asDiagonal();
  s.initial.w_B = Eigen::Vector3d(0.02, 3.0, 0.02);
  s.integrator.method = GetParam();
  s.integrator.rtol = 1e-13;
  s.integrator.atol = 1e-13;
  s.integrator.max_steps = 100000;
  s.integrator.substeps = 200;  // RK4: h = 50 us, local error ~ (w h)^5 ~ 3e-20
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  const Model m(s.vehicle, false, s.gravity_W);
  const Eigen::Vector3d L0 = angularMomentumW(m, tr.x.front());
  const double E0 = rotationalEnergy(m, tr.x.front());
  double max_dL = 0.0, max_dE = 0.0;
  bool positive = false, negative = false;
  for (const auto& x : tr.x) {
    max_dL = std::max(max_dL, (angularMomentumW(m, x) - L0).norm() / L0.norm());
    max_dE = std::max(max_dE, std::abs(rotationalEnergy(m, x) - E0) / E0);
    positive = positive || x[idx::kW + 1] > 2.0;
    negative = negative || x[idx::kW + 1] < -2.0;
  }
  EXPECT_LT(max_dL, 1e-9);
  EXPECT_LT(max_dE, 1e-9);
  EXPECT_TRUE(positive && negative) << "no intermediate-axis flip";
}

INSTANTIATE_TEST_SUITE_P(Methods, TumblingTest,
                         ::testing::Values(IntegratorMethod::kCvodeAdams, IntegratorMethod::kCvodeBdf,
                                           IntegratorMethod::kRk4));

// Free fall from a moving start: p(t) = p0 + v0 t + g t^2 / 2.
TEST(FreeFall, MatchesClosedForm) {
  for (IntegratorMethod method : {IntegratorMethod::kCvodeAdams, IntegratorMethod::kRk4}) {
    Scenario s = baseScenario(5.0);
    s.integrator.method = method;
    // Tolerances well below the 1e-8 m target: the check is of the dynamics, not of CVODE's
    // default error control (relative 1e-8 of |p| ~ 100 m would allow 1e-6 m per step).
    s.integrator.rtol = 1e-13;
    s.integrator.atol = 1e-13;
    s.initial.p_W = Eigen::Vector3d(1.0, -2.0, 100.0);
    s.initial.v_W = Eigen::Vector3d(0.5, 0.25, 3.0);
    const auto tr = simulate(s);
    ASSERT_TRUE(tr.ok);
    double max_err = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const double t = tr.t[k];
      const Eigen::Vector3d p = s.initial.p_W + s.initial.v_W * t + 0.5 * s.gravity_W * t * t;
      max_err = std::max(max_err, (tr.x[k].segment<3>(idx::kP) - p).norm());
    }
    EXPECT_LT(max_err, 1e-8) << methodName(method);
  }
}

// Constant thrust straight up (alpha = beta = 0, every rotor at W): z'' = 8 c_t W^2 / m - g.
TEST(ConstantThrustClimb, MatchesClosedForm) {
  for (bool ideal : {true, false}) {
    Scenario s = baseScenario(5.0);
    s.ideal_actuators = ideal;
    const double W = 700.0;
    s.schedule.points.front().cmd = uniformCommand(0.0, 0.0, W);
    const auto tr = simulate(s);
    ASSERT_TRUE(tr.ok);
    const double az = 8.0 * s.vehicle.rotor.thrust_coefficient * W * W / s.vehicle.mass + s.gravity_W.z();
    ASSERT_GT(az, 1.0);
    double max_err = 0.0;
    for (std::size_t k = 0; k < tr.t.size(); ++k) {
      const double t = tr.t[k];
      const Eigen::Vector3d p(0.0, 0.0, 0.5 * az * t * t);
      max_err = std::max(max_err, (tr.x[k].segment<3>(idx::kP) - p).norm());
      EXPECT_NEAR(tr.x[k][idx::kW], 0.0, 1e-12);
    }
    EXPECT_LT(max_err, 1e-8) << (ideal ? "ideal" : "default actuators");
  }
}

// The thrust direction is R_y(alpha) R_x(beta) e_z = [sin a cos b, -sin b, cos a cos b], and
// the analytic partial derivatives agree with central differences.
TEST(ThrustDirection, MatchesRotationProductAndDerivatives) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ua(-M_PI, M_PI), ub(-M_PI / 2, M_PI / 2);
  for (int n = 0; n < 1000; ++n) {
    const double a = ua(rng), b = ub(rng);
    const Eigen::Vector3d u = thrustDirection(a, b);
    const Eigen::Vector3d ref =
        (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitX())) *
        Eigen::Vector3d::UnitZ();
    EXPECT_LT((u - ref).norm(), 1e-15);
    EXPECT_LT((u - Eigen::Vector3d(std::sin(a) * std::cos(b), -std::sin(b), std::cos(a) * std::cos(b))).norm(), 1e-15);
    const double h = 1e-6;
    const Eigen::Vector3d da = (thrustDirection(a + h, b) - thrustDirection(a - h, b)) / (2 * h);
    const Eigen::Vector3d db = (thrustDirection(a, b + h) - thrustDirection(a, b - h)) / (2 * h);
    EXPECT_LT((da - thrustDirectionDAlpha(a, b)).norm(), 1e-9);
    EXPECT_LT((db - thrustDirectionDBeta(a, b)).norm(), 1e-9);
  }
}

// The wrench map equals an independent sum over the 8 rotors: force c_t W^2 u, lever torque
// p x f, and drag reaction -s c_q W^2 u (upper rotor spins along +u, lower along -u).
TEST(WrenchMap, EqualsPerRotorSum) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ua(-M_PI, M_PI), ub(-M_PI / 2, M_PI / 2), uw(0.0, 1000.0),
      ul(-0.4, 0.4);
  VehicleParams p;
  for (int n = 0; n < 500; ++n) {
    for (auto& arm : p.arm_positions) arm = Eigen::Vector3d(ul(rng), ul(rng), ul(rng));  // general, lz != 0
    const Model m(p);
    StateVector x = StateVector::Zero();
    x[idx::kQ] = 1.0;
    ActuatorCommand cmd;
    for (int i = 0; i < 4; ++i) {
      cmd.alpha[i] = ua(rng);
      cmd.beta[i] = ub(rng);
    }
    for (int j = 0; j < 8; ++j) cmd.omega[j] = uw(rng);
    setActuatorsToCommand(cmd, x);  // at steady state: actuator derivatives vanish
    StateVector xdot;
    BodyWrench w;
    rhs(m, cmd, x.data(), xdot.data(), &w);
    Eigen::Vector3d f = Eigen::Vector3d::Zero(), tau = Eigen::Vector3d::Zero();
    for (int j = 0; j < 8; ++j) {
      const int i = j / 2;
      const double s = (j % 2 == 0) ? 1.0 : -1.0;
      const Eigen::Vector3d u =
          (Eigen::AngleAxisd(cmd.alpha[i], Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(cmd.beta[i], Eigen::Vector3d::UnitX())) *
          Eigen::Vector3d::UnitZ();
      const double W2 = cmd.omega[j] * cmd.omega[j];
      const Eigen::Vector3d fj = p.rotor.thrust_coefficient * W2 * u;
      f += fj;
      tau += p.arm_positions[i].cross(fj) - s * p.rotor.drag_coefficient * W2 * u;
    }
    const double scale = 80.0;
    EXPECT_LT((w.f_B - f).norm(), 1e-12 * scale);
    EXPECT_LT((w.tau_B() - tau).norm(), 1e-12 * scale);
    EXPECT_LT(w.tau_rotor_B.norm(), 1e-15);  // w = 0 and actuators at rest
    // The dynamics use this wrench: m v' = m g + R f, J w' = tau (w = 0).
    EXPECT_LT((xdot.segment<3>(idx::kV) - (m.g_W + f / m.mass)).norm(), 1e-12);
    EXPECT_LT((m.J_B * xdot.segment<3>(idx::kW) - tau).norm(), 1e-12);
  }
}

// Equal co-axial speeds: the two drag reactions cancel exactly, whatever the gimbal angles.
TEST(WrenchMap, EqualCoaxialSpeedsCancelDrag) {
  const Model m{VehicleParams{}};
  StateVector x = StateVector::Zero();
  x[idx::kQ] = 1.0;
  ActuatorCommand cmd = uniformCommand(0.7, -0.3, 0.0);
  for (int i = 0; i < 4; ++i) cmd.omega[2 * i] = cmd.omega[2 * i + 1] = 300.0 + 150.0 * i;
  setActuatorsToCommand(cmd, x);
  StateVector xdot;
  BodyWrench w;
  rhs(m, cmd, x.data(), xdot.data(), &w);
  EXPECT_EQ(w.tau_drag_B.norm(), 0.0);
  // Unequal: the net drag torque of arm 0 is -c_q (W_u^2 - W_l^2) u.
  cmd.omega[0] = 500.0;
  cmd.omega[1] = 400.0;
  for (int j = 2; j < 8; ++j) cmd.omega[j] = 0.0;
  setActuatorsToCommand(cmd, x);
  rhs(m, cmd, x.data(), xdot.data(), &w);
  const Eigen::Vector3d expected = -m.params.rotor.drag_coefficient * (500.0 * 500.0 - 400.0 * 400.0) *
                                   thrustDirection(0.7, -0.3);
  EXPECT_LT((w.tau_drag_B - expected).norm(), 1e-15);
}

// With the aerodynamic coefficients zeroed, only internal torques act (rotor spin-up, gimbal
// turning the spinning rotors): the total angular momentum R_WB (J w + sum h) is conserved.
// This exercises every rotor-reaction term (h' and w x h) with servos and rotors moving.
TEST(RotorGyroscopics, TotalAngularMomentumConserved) {
  Scenario s = baseScenario(3.0);
  s.gravity_W.setZero();
  s.vehicle.inertia << 0.06, 0.004, -0.002, 0.004, 0.05, 0.003, -0.002, 0.003, 0.1;
  s.vehicle.rotor.thrust_coefficient = 0.0;
  s.vehicle.rotor.drag_coefficient = 0.0;
  s.vehicle.rotor.inertia = 2e-3;  // large, so that the reaction torques dominate
  s.initial.w_B = Eigen::Vector3d(0.3, -0.2, 0.5);
  s.integrator.rtol = 1e-12;
  s.integrator.atol = 1e-12;
  s.schedule.interpolation = OpenLoopSchedule::Interpolation::kLinear;
  ActuatorCommand c0 = uniformCommand(0.0, 0.0, 200.0);
  c0.omega[1] = 100.0;  // arm 1 unbalanced from the start
  ActuatorCommand c1 = c0;
  c1.alpha << 0.8, -0.5, 0.3, 1.2;
  c1.beta << -0.6, 0.4, 0.9, -1.0;
  c1.omega << 900, 300, 100, 700, 500, 500, 800, 50;
  s.schedule.points = {{0.0, c0}, {1.5, c1}, {3.0, c0}};
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  const Model m(s.vehicle, false, s.gravity_W);
  const Eigen::Vector3d L0 = angularMomentumW(m, tr.x.front());
  double max_dL = 0.0, max_rate = 0.0;
  for (const auto& x : tr.x) {
    max_dL = std::max(max_dL, (angularMomentumW(m, x) - L0).norm());
    max_rate = std::max(max_rate, (x.segment<3>(idx::kW) - tr.x.front().segment<3>(idx::kW)).norm());
  }
  EXPECT_GT(max_rate, 0.5) << "the test must move the body";
  EXPECT_LT(max_dL, 1e-8 * L0.norm() + 1e-9);
}

// q' = 1/2 q (x) [0, w]: a constant body rate about a fixed axis gives q(t) = q0 (x) exp(w t / 2).
TEST(Kinematics, ConstantRateRotationMatchesExponential) {
  Scenario s = baseScenario(2.0);
  s.gravity_W.setZero();
  s.vehicle.inertia = Eigen::Vector3d(0.05, 0.05, 0.05).asDiagonal();  // sphere: w stays constant
  const Eigen::Vector3d w(0.4, -1.1, 2.3);
  s.initial.w_B = w;
  s.initial.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  s.integrator.rtol = 1e-12;
  s.integrator.atol = 1e-12;
  const auto tr = simulate(s);
  ASSERT_TRUE(tr.ok);
  for (std::size_t k = 0; k < tr.t.size(); k += 100) {
    const Eigen::Quaterniond q_ref =
        s.initial.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * tr.t[k], w.normalized()));
    const Eigen::Quaterniond q = quaternionWB(tr.x[k]);
    EXPECT_LT(q.angularDistance(q_ref), 1e-9) << "t = " << tr.t[k];
  }
}

// RK4's stages get their gimbal sines and cosines by angle addition from the step's start
// (gimbalTrigFrom): they must equal std::sin/std::cos of the stage's angles to rounding, for
// differences below and above the 0.25 rad polynomial range, and the right-hand side with
// them must equal the one without.
TEST(Dynamics, GimbalTrigByAngleAdditionEqualsDirect) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> ang(-3.0, 3.0), small(-0.3, 0.3), u(-1.0, 1.0);
  const Model m(VehicleParams{});
  double worst = 0.0, worst_rhs = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    StateVector x0 = StateVector::Zero(), x1;
    x0[idx::kQ] = 1.0;
    for (int i = 0; i < 4; ++i) {
      x0[idx::kAlpha + i] = ang(rng);
      x0[idx::kBeta + i] = 0.5 * ang(rng);
    }
    for (int j = 0; j < 8; ++j) x0[idx::kOmega + j] = 600.0 + 20.0 * u(rng);
    x0.segment<3>(idx::kW) << u(rng), u(rng), u(rng);
    x1 = x0;
    const double scale = trial % 4 == 0 ? 1.0 : 1e-3;  // mostly stage-sized differences
    for (int k = 0; k < 8; ++k) x1[idx::kAlpha + k] += scale * small(rng);
    GimbalTrig g0, direct, added;
    gimbalTrig(x0.data(), g0);
    gimbalTrig(x1.data(), direct);
    gimbalTrigFrom(x1.data(), x0.data(), g0, added);
    for (int i = 0; i < 4; ++i) {
      for (double d : {direct.sa[i] - added.sa[i], direct.ca[i] - added.ca[i], direct.sb[i] - added.sb[i],
                       direct.cb[i] - added.cb[i]}) {
        worst = std::max(worst, std::abs(d));
      }
    }
    ActuatorCommand c;
    StateVector f_direct, f_added;
    rhs(m, c, x1.data(), f_direct.data());
    rhs(m, c, x1.data(), f_added.data(), nullptr, &added);
    worst_rhs = std::max(worst_rhs, (f_direct - f_added).cwiseAbs().maxCoeff() / (1.0 + f_direct.cwiseAbs().maxCoeff()));
  }
  std::printf("gimbal trig by angle addition: worst |difference| %.2e, right-hand side %.2e (relative)\n", worst,
              worst_rhs);
  // Angle addition: a few roundings of unit-size products, i.e. a few 1e-16.
  EXPECT_LT(worst, 1e-15);
  EXPECT_LT(worst_rhs, 1e-13);
}

namespace {

// Torque-free (gravity, thrust and drag off) open loop with eight different rotor speeds and
// gimbal steps at 0.2, 0.45 and 0.7 s: every step changes the rotors' momentum h_B relative to
// the body, in magnitude (speeds) and direction (gimbal angles).
Scenario momentumJumps(IntegratorMethod method, double duration = 1.0) {
  Scenario s = baseScenario(duration);
  s.integrator.method = method;
  s.gravity_W.setZero();
  s.vehicle.inertia << 0.06, 0.004, -0.002, 0.004, 0.05, 0.003, -0.002, 0.003, 0.1;
  s.vehicle.rotor.thrust_coefficient = 0.0;
  s.vehicle.rotor.drag_coefficient = 0.0;
  s.vehicle.rotor.inertia = 2e-4;
  s.initial.w_B = Eigen::Vector3d(0.3, -0.2, 0.5);
  s.integrator.rtol = 1e-12;
  s.integrator.atol = 1e-12;
  ActuatorCommand c0, c1, c2, c3;
  c0.alpha << 0.1, -0.2, 0.3, 0.0;
  c0.beta << 0.0, 0.2, -0.1, 0.3;
  c0.omega << 100, 200, 300, 400, 500, 600, 700, 800;
  c1 = c0;
  c1.omega << 900, 50, 100, 700, 550, 450, 800, 150;
  c2 = c1;
  c2.alpha << 0.8, -0.5, 0.3, 1.2;
  c2.beta << -0.6, 0.4, 0.9, -1.0;
  c3 = c2;
  c3.alpha << -0.4, 0.6, -0.9, 0.2;
  c3.omega << 300, 800, 650, 50, 100, 900, 250, 500;
  s.schedule.points = {{0.0, c0}, {0.2, c1}, {0.45, c2}, {0.7, c3}};
  return s;
}

}  // namespace

// Ideal actuators: at each jump of the rotor momentum the body takes up -dh (the impulsive limit
// of the lag model), so the total angular momentum R_WB (J w + h) is conserved across every jump,
// to the integration's tolerance (issue 10). Without the exchange it changed by up to 0.36 N m s here.
TEST(IdealActuators, MomentumExchangeConservesTotalAngularMomentum) {
  for (IntegratorMethod method : {IntegratorMethod::kCvodeAdams, IntegratorMethod::kCvodeBdf, IntegratorMethod::kArkodeErk}) {
    SCOPED_TRACE(methodName(method));
    Scenario s = momentumJumps(method);
    s.ideal_actuators = true;
    const auto tr = simulate(s);
    ASSERT_TRUE(tr.ok);
    const Model m(s.vehicle, true, s.gravity_W);
    const Eigen::Vector3d L0 = angularMomentumW(m, tr.x.front());
    double max_dL = 0.0, max_LB = 0.0, max_w = 0.0, max_dh = 0.0;
    for (std::size_t k = 0; k < tr.x.size(); ++k) {
      const StateVector& x = tr.x[k];
      max_dL = std::max(max_dL, (angularMomentumW(m, x) - L0).norm());
      max_LB = std::max(max_LB, angularMomentumW(m, x).norm());
      max_w = std::max(max_w, x.segment<3>(idx::kW).norm());
      if (k > 0) max_dh = std::max(max_dh, (rotorMomentum(m, x.data()) - rotorMomentum(m, tr.x[k - 1].data())).norm());
    }
    // Each step's local error is at most rtol |y_i| + atol per component: on q_WB (|q| = 1) a
    // rotation error 2 (rtol + atol), moving L_W = R_WB L_B by |L_B| times that; on w_B a change
    // of J w_B by at most lambda_max(J) (rtol |w| + atol) per component (sqrt(3) for the norm).
    // Summed over every step (no growth over 1 s of torque-free motion at |w| < 10 rad/s).
    const double rtol = s.integrator.rtol, atol = s.integrator.atol;
    const double lambda_max = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.J_B).eigenvalues().maxCoeff();
    const double per_step = 2.0 * (rtol + atol) * max_LB + std::sqrt(3.0) * lambda_max * (rtol * max_w + atol);
    const double tol = static_cast<double>(tr.stats.steps) * per_step;
    std::printf("%s: max |L_W - L_W(0)| = %.3g N m s (tolerance %.3g, %ld steps), largest jump |dh| = %.3g N m s\n",
                methodName(method), max_dL, tol, tr.stats.steps, max_dh);
    EXPECT_GT(max_dh, 0.05) << "the test must change the rotors' momentum";
    EXPECT_LT(max_dL, tol);
  }
}

// The lag model with time constants T -> 0 approaches the ideal exchange: the body rate some
// time after a jump converges to the ideal actuators' one, the difference shrinking with T
// (a lag of T delays the exchange by about T, an O(T) change of the motion after it).
TEST(IdealActuators, LagModelApproachesImpulsiveExchange) {
  Scenario ideal = momentumJumps(IntegratorMethod::kCvodeAdams, 0.3);
  ideal.schedule.points.resize(2);  // one jump, at 0.2 s
  ideal.ideal_actuators = true;
  const auto ref = simulate(ideal);
  ASSERT_TRUE(ref.ok);
  const Model m(ideal.vehicle, true, ideal.gravity_W);
  // The body rate's jump at 0.2 s, J^-1 |dh| (the scale of the effect).
  const double w_jump = (m.J_B_inv * (rotorMomentum(m, ref.x[200].data()) - rotorMomentum(m, ref.x[199].data()))).norm();
  const Eigen::Vector3d w_ideal = ref.x.back().segment<3>(idx::kW);
  double last = INFINITY;
  for (double T : {1e-2, 1e-3, 1e-4}) {
    Scenario s = ideal;
    s.ideal_actuators = false;
    s.vehicle.rotor.time_constant = T;
    s.vehicle.servo.time_constant = T;
    s.vehicle.servo.rate_max = 1e9;  // a pure lag, as T -> 0
    const auto tr = simulate(s);
    ASSERT_TRUE(tr.ok);
    const double err = (tr.x.back().segment<3>(idx::kW) - w_ideal).norm();
    std::printf("T = %g s: |w_B - w_B,ideal| at 0.3 s = %.3g rad/s (jump of w_B %.3g rad/s)\n", T, err, w_jump);
    EXPECT_LT(err, 0.3 * last) << "T = " << T;  // first order in T: a factor 10 per decade
    last = err;
  }
  EXPECT_LT(last, 1e-3 * w_jump);
}
}  // namespace test_dynamics
