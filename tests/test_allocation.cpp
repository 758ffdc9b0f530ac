// Control allocation (lib/morpheus/control/allocation.cpp): the pseudo-inverse against the paper's closed
// form and an independent SVD / complete-orthogonal-decomposition pseudo-inverse, the
// minimum-norm property, the per-arm inverse kinematics against the paper's piecewise formula,
// the nearest-solution choice under restricted servo ranges, saturation and the gimbal-lock
// hybrid.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "morpheus/control/allocation.hpp"
#include "morpheus/model/dynamics.hpp"
namespace test_allocation {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

constexpr double kDeg = M_PI / 180.0;

// Random vector with entries uniform in [-a, a].
template <int N>
Eigen::Matrix<double, N, 1> randomVector(std::mt19937& rng, double a) {
  std::uniform_real_distribution<double> u(-a, a);
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v[i] = u(rng);
  return v;
}

// A random wrench: forces up to 40 N, torques up to 2 N m (the vehicle's scale).
Vector6 randomWrench(std::mt19937& rng) {
  Vector6 w;
  w.head<3>() = randomVector<3>(rng, 40.0);
  w.tail<3>() = randomVector<3>(rng, 2.0);
  return w;
}

double conditionNumber(const Matrix6x12& M) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(M)};
  const auto& s = svd.singularValues();
  return s[0] / s[s.size() - 1];
}

// A general layout: arm positions uniform in [-0.4, 0.4]^3 m (lz != 0), redrawn until M is
// reasonably conditioned (cond(M) <= 20; nearly collinear arms make M nearly rank-deficient and
// no pseudo-inverse is accurate to 1e-12 there, which is a property of the layout, not of the
// allocator).
VehicleParams randomLayout(std::mt19937& rng) {
  VehicleParams p;
  for (;;) {
    for (auto& a : p.arm_positions) a = randomVector<3>(rng, 0.4);
    Matrix6x12 M = Matrix6x12::Zero();
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d& v = p.arm_positions[i];
      M.block<3, 3>(0, 3 * i).setIdentity();
      M.block<3, 3>(3, 3 * i) << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    }
    if (conditionNumber(M) <= 20.0) return p;
  }
}

StateVector zeroServoState() {
  StateVector x = StateVector::Zero();
  x[idx::kQ] = 1.0;
  return x;
}

// The paper's IK: beta = -asin(t_y / |t|), alpha piecewise in the signs of t_z and t_x.
void paperIK(const Eigen::Vector3d& t, double& alpha, double& beta) {
  const double n = t.norm();
  beta = -std::asin(t.y() / n);
  const double s = std::asin(t.x() / n / std::cos(beta));
  if (t.z() < 0 && t.x() >= 0) {
    alpha = M_PI - s;
  } else if (t.z() < 0 && t.x() < 0) {
    alpha = -M_PI - s;
  } else {
    alpha = s;
  }
}

// The per-arm thrust vectors the command produces: 2 c_t Omega^2 u(alpha, beta).
Eigen::Vector3d armThrust(const Model& m, const ActuatorCommand& c, int i) {
  EXPECT_EQ(c.omega[2 * i], c.omega[2 * i + 1]);
  return 2.0 * m.params.rotor.thrust_coefficient * c.omega[2 * i] * c.omega[2 * i] *
         thrustDirection(c.alpha[i], c.beta[i]);
}

}  // namespace

// 1. Paper layout: N = M^T (M M^T)^-1 equals the closed form; the fast path is enabled.
TEST(AllocationPseudoInverse, ClosedFormMatchesForDefaultLayout) {
  const Model model(VehicleParams{});
  const Allocator alloc(model, AllocatorConfig{});
  EXPECT_TRUE(alloc.closedFormExact());
  const double lx = model.p_BA[0].x(), ly = model.p_BA[0].y();
  // M M^T = diag(4, 4, 4, 4 ly^2, 4 lx^2, 4 r^2) is perfectly conditioned up to the lever-arm
  // scale (cond ~ 25 for 0.2 m arms), so both N w (LDLT + products) and the closed form are
  // within a few hundred ulps of |w|: 1e-12 relative leaves three orders of margin.
  std::mt19937 rng(1);
  double worst = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const Vector6 w = randomWrench(rng);
    const Vector12 t_cf = closedFormAllocation(lx, ly, w);
    const Vector12 t_N = alloc.N() * w;
    worst = std::max(worst, (t_cf - t_N).norm() / w.norm());
  }
  EXPECT_LT(worst, 1e-12);
  // M N = I: entries of M and N are O(1) (|p| = 0.28 m, 1/(4 l) = 1.25), so the rounding error of
  // the product is O(10 eps).
  const Eigen::Matrix<double, 6, 6> MN = alloc.M() * alloc.N();
  EXPECT_LT((MN - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(), 1e-12);
}

