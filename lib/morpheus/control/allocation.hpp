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
//
// The alpha seam (docs/control.md, "The alpha seam"; `seam_guard`, default on). With the default
// ranges alpha in [-pi, pi], beta in [-pi/2, pi/2] the thrust direction u(alpha, beta) is
// continuous except across the half plane {u_x = 0, u_z < 0} (alpha = +-pi): an arm near
// alpha = +pi can only give t_x >= 0, one near -pi only t_x <= 0, and the other branch
// (alpha + pi, pi - beta) needs |beta| > pi/2. Three parts:
//  1. Side constraints with redistribution: an arm whose alpha reference lies within
//     seam_margin of a range end a_e is held on its side, n_e . t_i >= 0 (upper end
//     n = (-cos a_e, 0, sin a_e), lower end n = (cos a_e, 0, -sin a_e)); the weighted minimum
//     norm is solved under these (at most 4) half-space constraints exactly, by enumerating the
//     active sets. An arm coming from the middle of the range (reference more than pi/2 from both
//     ends: the first command, or alpha walking through gimbal lock) whose direction lies in the
//     rear half, more than seam_margin past +-pi/2 from the middle, is assigned its preferred end: arms 1 and 3 alpha_max, arms 2
//     and 4 alpha_min, so that when every arm sits at the seam (upside down) both signs of t_x
//     remain, and any wrench is exact. If the constraints are infeasible (every arm at the same
//     end) the least-squares solution with all of them active leaves a bounded residual.
//  2. Short-way clamp in the IK: alpha never goes the long way round (more than pi) to an
//     in-range solution when the short way is blocked by an end; it stops at the end instead.
//  3. Transit (control/seam.hpp: the discrete state the run owns and advances; this class only
//     reads it): one arm at a time hands its share to the others (its weight in the minimum
//     norm fades to zero over transit_fade, W_j^-1 = (1 - smoothstep) I), leaves the allocation,
//     its rotors go to speed_min, its alpha command ramps at rate_max dt per tick to the other
//     end once its thrust is low, and it rejoins, its share fading in again. The arm out of the
//     allocation is accounted for by its measured thrust (rotor speeds and servo angles of the
//     state), so the others carry exactly the rest.
//  4. Look-ahead (with the trajectory's body rate w): arm i's desired direction d turns as
//     d' = d x w (a world-fixed force seen from a body turning at w), so its alpha rate is
//     a' = (d_z d'_x - d_x d'_z) / (d_x^2 + d_z^2); an arm whose alpha reaches its end within the
//     horizon (seam_lookahead) is reported as needing the other end, and the machine moves it there
//     before the others cross (docs/control.md, "Planning across the seam").
// Servo lead (`servo_lead`, with the same rate): a first-order servo of time constant T_s tracks a
// ramp with the lag T_s a'; the command is a + T_s a' (and b + T_s b'), which cancels it.
// Rate limit (`alpha_step_limit`, default on, not with ideal actuators): no alpha command steps
// more than rate_max dt from the previous one. An arm whose command would is held at
// a_ref +- rate_max dt: its thrust is confined to that alpha's half plane (the plane
// (cos a, 0, -sin a) . t = 0 with (sin a, 0, cos a) . t >= 0) and the constrained minimum norm is
// solved again, so the other arms carry the rest (exact while the constraints leave rank 6; else
// least squares, the residual reported). docs/control.md, "Rate-limited allocation".
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "morpheus/control/seam.hpp"
#include "morpheus/model/dynamics.hpp"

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
  bool seam_guard = true;                    // side constraints, short-way clamp, transits (above)
  double seam_margin = 0.3;                  // rad, an arm this close to an alpha end is held on its side
  double transit_thrust_fraction = 0.01;     // an arm in transit turns once its thrust is below this x T_max
  double transit_fade = 0.15;                // s, the transit arm's share fades out (spin-down) and in (spin-up)
  double seam_lookahead = 0.0;               // s, look-ahead horizon; 0: from the servo (seamLookahead())
  double lookahead_min_rate = 0.05;          // rad/s, slower predicted alpha rates start no transit
  bool servo_lead = true;                    // lead the servo commands by T_s times their rate (above)
  bool alpha_step_limit = true;              // no alpha command step beyond rate_max dt (not with ideal actuators)
};

// Arms whose alpha servo is known stuck (a detected servo_stuck fault, docs/faults.md): the
// allocation holds such an arm at its angle as the rate limit holds an arm (its thrust in the
// plane of the angle, with a non-negative in-plane part: beta's range reaches one side only), the
// others carry the rest, and the seam machine never moves it.
struct AlphaHolds {
  bool held[4] = {false, false, false, false};
  double angle[4] = {0, 0, 0, 0};  // rad
};

struct AllocationResult {
  ActuatorCommand cmd;
  Vector12 t_B = Vector12::Zero();          // N, thrust vectors after saturation
  Vector6 wrench_achieved = Vector6::Zero();  // M t of the thrusts the commands produce
  double residual = 0.0;                    // |wrench_achieved - w_d|, N and N m together
  bool saturated = false;                   // the desired wrench was scaled
  double force_scale = 1.0;                 // s applied to the force part
  double lock_blend = 0.0;                  // max_i s_i
  double arm_blend[4] = {0, 0, 0, 0};       // s_i (the alpha step limit near lock is rate_max dt / s_i)
  int side[4] = {0, 0, 0, 0};               // seam: -1 held on alpha_min's side, +1 alpha_max's, 0 free
  bool seam_constrained = false;            // a side constraint is active in t_B
  int transit_arm = -1;                     // the arm in transit (its thrust measured, not allocated), or -1
  SeamReport seam;                          // for the seam machine's next step (control/seam.hpp)
};

