// Control allocation: desired body wrench -> per-arm thrust vectors -> (alpha, beta, Omega).
//
// Virtual input t = [t_1; t_2; t_3; t_4] (arm thrust vectors in B, N). Wrench map (the co-axial
// drag torques cancel because both rotors of an arm get the same speed):
//   [f; tau] = M t,   M = [I I I I; [p_BA1]x [p_BA2]x [p_BA3]x [p_BA4]x]   (6 x 12)
// Minimum-norm allocation: t = N w with N = M^T (M M^T)^-1 (Moore-Penrose), computed once when
// the allocator is built. For the paper's layout (arms (+lx,+ly), (+lx,-ly), (-lx,-ly),
// (-lx,+ly), lz = 0, centre of mass at the centroid) N equals the paper's closed form, which is
// then used as a fast path (proven equal in tests/test_allocation.cpp).
//
// Gimbal lock (|beta| near pi/2, thrust along +-y_B): alpha becomes ill-defined and a tiny change
// of the desired direction can ask for a large alpha swing. Hybrid: each arm i gets a blend
// weight s_i in [0, 1] (smoothstep of |beta_i| of the minimum-norm solution between blend_start
// and blend_full). Each arm's x component (the yaw directions t_psi lie in the x-y plane, and an x
// component near lock is what asks for alpha swings) is penalised by 1 + s_i lambda in a weighted
// minimum-norm allocation
//   t = W^-1 M^T (M W^-1 M^T)^-1 w,
// so that arms near lock make yaw torque by differential thrust along y_B (tau_z = sum x_i t_iy)
// while a force along x_B, which has no alternative, is still allocated. In the IK the alpha step
// per control tick is limited to rate_max dt / s_i: at full lock no faster than the servo, and
// continuous in s_i (no switching, no chatter).
//
// Saturation (an arm over its maximum thrust T_max = 2 c_t W_max^2): `keep_torque` (default)
// keeps the torque and scales the force part by the largest s in [0, 1] that keeps every arm
// within T_max (if the torque alone is infeasible, the torque is scaled down too and the force
// is dropped); `scale_wrench` scales force and torque together. Either way the CSV shows the
// residual |M t_achieved - w_d| and a saturation flag; no arm is clipped on its own.
//
// IK per arm: Omega = sqrt(|t_i| / (2 c_t)) for both rotors; (alpha, beta) among the equivalent
// solutions (alpha + 2 k pi, and (alpha + pi, pi - beta)) the one within the servo ranges nearest
// the previous command; beta = atan2(-t_y, sin(alpha) t_x + cos(alpha) t_z) for the chosen
// alpha, which gives -asin(t_y / |t|) exactly when alpha = atan2(t_x, t_z).
#pragma once

#include <Eigen/Core>

#include "morpheus/dynamics.hpp"

namespace morpheus {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector12 = Eigen::Matrix<double, 12, 1>;
using Matrix6x12 = Eigen::Matrix<double, 6, 12>;
using Matrix12x6 = Eigen::Matrix<double, 12, 6>;

enum class SaturationStrategy { kKeepTorque, kScaleWrench };

struct AllocatorConfig {
  bool gimbal_lock_hybrid = true;
  double blend_start = 70.0 * M_PI / 180.0;  // rad, |beta| where the hybrid starts to blend in
  double blend_full = 85.0 * M_PI / 180.0;   // rad, |beta| where the blend is complete (alpha step <= rate_max dt)
  double lock_penalty = 1e4;                 // lambda, weight on a locked arm's x component
  double control_period = 1e-3;              // s, for the alpha step limit near lock
  SaturationStrategy saturation = SaturationStrategy::kKeepTorque;
  bool use_closed_form = true;               // the paper's closed form where it is exact
};

struct AllocationResult {
  ActuatorCommand cmd;
  Vector12 t_B = Vector12::Zero();          // N, thrust vectors after saturation
  Vector6 wrench_achieved = Vector6::Zero();  // M t of the thrusts the commands produce
  double residual = 0.0;                    // |wrench_achieved - w_d|, N and N m together
  bool saturated = false;                   // the desired wrench was scaled
  double force_scale = 1.0;                 // s applied to the force part
  double lock_blend = 0.0;                  // max_i s_i
};

// The paper's closed form (arm numbering above, lz = 0): t = N w.
Vector12 closedFormAllocation(double lx, double ly, const Vector6& w);

class Allocator {
 public:
  Allocator(const Model& model, const AllocatorConfig& config);

  // Allocate the desired wrench. The reference angles for the nearest solution and for the alpha
  // step limit near lock are the previous command's when given (servos lag their commands),
  // otherwise the state's servo angles. No allocation.
  AllocationResult allocate(const Vector6& w_d, const StateVector& x, const ActuatorCommand* previous = nullptr) const;

  const Matrix6x12& M() const { return M_; }
  const Matrix12x6& N() const { return N_; }
  bool closedFormExact() const { return closed_form_exact_; }
  double maxArmThrust() const { return t_max_; }
  const AllocatorConfig& config() const { return config_; }

  // IK of one arm: thrust vector -> (alpha, beta, Omega) near the current angles, holding alpha
  // with weight `hold` in [0, 1]. If u_B is given it receives thrustDirection(alpha, beta), taken
  // from t and the sines and cosines the IK already has where it can (equal to rounding).
  void inverseKinematics(const Eigen::Vector3d& t, double alpha_now, double beta_now, double hold, double& alpha,
                         double& beta, double& omega, Eigen::Vector3d* u_B = nullptr) const;

 private:
  const Model& model_;
  AllocatorConfig config_;
  Matrix6x12 M_;
  Matrix12x6 N_;
  bool closed_form_exact_ = false;
  double lx_ = 0.0, ly_ = 0.0;
  double t_max_ = 0.0;
};

}  // namespace morpheus