// 2. General layout (lz != 0, no symmetry): N is still a right inverse and equals an
// independently computed Moore-Penrose pseudo-inverse; the closed form is disabled.
TEST(AllocationPseudoInverse, GeneralLayoutMatchesIndependentPseudoInverse) {
  std::mt19937 rng(2);
  for (int layout = 0; layout < 50; ++layout) {
    const VehicleParams p = randomLayout(rng);
    const Model model(p);
    const Allocator alloc(model, AllocatorConfig{});
    EXPECT_FALSE(alloc.closedFormExact()) << "layout " << layout;
    const double cond = conditionNumber(alloc.M());
    // M N - I: the LDLT of M M^T (cond(M)^2 <= 400) loses at most ~cond^2 eps ~ 1e-13.
    const Eigen::Matrix<double, 6, 6> MN = alloc.M() * alloc.N();
    EXPECT_LT((MN - Eigen::Matrix<double, 6, 6>::Identity()).cwiseAbs().maxCoeff(), 1e-12)
        << "layout " << layout << ", cond(M) = " << cond;
    // Independent pseudo-inverses (dynamic-size SVD and COD). The normal-equations route in the
    // allocator has relative error ~ cond(M)^2 eps <= 1e-13, the SVD/COD ones ~ cond(M) eps;
    // 1e-10 relative to |N| is generous.
    const Eigen::MatrixXd Md = alloc.M();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Md, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::MatrixXd N_svd =
        svd.matrixV() * svd.singularValues().cwiseInverse().asDiagonal() * svd.matrixU().transpose();
    const Eigen::MatrixXd N_cod = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(Md).pseudoInverse();
    const Eigen::MatrixXd N = alloc.N();
    EXPECT_LT((N - N_svd).norm() / N.norm(), 1e-10) << "layout " << layout;
    EXPECT_LT((N - N_cod).norm() / N.norm(), 1e-10) << "layout " << layout;
  }
}

// 3. Minimum norm: every other exact solution N w + z, z in null(M), is no shorter.
TEST(AllocationPseudoInverse, MinimumNorm) {
  std::mt19937 rng(3);
  const Model model_default{VehicleParams{}};
  const Model model_general(randomLayout(rng));
  for (const Model* model : {&model_default, &model_general}) {
    const Allocator alloc(*model, AllocatorConfig{});
    const Eigen::Matrix<double, 12, 12> P = Eigen::Matrix<double, 12, 12>::Identity() - alloc.N() * alloc.M();
    for (int k = 0; k < 1000; ++k) {
      const Vector6 w = randomWrench(rng);
      const Vector12 r = randomVector<12>(rng, 40.0);
      const Vector12 t0 = alloc.N() * w;
      const Vector12 t = t0 + P * r;
      // M (N w + z) = w: the same O(cond^2 eps) bound as M N = I, times |w| + |r| for the
      // products (|r| <= 140, |w| <= 70).
      EXPECT_LT((alloc.M() * t - w).norm(), 1e-12 * (w.norm() + r.norm())) << k;
      // |N w + z|^2 = |N w|^2 + |z|^2 + 2 (N w).z with (N w).z = O(eps |N w| |z|) from rounding;
      // 1e-12 relative to |N w|^2 + |z|^2 absorbs it.
      const double z2 = (P * r).squaredNorm();
      EXPECT_GE(t.squaredNorm(), t0.squaredNorm() - 1e-12 * (t0.squaredNorm() + z2)) << k;
    }
  }
}

