// Generalized geometric controller: decoupled desired force and torque (docs/control.md).
//
// Frames: W world (z up), B body, D desired body frame. R = R_WB, R_d = R_WD.
// Desired angular velocity w_d and acceleration w_d' are expressed in D: R_d' = R_d [w_d]x.
//
// Errors:  e_p = p - p_d,  e_v = v - v_d  (W)
//          e_R = 1/2 (R_d^T R - R^T R_d)^vee,  e_w = w - R^T R_d w_d  (B)
//          Psi = 1/2 tr(I - R_d^T R),  theta = angle of R_d^T R (rad)
// Laws (derived in docs/control.md; the paper's printed signs are wrong, see paper-errata):
//   f_d   = R^T (-K_p e_p - K_v e_v - m g + m a_d - f_c)                (B)
//   tau_d = -K_R e_R - K_w e_w + w x (J w) - J (w x R^T R_d w_d - R^T R_d w_d') [- tau_c]   (B)
// with (f_c, tau_c) the expected contact wrench (expectedContact below; f_c = -f_ff + friction);
// -tau_c only with ControllerGains::contact_moment (docs/control.md, "Pressing").
// With f = f_d and tau = tau_d applied exactly:  m e_v' = -K_p e_p - K_v e_v + f_ff  and
//   J e_w' = -K_R e_R - K_w e_w. f_ff (W) is the pressing feed-forward: the force the vehicle is to
//   exert on the world through its tool during a contact phase (zero otherwise, and then the law is
//   the unchanged geometric law); a contact force f_c on the vehicle adds f_c to the right-hand
//   side, so in steady contact f_c = -f_ff + K_p e_p (docs/control.md, "Pressing").
#pragma once

#include <Eigen/Core>

#include "morpheus/model/dynamics.hpp"

namespace morpheus {

struct ControllerGains {
  Eigen::Vector3d kp = Eigen::Vector3d::Constant(12.0);  // N/m, per world axis
  Eigen::Vector3d kv = Eigen::Vector3d::Constant(8.0);   // N s/m, per world axis
  Eigen::Vector3d kR = Eigen::Vector3d::Constant(1.5);   // N m, per body axis
  Eigen::Vector3d kw = Eigen::Vector3d::Constant(0.5);   // N m s, per body axis
  // Feed forward the expected contact's moment about the centre of mass (-tau_c in the torque law).
  // Off by default: it holds the tool on the surface normal (Psi ~ 10x smaller in contact) but
  // takes away the attitude compliance that softens a faceted surface's kicks on the normal force
  // (docs/control.md, "Pressing").
  bool contact_moment = false;
};

struct DesiredState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();   // m
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   // m/s
  Eigen::Vector3d a_W = Eigen::Vector3d::Zero();   // m/s^2
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();
  Eigen::Vector3d w_D = Eigen::Vector3d::Zero();   // rad/s, in D
  Eigen::Vector3d dw_D = Eigen::Vector3d::Zero();  // rad/s^2, in D
  Eigen::Vector3d j_W = Eigen::Vector3d::Zero();   // m/s^3, jerk (not used by the law; tests, logs)
  Eigen::Vector3d f_ff_W = Eigen::Vector3d::Zero();  // N, pressing feed-forward force, in W
};

struct TrackingErrors {
  Eigen::Vector3d e_p = Eigen::Vector3d::Zero(), e_v = Eigen::Vector3d::Zero();  // W
  Eigen::Vector3d e_R = Eigen::Vector3d::Zero(), e_w = Eigen::Vector3d::Zero();  // B
  double psi = 0.0;    // -
  double theta = 0.0;  // rad
};

// Desired body wrench (B, about the centre of mass).
struct WrenchCommand {
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();    // N
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();  // N m
};

// vee of a skew-symmetric matrix.
inline Eigen::Vector3d vee(const Eigen::Matrix3d& S) { return {S(2, 1), S(0, 2), S(1, 0)}; }

// The contact wrench the pressing phase expects on the vehicle (docs/control.md, "Pressing"):
// with F = |f_ff|, the surface normal n = -f_ff / F, the normal force F n and the regularised
// Coulomb friction -mu F v_t / sqrt(|v_t|^2 + v_s^2) opposing the commanded slip v_t of the
// contact point (the tangential part of v_d + R_d (w_d x p_BT)): f_W = F n + f_t, acting at the
// contact point p_BC = p_BT - r R^T n of the actual attitude R = R_WB: tau_B = p_BC x R^T f_W.
// Without a tool f_W = -f_ff and tau_B = 0; both zero with f_ff = 0.
struct ExpectedContact {
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();    // N, on the vehicle, W
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();  // N m, its moment about the centre of mass, B
};
ExpectedContact expectedContact(const Model& model, const DesiredState& d, const Eigen::Matrix3d& R_WB);

TrackingErrors trackingErrors(const StateVector& x, const DesiredState& d);

// The geometric control law above. No allocation.
WrenchCommand geometricControl(const Model& model, const ControllerGains& gains, const StateVector& x,
                               const DesiredState& d, TrackingErrors* errors = nullptr);

}  // namespace morpheus