// The paper's closed form (arm numbering above, lz = 0): t = N w.
Vector12 closedFormAllocation(double lx, double ly, const Vector6& w);

class Allocator {
 public:
  Allocator(const Model& model, const AllocatorConfig& config);

  // Allocate the desired wrench. The reference angles for the nearest solution and for the alpha
  // step limit near lock are the previous command's when given (servos lag their commands),
  // otherwise the state's servo angles. `seam` (optional) is the transit state the run keeps and
  // advances (seamStep); without it there are no transits. `rate_B` (optional, rad/s in B) is the
  // trajectory's angular velocity R^T R_d w_d, for the look-ahead and the servo lead. No allocation.
  // `holds` (optional): arms held at a stuck alpha (AlphaHolds).
  AllocationResult allocate(const Vector6& w_d, const StateVector& x, const ActuatorCommand* previous = nullptr,
                            const SeamState* seam = nullptr, const Eigen::Vector3d* rate_B = nullptr,
                            const AlphaHolds* holds = nullptr) const;

  // The look-ahead horizon (s): the config's, or the fade-out plus a full sweep at rate_max.
  double seamLookahead() const;
  // The share of the arm in transit while it spins down (1 -> 0) or up (0 -> 1): a smoothstep over
  // transit_fade; 1 in the other phases.
  double transitFade(const SeamState& seam) const;

  const Matrix6x12& M() const { return M_; }
  const Matrix12x6& N() const { return N_; }
  bool closedFormExact() const { return closed_form_exact_; }
  double maxArmThrust() const { return t_max_; }
  const AllocatorConfig& config() const { return config_; }
  const Model& model() const { return model_; }

  // IK of one arm: thrust vector -> (alpha, beta, Omega) near the current angles, holding alpha
  // with weight `hold` in [0, 1]. If u_B is given it receives thrustDirection(alpha, beta), taken
  // from t and the sines and cosines the IK already has where it can (equal to rounding).
  // side = +-1: the arm is held on that alpha end's side; the solution is chosen nearest that
  // end (alpha_now still bounds the step near lock).
  void inverseKinematics(const Eigen::Vector3d& t, double alpha_now, double beta_now, double hold, double& alpha,
                         double& beta, double& omega, Eigen::Vector3d* u_B = nullptr, int side = 0) const;

  // Outward normal of arm i's side constraint n . t_i >= 0 at end `side` (+1 alpha_max, -1 alpha_min).
  Eigen::Vector3d sideNormal(int side) const;

 private:
  const Model& model_;
  AllocatorConfig config_;
  Matrix6x12 M_;
  Matrix12x6 N_;
  bool closed_form_exact_ = false;
  double lx_ = 0.0, ly_ = 0.0;
  double t_max_ = 0.0;

  struct Constrained;  // the result of the constrained solve (allocation.cpp)
  struct ArmConstraint {
    int arm;            // 0..3
    Eigen::Vector3d n;  // n . t_arm = 0 (equality) or >= 0
    bool equality;
  };
  // Seam sides from the unconstrained solution t0: side[i] in {-1, 0, +1}; pick[i] = side[i]
  // when the arm comes from the middle (its IK then picks the solution nearest that end), else 0.
  void seamSides(const Vector12& t0, const double* a_ref, int excluded, int* side, int* pick, bool* at_end) const;
  bool solveConstrained(const Vector6& w, const Vector12& winv, const ArmConstraint* con, int k, int excluded,
                        Constrained& out) const;
  bool subspaceMap(const Vector12& winv, const ArmConstraint* con, int k, int mask, int excluded, bool pseudo_inverse,
                   Matrix12x6* H, const Vector6* w, Vector12* t) const;
  int armConstraints(const int* side, const bool* limited, const double* a_lim, int excluded,
                     ArmConstraint* con) const;
  bool blendWeights(const Vector12& t0, double* s, AllocationResult& res) const;
  struct Arms;   // per-arm intermediate results of solveArms (allocation.cpp)
  struct Solve;  // one tick's inputs to solveArms and its steps' intermediate results (allocation.cpp)
  void solveArms(Solve& q, AllocationResult& res, Arms& arms) const;
  void minimumNorm(Solve& q, AllocationResult& res) const;
  void seamConstraints(Solve& q, AllocationResult& res) const;
  Vector12 constrainedPass(Solve& q, AllocationResult& res) const;
  bool armPass(Solve& q, int i, const Eigen::Vector3d& ti, AllocationResult& res, Arms& arms) const;
  void lookAhead(const Vector12& t0, const double* a_ref, const double* s, int excluded, const Eigen::Vector3d& rate_B,
                 SeamReport& rep) const;
  void servoLead(const Eigen::Vector3d& u, const Eigen::Vector3d& rate_B, double blend, double alpha,
                 double& lead_a, double& lead_b) const;
  void transitCommand(const ActuatorCommand& previous, const SeamState& seam, AllocationResult& res) const;
  void heldArm(const Eigen::Vector3d& t, double a_lim, double& alpha, double& beta, double& omega,
               Eigen::Vector3d& u) const;
  Vector12 saturate(const Vector6& w_d, const Vector12& t0, const Matrix12x6* H, const Matrix12x6* WMt,
                    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>>* A_ldlt, AllocationResult& res) const;
};

}  // namespace morpheus