// 4. IK away from gimbal lock: the round trip reproduces t, and the angles equal the paper's
// piecewise formula (default servo ranges: the paper's solution is the only one in range).
TEST(AllocationIK, RoundTripAndPaperFormula) {
  const Model model{VehicleParams{}};
  const Allocator alloc(model, AllocatorConfig{});
  const double ct = model.params.rotor.thrust_coefficient;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> mag(1.0, 19.0), ua(-M_PI, M_PI), ub(-60.0 * kDeg, 60.0 * kDeg);
  int tested = 0, rear = 0;
  while (tested < 10000) {
    const double a_true = ua(rng);
    // The paper's alpha uses asin(sin alpha), whose condition number 1/|cos alpha| blows up at
    // alpha = +-pi/2: an eps-level error in t_x/|t| becomes ~ sqrt(eps) in alpha there. Stay
    // |cos alpha| >= 0.01 away (the formula itself is then accurate to ~100 eps ~ 2e-14).
    if (std::abs(std::cos(a_true)) < 0.01) continue;
    const Eigen::Vector3d t = mag(rng) * thrustDirection(a_true, ub(rng));
    double alpha = 0, beta = 0, omega = 0;
    alloc.inverseKinematics(t, 0.0, 0.0, 0.0, alpha, beta, omega);
    // Round trip: atan2-based angles and a sqrt, a handful of roundings -> ~10 eps relative.
    const Eigen::Vector3d t_back = 2.0 * ct * omega * omega * thrustDirection(alpha, beta);
    EXPECT_LT((t_back - t).norm() / t.norm(), 1e-12) << t.transpose();
    double a_paper = 0, b_paper = 0;
    paperIK(t, a_paper, b_paper);
    // |beta| < 60 deg: asin(t_y/|t|) has condition <= 2, and asin(t_x/(|t| cos beta)) <= 100 by
    // the band above; both well inside 1e-12.
    EXPECT_NEAR(alpha, a_paper, 1e-12) << t.transpose();
    EXPECT_NEAR(beta, b_paper, 1e-12) << t.transpose();
    rear += t.z() < 0;
    ++tested;
  }
  EXPECT_GT(rear, 3000);  // the t_z < 0 branches were exercised
}

// 5. Nearest solution in restricted ranges: alpha in [-pi/2, pi/2], beta in [-pi, pi] (allowed by
// Model, not by validateVehicle). A thrust with t_z < 0 is only reachable as (a* + pi, pi - b*)
// or (a* + pi, -pi - b*), i.e. |beta| > pi/2.
TEST(AllocationIK, NearestSolutionWithinServoRanges) {
  VehicleParams p;
  p.servo.alpha_min = -M_PI / 2;
  p.servo.alpha_max = M_PI / 2;
  p.servo.beta_min = -M_PI;
  p.servo.beta_max = M_PI;
  const Model model(p);
  const Allocator alloc(model, AllocatorConfig{});
  const double ct = p.rotor.thrust_coefficient;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> mag(1.0, 19.0), u(-1.0, 1.0);
  int tested = 0;
  while (tested < 10000) {
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    // t_z < 0 clearly, and |t_y|/|t| <= 0.95 so that |b*| < pi/2 strictly (|beta| > pi/2 strictly).
    if (d.norm() > 1.0 || d.norm() < 0.1) continue;
    d.normalize();
    if (d.z() > -0.01 || std::abs(d.y()) > 0.95) continue;
    const Eigen::Vector3d t = mag(rng) * d;
    double alpha = 0, beta = 0, omega = 0;
    alloc.inverseKinematics(t, 0.0, 0.0, 0.0, alpha, beta, omega);
    EXPECT_GE(alpha, -M_PI / 2);
    EXPECT_LE(alpha, M_PI / 2);
    EXPECT_GT(std::abs(beta), M_PI / 2) << t.transpose();
    EXPECT_LE(std::abs(beta), M_PI);
    // Same roundings as the default-range round trip plus one +-pi shift: ~10 eps relative.
    const Eigen::Vector3d t_back = 2.0 * ct * omega * omega * thrustDirection(alpha, beta);
    EXPECT_LT((t_back - t).norm() / t.norm(), 1e-12) << t.transpose();
    ++tested;
  }
}

