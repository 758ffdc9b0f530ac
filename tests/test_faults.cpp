// Actuator faults (docs/faults.md): the fault-aware allocation against the plant's own wrench
// (bodyWrench with the faults applied), closed forms of the ranks and of the lost directions,
// the cone refinement against a brute-force search, and closed-loop flights with faults.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <cmath>
#include <random>

#include "morpheus/control/fault_allocation.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/faults_sim.hpp"
#include "morpheus/sim/simulation.hpp"
namespace test_faults {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

const std::string kScenarios = std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/";

// The wrench [f; tau] the plant makes from `cmd` (ideal actuators at the command, the plant's
// faults filtering it): lever arms and drag reactions, from bodyWrench.
Vector6 plantWrench(const Model& m, ActuatorCommand cmd) {
  FaultRunner::filterCommand(m, cmd);
  StateVector x = StateVector::Zero();
  x[idx::kQ] = 1.0;
  setActuatorsToCommand(cmd, x);
  StateVector xdot = StateVector::Zero();
  const BodyWrench w = bodyWrench(m, x.data(), xdot.data());
  Vector6 out;
  out << w.f_B, w.tau_lever_B + w.tau_drag_B;
  return out;
}

// Random wrenches near hover (3 kg), well inside every fault case's envelope.
std::vector<Vector6> wrenches(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vector6> w(n);
  for (auto& v : w) v << 2.0 * u(rng), 2.0 * u(rng), 29.43 + 2.0 * u(rng), 0.3 * u(rng), 0.3 * u(rng), 0.2 * u(rng);
  return w;
}

struct Rig {
  Model model{VehicleParams{}, true};
  Allocator base{model, AllocatorConfig{}};
  FaultAllocator fa{base};
};

}  // namespace

// The lone rotor's drag reaction in the plant is -s_j kappa t_i (kappa = c_q / c_t), linear in
// the arm's thrust vector: the column the allocator adds.
TEST(FaultAllocation, LoneRotorReactionIsLinearInThrust) {
  Rig r;
  const double kappa = r.model.params.rotor.drag_coefficient / r.model.params.rotor.thrust_coefficient;
  for (int j = 0; j < 8; ++j) {
    ActuatorCommand c;
    c.alpha << 0.3, -0.2, 0.1, 0.5;
    c.beta << -0.4, 0.2, 0.3, -0.1;
    c.omega.setZero();
    c.omega[j] = 700.0;
    StateVector x = StateVector::Zero();
    x[idx::kQ] = 1.0;
    setActuatorsToCommand(c, x);
    StateVector xdot = StateVector::Zero();
    const BodyWrench w = bodyWrench(r.model, x.data(), xdot.data());
    const int i = j / 2;
    const double s = j % 2 == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d t_i = w.f_B;  // the only thrust
    EXPECT_LT((w.tau_drag_B - (-s * kappa * t_i)).norm(), 1e-12 * t_i.norm()) << "rotor " << j;
    EXPECT_LT((w.tau_lever_B - r.model.p_BA[i].cross(t_i)).norm(), 1e-12 * t_i.norm());
  }
}

// Every single dead rotor, and every single arm lost: the commands make exactly the wrench asked
// for (the plant's own wrench with the faults applied), full 6-DoF.
TEST(FaultAllocation, SingleFaultsExactInPlant) {
  for (int fault = 0; fault < 12; ++fault) {
    Rig r;
    ActuatorKnowledge k;
    if (fault < 8) {
      k.rotor_factor[fault] = 0.0;
      r.model.faults.motor_dead[fault] = true;
    } else {
      k.rotor_factor[2 * (fault - 8)] = k.rotor_factor[2 * (fault - 8) + 1] = 0.0;
      r.model.faults.motor_dead[2 * (fault - 8)] = r.model.faults.motor_dead[2 * (fault - 8) + 1] = true;
    }
    r.fa.configure(k);
    EXPECT_EQ(r.fa.mode(), DegradationMode::kFull);
    EXPECT_EQ(r.fa.rank(), 6);
    for (const Vector6& w : wrenches(50, 7 + fault)) {
      const AllocationResult a = r.fa.allocate(w, ActuatorCommand{});
      EXPECT_FALSE(a.saturated);
      const Vector6 got = plantWrench(r.model, a.cmd);
      EXPECT_LT((got - w).norm(), 1e-9 * (1.0 + w.norm())) << "fault " << fault;
    }
  }
}

