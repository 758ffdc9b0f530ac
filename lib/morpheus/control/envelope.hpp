// Force and torque envelopes of the vehicle (docs/envelope.md): in each direction d, the largest
// wrench s d the arms can make with the other three wrench components zero, for
//   (a) the minimum-norm (pseudo-inverse) allocation t = N w, scaled until the first arm
//       saturates: s_pinv = min_i T_max,i / |N_i d|, and
//   (b) the optimal allocation: s* = max s subject to M t = s w_d, |t_i|_2 <= T_max,i, a
//       second-order cone programme (3 K + 1 variables for K live arms, K cones, 6 equalities).
// (b) is solved by a primal log-barrier method (equality-constrained Newton on the central path)
// and certified per direction by the conic dual:
//   s* <= min over u with u . w_d = 1 of  sum_i T_max,i |M_i^T u|
// (for any feasible t: s = u^T M t = sum_i (M_i^T u) . t_i <= sum_i T_max,i |M_i^T u|). The
// barrier method's equality multiplier gives u; the primal point t is strictly feasible. The
// certificate is the pair (lower bound s from t, upper bound from u).
//
// Faults (EnvelopeFault): an arm lost (T_max,i = 0, its columns removed), or one rotor of a pair
// dead: T_max,i halves, and the lone rotor's drag reaction adds kappa t_i to the torque, kappa =
// +c_q / c_t when the lower rotor (spin -u_i) is the one left, -c_q / c_t for the upper one
// (model/dynamics.hpp: tau_drag = -sum_j s_j c_q W_j^2 u_i). Both rotors of an arm dead is the
// arm lost.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "morpheus/model/vehicle.hpp"

namespace morpheus {

struct EnvelopeFault {
  enum class Kind { kArmLost, kRotorDead };
  Kind kind = Kind::kArmLost;
  int arm = 0;         // 0..3
  bool upper = true;   // kRotorDead: the upper rotor is the dead one
};

// "arm:I" or "rotor:I:upper|lower" (I = 1..4). Throws InputError naming the text and the forms.
EnvelopeFault parseEnvelopeFault(const std::string& text);
std::string faultText(const EnvelopeFault& f);  // back to the command-line form

// The wrench map of the live actuators and each arm's thrust bound.
struct EnvelopeProblem {
  Eigen::Matrix<double, 6, 12> M = Eigen::Matrix<double, 6, 12>::Zero();  // [f; tau] = M t
  std::array<double, 4> t_max{};  // N per arm; 0: arm lost (its columns of M are zero)
};

// Build from the vehicle (M as Allocator::M(): [I; [p_BAi]x] per arm) and the fault set.
// Throws InputError if a fault names an arm twice inconsistently (both rotors dead is allowed:
// the arm is lost).
EnvelopeProblem buildEnvelopeProblem(const VehicleParams& vehicle, const std::vector<EnvelopeFault>& faults);

// n quasi-uniform unit vectors (Fibonacci lattice: z_k = 1 - (2k + 1)/n, golden-angle azimuths).
std::vector<Eigen::Vector3d> fibonacciSphere(int n);

// One direction's optimal scale with its certificate.
struct OptimalScale {
  double s = 0.0;           // lower bound: the scale of the feasible point t
  double upper = 0.0;       // upper bound from the dual vector u (u . w_d = 1)
  Eigen::Matrix<double, 12, 1> t = Eigen::Matrix<double, 12, 1>::Zero();  // feasible point, N
  Eigen::Matrix<double, 6, 1> u = Eigen::Matrix<double, 6, 1>::Zero();    // dual vector
  double max_load = 0.0;    // max_i |t_i| / T_max,i (<= 1)
  double residual = 0.0;    // |M t - s w_d|
  int newton_steps = 0;
  bool converged = false;   // gap <= tol * max(s, scale)
};

// Pseudo-inverse scale: s_pinv = min_i T_max,i / |(N w_d)_i| with N = pinv(M); 0 when w_d is not
// in the range of M (rank-deficient fault sets). t_out (optional) receives s_pinv N w_d.
double pinvScale(const EnvelopeProblem& p, const Eigen::Matrix<double, 12, 6>& N, const Eigen::Matrix<double, 6, 1>& w_d,
                 Eigen::Matrix<double, 12, 1>* t_out = nullptr);
// The Moore-Penrose pseudo-inverse of p.M (SVD; equals Allocator::N() for the nominal vehicle).
Eigen::Matrix<double, 12, 6> pseudoInverse(const Eigen::Matrix<double, 6, 12>& M);

// max s: M t = s w_d, |t_i| <= T_max,i. rel_gap: the certificate's target gap relative to
// max(s, sum_i T_max,i |w_d|-scale) (docs/envelope.md).
OptimalScale optimalScale(const EnvelopeProblem& p, const Eigen::Matrix<double, 6, 1>& w_d, double rel_gap = 1e-7);

// The dual bound of any u (u . w_d need not be 1: it is normalised; +inf when u . w_d <= 0).
double dualBound(const EnvelopeProblem& p, const Eigen::Matrix<double, 6, 1>& w_d, const Eigen::Matrix<double, 6, 1>& u);

struct EnvelopeRow {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  double pinv = 0.0;   // N (force) or N m (torque)
  OptimalScale opt;
};

struct EnvelopeStats {
  double min = 0.0, max = 0.0, ratio = 0.0;  // ratio = min / max
  Eigen::Vector3d argmin = Eigen::Vector3d::Zero(), argmax = Eigen::Vector3d::Zero();
};

struct Envelope {
  std::vector<EnvelopeRow> force, torque;  // zero torque / zero force
  EnvelopeStats force_pinv, force_opt, torque_pinv, torque_opt;
  double max_gap_rel = 0.0;       // largest certificate gap / max(s, scale) over all directions
  double force_gain = 0.0, torque_gain = 0.0;  // max over directions of opt / pinv - 1
  Eigen::Vector3d force_gain_dir = Eigen::Vector3d::Zero(), torque_gain_dir = Eigen::Vector3d::Zero();
  int rank = 0;                   // rank of M
  bool all_converged = true;
};

// Both envelopes over `directions` (unit vectors).
Envelope computeEnvelope(const EnvelopeProblem& p, const std::vector<Eigen::Vector3d>& directions);

EnvelopeStats envelopeStats(const std::vector<EnvelopeRow>& rows, bool optimal);

}  // namespace morpheus