// 5b. The direction the IK reports (taken from t and the sines and cosines it already has) is
// thrustDirection of the angles it returns, in every branch: the free solution (a* + 2k pi, b*)
// and the flipped ones (a* + pi + 2k pi, +-pi - b*), held near lock (hold in (0, 1]) including
// the 2 pi shift of beta into its range, clamped to narrow ranges, and zero thrust. Equal to
// rounding: t / |t| against the sines and cosines of the returned angles, whose own rounding
// grows with their size (ulp(a* + 2k pi)), hence 1e-15 (1 + |alpha| + |beta|); a wrong sign or a
// missed clamp is an O(1) error, a stale alpha O(step).
TEST(AllocationIK, ReportedDirectionEqualsThrustDirectionOfAngles) {
  enum Ranges { kDefault, kNarrow, kWide };
  for (const Ranges ranges : {kDefault, kNarrow, kWide}) {
    VehicleParams p;
    if (ranges == kNarrow) {  // many targets out of range: the clamps decide
      p.servo.alpha_min = -0.5;
      p.servo.alpha_max = 0.7;
      p.servo.beta_min = -0.4;
      p.servo.beta_max = 0.3;
    } else if (ranges == kWide) {  // beta in [-pi/2, 3 pi/2]: flipped solutions, shifted betas
      p.servo.alpha_min = -M_PI / 2;
      p.servo.alpha_max = M_PI / 2;
      p.servo.beta_min = -M_PI / 2;
      p.servo.beta_max = 3 * M_PI / 2;
    }
    const Model model(p);
    const Allocator alloc(model, AllocatorConfig{});
    std::mt19937 rng(11 + static_cast<int>(ranges));
    std::uniform_real_distribution<double> u(-1.0, 1.0), mag(0.5, 19.0), hold(0.0, 1.0);
    int clamped = 0, held = 0, flipped = 0, shifted = 0;
    for (int n = 0; n < 20000; ++n) {
      Eigen::Vector3d t(u(rng), u(rng), u(rng));
      if (n % 10 == 0) t = Eigen::Vector3d(0.01 * u(rng), u(rng), 0.01 * u(rng));  // near lock
      t = mag(rng) * t.normalized();
      if (n == 7) t.setZero();
      const double h = n % 3 == 0 ? 0.0 : hold(rng);
      const double a0 = 1.5 * u(rng), b0 = (ranges == kWide ? 2.0 : 1.5) * u(rng) + (ranges == kWide ? 0.5 : 0.0);
      double alpha = 0, beta = 0, omega = 0;
      Eigen::Vector3d u_B;
      alloc.inverseKinematics(t, a0, b0, h, alpha, beta, omega, &u_B);
      const Eigen::Vector3d expect = thrustDirection(alpha, beta);
      ASSERT_LT((u_B - expect).norm(), 1e-15 * (1.0 + std::abs(alpha) + std::abs(beta)))
          << "t = " << t.transpose() << " hold " << h << " a0 " << a0 << " b0 " << b0;
      clamped += alpha == p.servo.alpha_min || alpha == p.servo.alpha_max || beta == p.servo.beta_min ||
                 beta == p.servo.beta_max;
      held += h > 0.0;
      flipped += h == 0.0 && std::abs(beta) > M_PI / 2 + 1e-9;
      shifted += h > 0.0 && beta > M_PI;  // atan2 gives (-pi, pi]: beyond, it was shifted by 2 pi
    }
    EXPECT_GT(held, 10000);
    if (ranges == kNarrow) {
      EXPECT_GT(clamped, 5000);  // the clamped branch was exercised
    }
    if (ranges == kWide) {  // the flipped candidates and the hold branch's shift were exercised
      EXPECT_GT(flipped, 1500);
      EXPECT_GT(shifted, 1500);
    }
  }
}