// With nothing failed the prioritised map is the minimum-norm pseudo-inverse M^+; with a lone
// rotor it is the capacity-weighted minimum norm D^2 M_e^T (M_e D^2 M_e^T)^-1 (an independent
// formula), since the rank is full.
TEST(FaultAllocation, PrioritisedEqualsWeightedMinimumNorm) {
  Rig r;
  for (const Vector6& w : wrenches(20, 3)) {
    EXPECT_LT((r.fa.allocate(w, {}).t_B - r.base.N() * w).norm(), 1e-12 * w.norm());
  }
  ActuatorKnowledge k;
  k.rotor_factor[3] = 0.0;  // arm 2 lower
  k.rotor_factor[4] = 0.5;  // arm 3 upper weakened
  r.fa.configure(k);
  Vector12 d2;
  for (int i = 0; i < 4; ++i) d2.segment<3>(3 * i).setConstant(std::pow(r.fa.armCapacity(i) / r.base.maxArmThrust(), 2));
  const Matrix6x12& Me = r.fa.effectiveM();
  const Eigen::Matrix<double, 6, 6> A = Me * d2.asDiagonal() * Me.transpose();
  for (const Vector6& w : wrenches(20, 4)) {
    const Vector12 ref = d2.asDiagonal() * Me.transpose() * A.ldlt().solve(w);
    EXPECT_LT((r.fa.allocate(w, {}).t_B - ref).norm(), 1e-10 * w.norm());
  }
  EXPECT_DOUBLE_EQ(r.fa.armCapacity(1), 10.0);  // one rotor of 10 N left
  EXPECT_DOUBLE_EQ(r.fa.armCapacity(2), 10.0);  // 2 c_t 0.5 W^2: the pair balanced at the weaker
}

// Ranks with whole arms removed (paper-errata: 6, 5, 3) and the directions lost, in closed form:
// with arms a and b left, n = [p_a x e; e], e = (p_a - p_b) / |p_a - p_b|, is orthogonal to every
// column [t; p x t] (n . [t; p x t] = (p_a x e + e x p) . t = 0 for p = p_a, p_b).
TEST(FaultAllocation, TwoArmsLostRankAndDirection) {
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) {
      Rig r;
      ActuatorKnowledge k;
      for (int i = 0; i < 4; ++i) {
        if (i == a || i == b) continue;
        k.rotor_factor[2 * i] = k.rotor_factor[2 * i + 1] = 0.0;
      }
      r.fa.configure(k);
      EXPECT_EQ(r.fa.rank(), 5) << a << b;
      EXPECT_NE(r.fa.mode(), DegradationMode::kFull);
      const Eigen::Vector3d e = (r.model.p_BA[a] - r.model.p_BA[b]).normalized();
      Vector6 n;
      n << r.model.p_BA[a].cross(e), e;
      n.normalize();
      EXPECT_NEAR(std::abs(n.dot(r.fa.lostDirections().col(0))), 1.0, 1e-9) << a << b;
      // Priority: the force is met exactly whatever the torque asked for.
      for (const Vector6& w : wrenches(20, 11)) {
        const AllocationResult res = r.fa.allocate(w, {});
        ASSERT_TRUE(res.t_B.allFinite());
        EXPECT_LT((res.wrench_achieved.head<3>() - w.head<3>()).norm(), 1e-9 * w.norm());
      }
    }
  }
  Rig r3;
  ActuatorKnowledge k3;
  for (int j = 0; j < 6; ++j) k3.rotor_factor[j] = 0.0;
  r3.fa.configure(k3);
  EXPECT_EQ(r3.fa.rank(), 3);
  const AllocationResult res = r3.fa.allocate(wrenches(1, 1)[0], {});
  EXPECT_TRUE(res.t_B.allFinite() && res.cmd.omega.allFinite());
}

