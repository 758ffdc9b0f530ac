#include "morpheus/control/controller.hpp"

#include <cmath>

namespace morpheus {

TrackingErrors trackingErrors(const StateVector& x, const DesiredState& d) {
  TrackingErrors e;
  const Eigen::Matrix3d R = rotationWB(x);
  const Eigen::Vector3d w_B = x.segment<3>(idx::kW);
  e.e_p = x.segment<3>(idx::kP) - d.p_W;
  e.e_v = x.segment<3>(idx::kV) - d.v_W;
  const Eigen::Matrix3d RdtR = d.R_WD.transpose() * R;
  e.e_R = 0.5 * vee(RdtR - RdtR.transpose());
  e.e_w = w_B - R.transpose() * d.R_WD * d.w_D;
  e.psi = 0.5 * (3.0 - RdtR.trace());
  // theta from the quaternion of R_d^T R: accurate near 0 and near pi.
  const Eigen::Quaterniond q(RdtR);
  e.theta = 2.0 * std::atan2(q.vec().norm(), std::abs(q.w()));
  return e;
}

ExpectedContact expectedContact(const Model& m, const DesiredState& d, const Eigen::Matrix3d& R) {
  ExpectedContact c;
  const ContactParams& cp = m.params.tool.contact;
  const double F = d.f_ff_W.norm();
  if (!(F > 0.0)) return c;
  if (!cp.enabled) {  // no tool modelled: the commanded normal force only (the law before)
    c.f_W = -d.f_ff_W;
    return c;
  }
  const Eigen::Vector3d n = -d.f_ff_W / F;  // the surface's outward normal: the tool pushes along -n
  // The commanded slip of the contact point: the desired motion of the tip, tangential part.
  const Eigen::Vector3d v_C = d.v_W + d.R_WD * d.w_D.cross(cp.p_BT);
  const Eigen::Vector3d v_t = v_C - n.dot(v_C) * n;
  const double vs = cp.stiction_velocity;
  const Eigen::Vector3d f_t = -cp.friction * F * v_t / std::sqrt(v_t.squaredNorm() + vs * vs);
  c.f_W = F * n + f_t;
  const Eigen::Vector3d p_BC = cp.p_BT - cp.tip_radius * (R.transpose() * n);
  c.tau_B = p_BC.cross(R.transpose() * c.f_W);
  return c;
}

WrenchCommand geometricControl(const Model& m, const ControllerGains& k, const StateVector& x, const DesiredState& d,
                               TrackingErrors* errors_out) {
  const TrackingErrors e = trackingErrors(x, d);
  const Eigen::Matrix3d R = rotationWB(x);
  const Eigen::Vector3d w = x.segment<3>(idx::kW);
  WrenchCommand u;
  // The contact the pressing phase expects is cancelled: -f_c in the force (f_c = -f_ff without
  // friction: the unchanged f_ff term) and, with contact_moment, -tau_c in the torque.
  const ExpectedContact c = expectedContact(m, d, R);
  const Eigen::Vector3d F_W =
      -k.kp.cwiseProduct(e.e_p) - k.kv.cwiseProduct(e.e_v) - m.mass * m.g_W + m.mass * d.a_W - c.f_W;
  u.f_B = R.transpose() * F_W;
  const Eigen::Matrix3d RtRd = R.transpose() * d.R_WD;
  const Eigen::Vector3d wd_B = RtRd * d.w_D;
  const Eigen::Vector3d dwd_B = RtRd * d.dw_D;
  u.tau_B = -k.kR.cwiseProduct(e.e_R) - k.kw.cwiseProduct(e.e_w) + w.cross(m.J_B * w) -
            m.J_B * (w.cross(wd_B) - dwd_B);
  if (k.contact_moment) u.tau_B -= c.tau_B;
  if (errors_out) *errors_out = e;
  return u;
}

}  // namespace morpheus