// 6. Hover with a small random torque: exact, unsaturated, equal rotor speeds per arm.
TEST(AllocationAllocate, FeasibleHover) {
  const Model model{VehicleParams{}};
  const Allocator alloc(model, AllocatorConfig{});
  const StateVector x = zeroServoState();
  std::mt19937 rng(6);
  for (int k = 0; k < 100; ++k) {
    Vector6 w;
    w.head<3>() = Eigen::Vector3d(0, 0, model.mass * 9.81);
    w.tail<3>() = randomVector<3>(rng, 0.2);
    const AllocationResult res = alloc.allocate(w, x);
    // Residual: the IK round trip is ~1e-15 relative per arm (|t_i| ~ 7 N), i.e. ~1e-13 N on the
    // wrench; 1e-9 is the brief's bound with ample margin.
    EXPECT_LT(res.residual, 1e-9) << k;
    EXPECT_FALSE(res.saturated);
    EXPECT_EQ(res.force_scale, 1.0);
    EXPECT_EQ(res.lock_blend, 0.0);
    for (int i = 0; i < kNumArms; ++i) EXPECT_EQ(res.cmd.omega[2 * i], res.cmd.omega[2 * i + 1]) << k << " " << i;
    Vector12 t_ach;
    for (int i = 0; i < kNumArms; ++i) t_ach.segment<3>(3 * i) = armThrust(model, res.cmd, i);
    EXPECT_LT((alloc.M() * t_ach - res.wrench_achieved).norm(), 1e-12);
  }
}

// 7a. keep_torque: 120 N asked of an 80 N vehicle; the torque is kept, the force scaled.
TEST(AllocationAllocate, SaturationKeepTorque) {
  const Model model{VehicleParams{}};
  const Allocator alloc(model, AllocatorConfig{});
  const double T = alloc.maxArmThrust();
  ASSERT_DOUBLE_EQ(T, 20.0);
  Vector6 w;
  w << 0, 0, 120, 0.5, -0.3, 0.2;
  const AllocationResult res = alloc.allocate(w, zeroServoState());
  EXPECT_TRUE(res.saturated);
  EXPECT_GT(res.force_scale, 0.0);
  EXPECT_LT(res.force_scale, 1.0);
  double worst = 0.0;
  for (int i = 0; i < kNumArms; ++i) {
    // The scale is the root of a quadratic |s a_i + b_i| = T: O(eps) relative rounding.
    EXPECT_LE(res.t_B.segment<3>(3 * i).norm(), T * (1 + 1e-12)) << i;
    worst = std::max(worst, res.t_B.segment<3>(3 * i).norm());
  }
  EXPECT_NEAR(worst, T, 1e-12 * T);  // the largest feasible s puts the binding arm at T_max
  // Torque kept and force parallel to the desired one: the IK round trip is ~1e-15 relative on
  // 20 N arms (the speed clamp at speed_max removes at most the 1e-12 slack above), so 1e-9 N m
  // and 1e-9 N are ample.
  EXPECT_LT((res.wrench_achieved.tail<3>() - w.tail<3>()).norm(), 1e-9);
  EXPECT_LT((res.wrench_achieved.head<3>() - res.force_scale * w.head<3>()).norm(), 1e-9);
}

// 7b. scale_wrench: the whole wrench is scaled by k = T_max / max_i |t_i|.
TEST(AllocationAllocate, SaturationScaleWrench) {
  const Model model{VehicleParams{}};
  AllocatorConfig cfg;
  cfg.saturation = SaturationStrategy::kScaleWrench;
  const Allocator alloc(model, cfg);
  const double T = alloc.maxArmThrust();
  Vector6 w;
  w << 0, 0, 120, 0.5, -0.3, 0.2;
  const AllocationResult res = alloc.allocate(w, zeroServoState());
  EXPECT_TRUE(res.saturated);
  const double k = res.force_scale;
  EXPECT_GT(k, 0.0);
  EXPECT_LT(k, 1.0);
  double worst = 0.0;
  for (int i = 0; i < kNumArms; ++i) worst = std::max(worst, res.t_B.segment<3>(3 * i).norm());
  EXPECT_NEAR(worst, T, 1e-12 * T);  // k t0 with k = T / max |t0_i|: one rounding
  // Same round-trip accuracy as above.
  EXPECT_LT((res.wrench_achieved - k * w).norm(), 1e-9);
}