// Alpha stuck: the arm's thrust stays in the plane spanned by (sin a, 0, cos a) and y_B; the
// allocation over that subspace is exact in the plant.
TEST(FaultAllocation, AlphaStuckExactInPlant) {
  Rig r;
  ActuatorKnowledge k;
  k.servo_stuck[0] = true;
  k.servo_angle[0] = 0.25;
  r.model.faults.servo_stuck[0] = true;
  r.model.faults.servo_angle[0] = 0.25;
  r.fa.configure(k);
  EXPECT_EQ(r.fa.mode(), DegradationMode::kFull);
  for (const Vector6& w : wrenches(50, 5)) {
    const AllocationResult a = r.fa.allocate(w, {});
    EXPECT_EQ(a.cmd.alpha[0], 0.25);
    EXPECT_LT((plantWrench(r.model, a.cmd) - w).norm(), 1e-9 * (1.0 + w.norm()));
  }
}

// Beta stuck: the arm's thrust on the cone T u(a, b0). The refinement's wrench is exact in the
// plant, and its cost (the sum of squared arm thrusts) is the least over the cone: compared with
// a brute-force search over 20000 alphas, each with its optimal T in closed form and the other
// arms' minimum-norm solution from an independent pseudo-inverse (complete orthogonal
// decomposition).
TEST(FaultAllocation, BetaStuckConeOptimal) {
  Rig r;
  const double b0 = 0.3;
  ActuatorKnowledge k;
  k.servo_stuck[4] = true;
  k.servo_angle[4] = b0;
  r.model.faults.servo_stuck[4] = true;
  r.model.faults.servo_angle[4] = b0;
  r.fa.configure(k);
  const Matrix6x12& M = r.base.M();
  const Eigen::Matrix<double, 6, 3> M1 = M.block<6, 3>(0, 0);
  const Eigen::Matrix<double, 6, 9> Mo = M.block<6, 9>(0, 3);
  const Eigen::Matrix<double, 9, 6> No = Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 6, 9>>(Mo).pseudoInverse();
  for (const Vector6& w : wrenches(10, 9)) {
    const AllocationResult a = r.fa.allocate(w, {});
    EXPECT_EQ(a.cmd.beta[0], b0);
    EXPECT_LT((plantWrench(r.model, a.cmd) - w).norm(), 1e-7 * w.norm());
    const double cost = a.t_B.squaredNorm();
    double best = INFINITY;
    for (int n = 0; n < 20000; ++n) {
      const Eigen::Vector3d u = thrustDirection(-M_PI + 2 * M_PI * n / 20000.0, b0);
      const Eigen::Matrix<double, 9, 1> g = No * M1 * u, h = No * w;
      const double T = std::max(0.0, g.dot(h) / (1.0 + g.squaredNorm()));
      best = std::min(best, T * T + (h - T * g).squaredNorm());
    }
    EXPECT_LE(cost, best + 1e-9 * best);
    EXPECT_GE(cost, best * (1.0 - 1e-4));  // the grid's resolution (pi / 10^4 rad)
  }
}

namespace {

struct FlightStats {
  bool ok = true;
  double max_ep = 0.0, max_psi = 0.0, final_ep = 0.0, final_psi = 0.0;
  bool finite = true;
};

// Fly a scenario, collecting |e_p| and Psi over [from, to] (s).
FlightStats fly(const Scenario& s, double from, double to) {
  Simulation sim(s);
  FlightStats st;
  for (long k = 0;; ++k) {
    if (!sim.prepareTick()) {
      st.ok = false;
      break;
    }
    const double t = sim.time(), ep = sim.errors().e_p.norm(), psi = sim.errors().psi;
    st.finite = st.finite && sim.state().allFinite() && std::isfinite(ep) && sim.command().omega.allFinite();
    if (t >= from && t <= to) {
      st.max_ep = std::max(st.max_ep, ep);
      st.max_psi = std::max(st.max_psi, psi);
    }
    st.final_ep = ep;
    st.final_psi = psi;
    if (k == s.numTicks()) break;
    if (!sim.integrateTick()) {
      st.ok = false;
      break;
    }
  }
  return st;
}

// The position loop's L-infinity gain from a force disturbance to |e_p|: the L1 norm of the
// impulse response of 1 / (m s^2 + kv s + kp) (integrated numerically), so a force deficit of at
// most F gives |e_p| <= G F while the attitude loop keeps the thrust where it is asked for.
double positionGain(double m, double kp, double kv) {
  double e = 0.0, v = 1.0 / m, l1 = 0.0;
  const double h = 1e-5;
  for (int n = 0; n < 2000000; ++n) {
    l1 += std::abs(e) * h;
    const double a = (-kp * e - kv * v) / m;
    v += a * h;
    e += v * h;
  }
  return l1;
}

}  // namespace

// One, two and three single-rotor failures in different arms, in hover: each removes the
// lone rotor's partner, a thrust deficit of at most m g / 8 (hover share) until the controller
// knows (20 ms) and the rotor lag (30 ms) has settled, so |e_p| <= G m g / 8 with G the position
// loop's L-infinity gain; after the last fault the error decays (the loop's poles).
TEST(FaultFlight, RotorFailuresKeepTracking) {
  const Scenario s = loadScenario(kScenarios + "fault_rotor.yaml");
  const double G = positionGain(s.vehicle.mass, s.gains.kp.x(), s.gains.kv.x());
  const double bound = G * s.vehicle.mass * 9.81 / 8.0;
  const FlightStats st = fly(s, 0.0, s.duration);
  ASSERT_TRUE(st.ok && st.finite);
  EXPECT_LT(st.max_ep, bound);
  // After the last fault is absorbed (t = 4 s + 20 ms detection + 30 ms rotor lag) the error
  // decays with the loop's poles, Re s = -kv / (2 m), times the overshoot factor 1 / sqrt(1 - zeta^2).
  const double m = s.vehicle.mass, kp = s.gains.kp.x(), kv = s.gains.kv.x();
  const double zeta = kv / (2.0 * std::sqrt(m * kp));
  EXPECT_LT(st.final_ep, bound / std::sqrt(1.0 - zeta * zeta) * std::exp(-kv / (2.0 * m) * (s.duration - 4.05)));
  EXPECT_LT(st.final_psi, 1e-4);
  // Without the fault-aware allocation (never detected) the three failures are not absorbed.
  const Scenario blind = loadScenario(kScenarios + "fault_rotor.yaml", {"faults.detection.delay=1000"});
  const FlightStats sb = fly(blind, 0.0, blind.duration);
  EXPECT_TRUE(!sb.ok || sb.final_ep > 10.0 * st.final_ep);
}

TEST(FaultFlight, ArmLostFullControl) {
  const Scenario s = loadScenario(kScenarios + "fault_arm_loss.yaml");
  const double G = positionGain(s.vehicle.mass, s.gains.kp.x(), s.gains.kv.x());
  const FlightStats st = fly(s, 0.0, s.duration);
  ASSERT_TRUE(st.ok && st.finite);
  EXPECT_LT(st.max_ep, G * s.vehicle.mass * 9.81 / 4.0);  // one arm's hover share lost until known
  EXPECT_LT(st.final_ep, 1e-3);
  EXPECT_LT(st.final_psi, 1e-4);
}

// Two arms lost: rank 5; the documented degradation (force first), no failure, every number finite.
TEST(FaultFlight, TwoArmsLostDegrades) {
  const Scenario s = loadScenario(kScenarios + "fault_two_arms.yaml");
  Simulation sim(s);
  bool ok = true, finite = true;
  for (long k = 0; k <= s.numTicks(); ++k) {
    ok = sim.prepareTick();
    if (!ok) break;
    finite = finite && sim.state().allFinite() && sim.command().omega.allFinite() && sim.command().alpha.allFinite();
    if (k == s.numTicks()) break;
    ok = sim.integrateTick();
    if (!ok) break;
  }
  EXPECT_TRUE(ok) << sim.failure();
  EXPECT_TRUE(finite);
  ASSERT_NE(sim.faults(), nullptr);
  EXPECT_NE(sim.faults()->mode(), DegradationMode::kFull);
  EXPECT_EQ(sim.faults()->allocator()->rank(), 5);
}