// 8. Gimbal lock: thrust along +y_B (beta = -pi/2 for every arm) plus a yaw torque.
TEST(AllocationAllocate, GimbalLockHybrid) {
  const Model model{VehicleParams{}};
  const double lx = model.p_BA[0].x(), ly = model.p_BA[0].y();
  const double r = std::hypot(lx, ly);
  const double tau_z = 0.3;
  Vector6 w;
  w << 0, model.mass * 9.81, 0, 0, 0, tau_z;
  StateVector x = zeroServoState();
  for (int i = 0; i < kNumArms; ++i) x[idx::kBeta + i] = -M_PI / 2;

  {  // Hybrid (default): x components penalised by 1 + 1e4, yaw by differential t_y.
    const Allocator alloc(model, AllocatorConfig{});
    const AllocationResult res = alloc.allocate(w, x);
    EXPECT_FALSE(res.saturated);
    EXPECT_DOUBLE_EQ(res.lock_blend, 1.0);  // min-norm |beta| ~ 88.5 deg > blend_full = 85 deg
    // The x components fall by ~1/(1 + lambda) from 0.19 N to ~2e-5 N; 1e-3 N is the brief's bound.
    for (int i = 0; i < kNumArms; ++i) {
      EXPECT_LT(std::abs(res.t_B[3 * i]), 1e-3) << i;
      EXPECT_LT(std::abs(armThrust(model, res.cmd, i).x()), 1e-3) << i;
      // alpha is rate-limited near lock: at most rate_max * dt from the state's alpha = 0.
      EXPECT_LE(std::abs(res.cmd.alpha[i]), model.params.servo.rate_max * alloc.config().control_period + 1e-15);
    }
    // The residual is the x component the held alpha cannot point (~1e-5 N per arm).
    EXPECT_LT(res.residual, 1e-3);
    // Yaw from differential y thrust: front arms (x = +lx) above rear arms, by tau_z / (4 lx)
    // each, up to the ~1e-5 N share the x components still carry.
    const double dy = tau_z / (4 * lx);
    for (int i : {0, 1}) EXPECT_NEAR(res.t_B[3 * i + 1], w[1] / 4 + dy, 1e-3) << i;
    for (int i : {2, 3}) EXPECT_NEAR(res.t_B[3 * i + 1], w[1] / 4 - dy, 1e-3) << i;
  }
  {  // Without the hybrid: the min-norm solution yaws by x thrust (tau_z / 4r) t_psi_i and the
     // alpha commands swing to about +-pi/2.
    AllocatorConfig cfg;
    cfg.gimbal_lock_hybrid = false;
    const Allocator alloc(model, cfg);
    const AllocationResult res = alloc.allocate(w, x);
    const double tx = tau_z / (4 * r) * ly / r;  // 0.1875 N
    // Arm signs of x_i: t_psi_i = (-y_i, x_i, 0) / r -> arms 1 and 4 (+ly) negative.
    const double sign[4] = {-1, 1, 1, -1};
    for (int i = 0; i < kNumArms; ++i) {
      // Closed form: exact to a few ulps of 0.19 N.
      EXPECT_NEAR(res.t_B[3 * i], sign[i] * tx, 1e-12) << i;
      // t_z = 0 exactly, so alpha = atan2(t_x, 0) = +-pi/2 (with |beta| ~ 88.6 deg).
      EXPECT_NEAR(res.cmd.alpha[i], sign[i] * M_PI / 2, 1e-12) << i;
    }
    EXPECT_LT(res.residual, 1e-9);  // exact IK (no hold): round-trip accuracy as in test 6
  }
}

namespace {

// Previous command with the arms' alpha at the given ends (+1 alpha_max = pi, -1 alpha_min = -pi).
ActuatorCommand atEnds(const int* ends) {
  ActuatorCommand c;
  for (int i = 0; i < kNumArms; ++i) c.alpha[i] = ends[i] > 0 ? M_PI : -M_PI;
  c.omega.setConstant(600.0);
  return c;
}

// A wrench near the upside-down hover: f_B ~ (0, 0, -m g) plus up to 8 N in every axis, torques
// up to 0.5 N m.
Vector6 invertedWrench(std::mt19937& rng, double mass) {
  Vector6 w;
  w.head<3>() = Eigen::Vector3d(0, 0, -mass * 9.81) + randomVector<3>(rng, 8.0);
  w.tail<3>() = randomVector<3>(rng, 0.5);
  return w;
}

}  // namespace

// 9. Seam: upside down with arms 1, 3 at alpha = +pi (t_x >= 0) and 2, 4 at -pi (t_x <= 0). For
// random wrenches: M t = w (feasible: the x components split by sign), the side constraints hold,
// the IK stays at each arm's end (no jump across the range), and t is the minimum norm among the
// feasible: the KKT conditions t = M^T nu + sum_{active} lambda_i n_i with lambda_i >= 0 hold,
// checked independently by least squares on the active set (|n . t_i| <= 1e-9 |t_i|). Whenever a
// constraint is violated by the unconstrained solution it is active in the result.
TEST(AllocationSeam, SideConstraintsExactMinimumNormAndKkt) {
  const Model model{VehicleParams{}};
  AllocatorConfig config;
  config.alpha_step_limit = false;  // the side constraints alone (the random wrenches turn arms by more than rate_max dt)
  const Allocator alloc(model, config);
  const int ends[4] = {+1, -1, +1, -1};
  const ActuatorCommand prev = atEnds(ends);
  const StateVector x = zeroServoState();
  std::mt19937 rng(9);
  int constrained = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vector6 w = invertedWrench(rng, model.mass);
    const AllocationResult res = alloc.allocate(w, x, &prev);
    ASSERT_FALSE(res.saturated);
    ASSERT_EQ(res.lock_blend, 0.0);
    // Exact: the IK round trip (~1e-15 relative on ~8 N arms).
    EXPECT_LT(res.residual, 1e-9) << k;
    EXPECT_LT((alloc.M() * res.t_B - w).norm(), 1e-9) << k;
    Eigen::Matrix<double, 12, 10> K = Eigen::Matrix<double, 12, 10>::Zero();
    K.leftCols<6>() = alloc.M().transpose();
    int na = 0;
    for (int i = 0; i < kNumArms; ++i) {
      EXPECT_EQ(res.side[i], ends[i]);
      const Eigen::Vector3d n = alloc.sideNormal(ends[i]), ti = res.t_B.segment<3>(3 * i);
      EXPECT_GE(n.dot(ti), -1e-12 * ti.norm()) << k << " arm " << i;
      EXPECT_LT(std::abs(res.cmd.alpha[i] - prev.alpha[i]), M_PI / 2) << k << " arm " << i;  // same end
      if (std::abs(n.dot(ti)) <= 1e-9 * ti.norm()) K.block<3, 1>(3 * i, 6 + na++) = n;
    }
    constrained += res.seam_constrained;
    // KKT by an independent least-squares solve: t in the span of M^T and the active normals,
    // with nonnegative multipliers on the normals.
    const Eigen::MatrixXd Ka = K.leftCols(6 + na);
    const Eigen::VectorXd mult = Ka.completeOrthogonalDecomposition().solve(res.t_B);
    EXPECT_LT((Ka * mult - res.t_B).norm(), 1e-9 * res.t_B.norm()) << k;
    for (int c = 0; c < na; ++c) EXPECT_GE(mult[6 + c], -1e-9) << k;
  }
  EXPECT_GT(constrained, 1000);  // the constraints were active in most draws (f_x of either sign)
}