// A stuck beta servo: without the workaround (never detected) the arm's thrust keeps a lateral
// component T sin(b0) the allocation does not know of; with it the wrench is exact and the error
// returns to the trajectory's. The margin asserted (10x in the final error) is far below the
// ratio the exact allocation gives (a residual of rounding against one of newtons).
TEST(FaultFlight, StuckServoWorkaroundBetter) {
  const Scenario s = loadScenario(kScenarios + "fault_stuck_servo.yaml");
  const Scenario blind = loadScenario(kScenarios + "fault_stuck_servo.yaml", {"faults.detection.delay=1000"});
  const FlightStats with = fly(s, 1.0, s.duration), without = fly(blind, 1.0, blind.duration);
  ASSERT_TRUE(with.ok && with.finite);
  EXPECT_LT(with.final_ep, 1e-3);
  EXPECT_TRUE(!without.ok || without.final_ep > 10.0 * with.final_ep);
  // Without it, arm 1 keeps an unknown lateral force of about T_1 sin(b0) (T_1 its hover share
  // m g / 4), met by the position loop only through the error: |e_p| of order T_1 sin(b0) / kp.
  // Asserted at half that (the allocation spreads the correction over the arms).
  const double predicted = s.vehicle.mass * 9.81 / 4.0 * std::sin(0.3) / s.gains.kp.x();
  EXPECT_GT(without.final_ep, 0.5 * predicted);
}

namespace {

// An independent solver for "does an exact hover exist": Levenberg-Marquardt over every arm's
// (alpha, beta, T) from random starts, beta = (pi/2) sin(phi) and T = T_max sin^2(s) so that the
// servo range and 0 <= T <= T_max hold by construction, the stuck angles fixed. Returns the least
// |M t - w|.
double exactHoverResidual(const Model& m, const ActuatorKnowledge& k, const Vector6& w, unsigned seed) {
  const Allocator base(m, AllocatorConfig{});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  double best = INFINITY;
  auto thrust = [&](const Eigen::Matrix<double, 12, 1>& q) {
    Vector12 t;
    for (int i = 0; i < 4; ++i) {
      const double a = k.servo_stuck[i] ? k.servo_angle[i] : q[3 * i];
      const double b = k.servo_stuck[4 + i] ? k.servo_angle[4 + i] : M_PI / 2 * std::sin(q[3 * i + 1]);
      t.segment<3>(3 * i) = base.maxArmThrust() * std::pow(std::sin(q[3 * i + 2]), 2) * thrustDirection(a, b);
    }
    return t;
  };
  for (int start = 0; start < 40 && best > 1e-12; ++start) {
    Eigen::Matrix<double, 12, 1> q;
    for (int j = 0; j < 12; ++j) q[j] = u(rng);
    for (int i = 0; i < 4; ++i) q[3 * i + 2] = 0.66;  // ~ hover share, 0.37 T_max
    double mu = 1e-3;
    Vector6 r = base.M() * thrust(q) - w;
    for (int it = 0; it < 200 && r.norm() > 1e-13; ++it) {
      Eigen::Matrix<double, 6, 12> J;
      for (int j = 0; j < 12; ++j) {
        Eigen::Matrix<double, 12, 1> qp = q, qm = q;
        qp[j] += 1e-7;
        qm[j] -= 1e-7;
        J.col(j) = base.M() * (thrust(qp) - thrust(qm)) / 2e-7;
      }
      const Eigen::Matrix<double, 12, 12> A = J.transpose() * J + mu * Eigen::Matrix<double, 12, 12>::Identity();
      const Eigen::Matrix<double, 12, 1> q1 = q - A.ldlt().solve(J.transpose() * r);
      const Vector6 r1 = base.M() * thrust(q1) - w;
      if (r1.norm() < r.norm()) {
        q = q1;
        r = r1;
        mu = std::max(1e-12, mu / 3);
      } else {
        mu *= 4;
      }
    }
    best = std::min(best, r.norm());
  }
  return best;
}

}  // namespace