// 10. Infeasible: every arm at alpha = +pi (t_x >= 0) and a force along -x_B. The least-squares
// fallback keeps every constraint (no alpha jump across the range) and leaves a residual no larger
// than the unreachable |f_x| (to rounding); the rest of the wrench is met.
TEST(AllocationSeam, InfeasibleGivesBoundedResidual) {
  const Model model{VehicleParams{}};
  const Allocator alloc(model, AllocatorConfig{});
  const int ends[4] = {+1, +1, +1, +1};
  const ActuatorCommand prev = atEnds(ends);
  std::mt19937 rng(10);
  for (int k = 0; k < 200; ++k) {
    Vector6 w = invertedWrench(rng, model.mass);
    w[0] = -std::abs(w[0]) - 0.5;
    const AllocationResult res = alloc.allocate(w, zeroServoState(), &prev);
    for (int i = 0; i < kNumArms; ++i) {
      EXPECT_GE(res.t_B[3 * i], -1e-12 * res.t_B.segment<3>(3 * i).norm()) << k;
      EXPECT_GT(res.cmd.alpha[i], M_PI / 2) << k;
    }
    EXPECT_LE(res.residual, std::abs(w[0]) * (1 + 1e-9) + 1e-9) << k;
    Vector6 rest = res.wrench_achieved - w;
    rest[0] = 0.0;
    EXPECT_LT(rest.norm(), 1e-9) << k;
  }
}

// 11. A transit takes one arm out: the other three arms' map has rank 6 (any wrench exact), and
// with every arm at +pi the allocator schedules a transit of arm 2 (preferred end -pi).
TEST(AllocationSeam, ThreeArmsHaveRankSixAndTransitStarts) {
  const Model model{VehicleParams{}};
  const Allocator alloc(model, AllocatorConfig{});
  for (int j = 0; j < kNumArms; ++j) {
    Eigen::Matrix<double, 6, 9> M3;
    int c = 0;
    for (int i = 0; i < kNumArms; ++i) {
      if (i != j) M3.middleCols<3>(3 * c++) = alloc.M().middleCols<3>(3 * i);
    }
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd{Eigen::MatrixXd(M3)};
    EXPECT_GT(svd.singularValues().minCoeff(), 0.1) << j;  // ~ the lever arm 0.2 m
  }
  const int ends[4] = {+1, +1, +1, +1};
  const ActuatorCommand prev = atEnds(ends);
  SeamState seam;
  Vector6 w;
  w << 0, 0, -model.mass * 9.81, 0, 0, 0;
  AllocationResult res = alloc.allocate(w, zeroServoState(), &prev, &seam);
  EXPECT_EQ(res.transit_arm, -1);
  StateVector x = zeroServoState();
  x.segment<8>(idx::kOmega).setConstant(600.0);
  x.segment<4>(idx::kAlpha) = prev.alpha;  // the servos at their commands
  x.segment<4>(idx::kBeta) = prev.beta;
  // The run's step of the seam machine (control/seam.hpp) at the next tick starts the transit.
  seam = seamStep(seam, res.seam, x, &res.cmd, model, alloc.config());
  EXPECT_EQ(seam.transit_arm, 1);
  EXPECT_EQ(seam.target, -1);
  EXPECT_EQ(seam.phase, SeamState::Phase::kSpinDown);
  // Arm 2 hands its share over: its weight fades over transit_fade (exact throughout, its thrust
  // command falling), then it is out (rotors at speed_min, alpha held while its thrust is up) and
  // the other three carry the wrench less arm 2's measured thrust exactly.
  const ActuatorCommand first = res.cmd;
  const double t_full = res.seam.thrust_cmd[1];
  res = alloc.allocate(w, x, &first, &seam);
  EXPECT_EQ(res.transit_arm, 1);
  EXPECT_LT(res.residual, 1e-9);
  SeamState half = seam;
  half.phase_ticks = static_cast<long>(0.5 * alloc.config().transit_fade / alloc.config().control_period);
  const AllocationResult mid = alloc.allocate(w, x, &first, &half);
  EXPECT_LT(mid.residual, 1e-9);
  EXPECT_LT(mid.seam.thrust_cmd[1], 0.9 * t_full);
  EXPECT_GT(mid.seam.thrust_cmd[1], 0.0);
  SeamState out = seam;
  out.phase_ticks = static_cast<long>(alloc.config().transit_fade / alloc.config().control_period) + 1;
  res = alloc.allocate(w, x, &first, &out);
  EXPECT_EQ(res.transit_arm, 1);
  EXPECT_EQ(res.cmd.omega[2], model.params.rotor.speed_min);
  EXPECT_EQ(res.cmd.alpha[1], first.alpha[1]);
  EXPECT_LT(res.residual, 1e-9);
}
}  // namespace test_allocation