// Two stuck servos (alpha or beta, on two different arms or both on one arm, several angles),
// hover wrench: where the independent solver finds an exact hover within the arms' capacity
// (|M t - w| < 1e-10), the fault-aware allocation's commands make it in the plant within 1e-9
// (N, N m); where none exists, the mode is not full_6dof or the allocation reports saturation
// (beta stuck at 1.2 rad leaves cos 1.2 = 0.36 of the thrust vertical; full_6dof promises every wrench near
// hover; an exact hover can exist with the rank over the reachable set 5, e.g. alpha stuck at
// 2.5 rad, a one-sided arm left with y_B only, on a diagonal). The example (betas stuck
// at 0.3 on arms 1 and 3; an exact hover has every alpha 0 and arms 2, 4 at beta -0.3) is one.
TEST(FaultAllocation, StuckServoPairsExactWhereReachable) {
  const double alphas[] = {0.3, -0.5, 2.5}, betas[] = {0.3, -0.6, 1.2};
  Vector6 w_h = Vector6::Zero();
  w_h[2] = 3.0 * 9.81;
  int n_cases = 0, n_exact = 0, n_given_up = 0, n_full = 0;
  double worst = 0.0;
  for (int a = 0; a < 4; ++a) {
    for (int b = a; b < 4; ++b) {
      for (int ka = 0; ka < 2; ++ka) {      // 0: alpha of arm a stuck, 1: beta
        for (int kb = 0; kb < 2; ++kb) {    // the same for arm b
          if (a == b && ka == kb) continue;
          for (int ia = 0; ia < 3; ++ia) {
            for (int ib = 0; ib < 3; ++ib) {
              Rig r;
              ActuatorKnowledge k;
              const int ca = a + 4 * ka, cb = b + 4 * kb;
              k.servo_stuck[ca] = k.servo_stuck[cb] = true;
              k.servo_angle[ca] = ka == 0 ? alphas[ia] : betas[ia];
              k.servo_angle[cb] = kb == 0 ? alphas[ib] : betas[ib];
              for (int c : {ca, cb}) {
                r.model.faults.servo_stuck[c] = true;
                r.model.faults.servo_angle[c] = k.servo_angle[c];
              }
              r.fa.configure(k);
              const double ref = exactHoverResidual(r.model, k, w_h, 100 + n_cases);
              const AllocationResult res = r.fa.allocate(w_h, ActuatorCommand{});
              const double err = (plantWrench(r.model, res.cmd) - w_h).norm();
              ++n_cases;
              const std::string what = "arms " + std::to_string(a + 1) + "," + std::to_string(b + 1) + " kinds " +
                                       std::to_string(ka) + std::to_string(kb) + " angles " +
                                       std::to_string(k.servo_angle[ca]) + ", " + std::to_string(k.servo_angle[cb]);
              if (ref < 1e-10) {
                ++n_exact;
                worst = std::max(worst, err);
                EXPECT_LT(err, 1e-9) << what;
                n_full += r.fa.mode() == DegradationMode::kFull;
              } else {
                ++n_given_up;
                // Either the rank is lost (the mode says which directions) or the arms' capacity is
                // (the allocation saturates, and says so).
                EXPECT_TRUE(r.fa.mode() != DegradationMode::kFull || res.saturated)
                    << what << " (least residual " << ref << ")";
              }
            }
          }
        }
      }
    }
  }
  std::printf("stuck servo pairs: %d cases, %d with an exact hover (worst plant residual %.2e; %d of them full_6dof), "
              "%d without\n", n_cases, n_exact, worst, n_full, n_given_up);
  // The example.
  Rig r;
  ActuatorKnowledge k;
  k.servo_stuck[4] = k.servo_stuck[6] = true;
  k.servo_angle[4] = k.servo_angle[6] = 0.3;
  r.model.faults.servo_stuck[4] = r.model.faults.servo_stuck[6] = true;
  r.model.faults.servo_angle[4] = r.model.faults.servo_angle[6] = 0.3;
  r.fa.configure(k);
  const AllocationResult res = r.fa.allocate(w_h, ActuatorCommand{});
  EXPECT_LT((plantWrench(r.model, res.cmd) - w_h).norm(), 1e-9);
  EXPECT_EQ(r.fa.mode(), DegradationMode::kFull);
}
}  // namespace test_faults
