#include "morpheus/model/actuator_flow.hpp"

#include <cmath>

namespace morpheus {

static_assert(ridx::kP == idx::kP && ridx::kV == idx::kV && ridx::kQ == idx::kQ && ridx::kL == idx::kW,
              "p_W, v_W, q_WB share their indices in the full and the reduced state");
static_assert(idx::kBeta == idx::kAlpha + 4, "servo channels 4..7 are the betas");

bool hasExactActuatorFlow(const Model& m) {
  return !m.ideal_actuators && m.params.servo.response == ServoResponse::kFirstOrder;
}

void ActuatorFlow::begin(const Model& m, const ActuatorCommand& cmd, const double* x, double t0) {
  t0_ = t0;
  inv_tm_ = 1.0 / m.params.rotor.time_constant;
  ts_ = m.params.servo.time_constant;
  inv_ts_ = 1.0 / ts_;
  for (int j = 0; j < kNumRotors; ++j) {
    rotor_c_[j] = cmd.omega[j];
    rotor_d_[j] = x[idx::kOmega + j] - cmd.omega[j];
  }
  for (int k = 0; k < kNumServos; ++k) {
    const double a0 = x[idx::kAlpha + k];  // kBeta = kAlpha + 4: channels 4..7 are the betas
    const double c = k < 4 ? cmd.alpha[k] : cmd.beta[k - 4];
    const double d0 = c - a0;
    servo_c_[k] = c;
    servo_a0_[k] = a0;
    sin_c_[k] = std::sin(c);
    cos_c_[k] = std::cos(c);
    servo_d0_[k] = d0;
    rate_[k] = servoRateMax(m, k);  // a fault may lower one channel's limit
    if (std::abs(d0) > rate_[k] * ts_) {
      servo_s_[k] = d0 > 0.0 ? 1.0 : -1.0;
      servo_t1_[k] = (std::abs(d0) - rate_[k] * ts_) / rate_[k];
      sin_a0_[k] = std::sin(a0);  // only the rate-limited segment starts from a0
      cos_a0_[k] = std::cos(a0);
    } else {
      servo_s_[k] = 0.0;
      servo_t1_[k] = 0.0;
    }
  }
}

inline void ActuatorFlow::servoAt(int k, double tau, double e_ts, double& a, double& a_dot) const {
  const double s = servo_s_[k];
  if (s == 0.0) {
    a = servo_c_[k] - servo_d0_[k] * e_ts;
    a_dot = servo_d0_[k] * e_ts * inv_ts_;
  } else if (tau <= servo_t1_[k]) {
    a = servo_a0_[k] + s * rate_[k] * tau;
    a_dot = s * rate_[k];
  } else {
    const double e = std::exp(-(tau - servo_t1_[k]) * inv_ts_);
    a = servo_c_[k] - s * rate_[k] * ts_ * e;
    a_dot = s * rate_[k] * e;
  }
}

// sin and cos of the servo angle at tau: a = c - delta (exponential segments) or a = a0 + delta
// (rate-limited segment), with sin/cos of c and a0 taken at begin().
inline void ActuatorFlow::servoTrig(int k, double tau, double e_ts, double& s, double& c) const {
  const double sg = servo_s_[k];
  double sd = 0.0, cd = 1.0;
  if (sg == 0.0 || tau > servo_t1_[k]) {
    const double delta = sg == 0.0 ? servo_d0_[k] * e_ts : sg * rate_[k] * ts_ * std::exp(-(tau - servo_t1_[k]) * inv_ts_);
    sinCosSmall(delta, sd, cd);
    s = sin_c_[k] * cd - cos_c_[k] * sd;  // sin(c - delta)
    c = cos_c_[k] * cd + sin_c_[k] * sd;  // cos(c - delta)
  } else {
    sinCosSmall(sg * rate_[k] * tau, sd, cd);
    s = sin_a0_[k] * cd + cos_a0_[k] * sd;  // sin(a0 + delta)
    c = cos_a0_[k] * cd - sin_a0_[k] * sd;
  }
}

void ActuatorFlow::trigAt(double t, GimbalTrig& g, double* omega) const {
  const double tau = t - t0_;
  const double e_tm = std::exp(-tau * inv_tm_);
  const double e_ts = std::exp(-tau * inv_ts_);
  for (int j = 0; j < kNumRotors; ++j) omega[j] = rotor_c_[j] + rotor_d_[j] * e_tm;
  for (int k = 0; k < 4; ++k) servoTrig(k, tau, e_ts, g.sa[k], g.ca[k]);
  for (int k = 0; k < 4; ++k) servoTrig(4 + k, tau, e_ts, g.sb[k], g.cb[k]);
}

void ActuatorFlow::at(double t, double* alpha, double* beta, double* omega) const {
  const double tau = t - t0_;
  const double e_tm = std::exp(-tau * inv_tm_);
  const double e_ts = std::exp(-tau * inv_ts_);
  for (int j = 0; j < kNumRotors; ++j) omega[j] = rotor_c_[j] + rotor_d_[j] * e_tm;
  double unused = 0.0;
  for (int k = 0; k < 4; ++k) servoAt(k, tau, e_ts, alpha[k], unused);
  for (int k = 0; k < 4; ++k) servoAt(4 + k, tau, e_ts, beta[k], unused);
}

void ActuatorFlow::rates(double t, double* alpha_dot, double* beta_dot, double* omega_dot) const {
  const double tau = t - t0_;
  const double e_tm = std::exp(-tau * inv_tm_);
  const double e_ts = std::exp(-tau * inv_ts_);
  for (int j = 0; j < kNumRotors; ++j) omega_dot[j] = -rotor_d_[j] * e_tm * inv_tm_;
  double unused = 0.0;
  for (int k = 0; k < 4; ++k) servoAt(k, tau, e_ts, unused, alpha_dot[k]);
  for (int k = 0; k < 4; ++k) servoAt(4 + k, tau, e_ts, unused, beta_dot[k]);
}

void ActuatorFlow::writeState(double t, double* x) const {
  at(t, x + idx::kAlpha, x + idx::kBeta, x + idx::kOmega);
  for (int k = 0; k < kNumServos; ++k) x[idx::kAlphaRate + k] = 0.0;  // unused by first-order servos
}

namespace {

// Thrust, lever and drag torques, and rotor momentum of the four arms at the given actuator states.
struct ArmSums {
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();    // N
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();  // N m, lever arms + drag reaction
  Eigen::Vector3d h_B = Eigen::Vector3d::Zero();    // N m s
};

// u_i = [sin a cos b, -sin b, cos a cos b] from the sines and cosines of the gimbal angles. Sums
// in local scalars, as in bodyWrench().
inline ArmSums armSums(const Model& m, const GimbalTrig& g, const double* omega) {
  const double ct = m.params.rotor.thrust_coefficient;
  const double cq = m.params.rotor.drag_coefficient;
  const double Ir = m.params.rotor.inertia;
  double f[3] = {0, 0, 0}, tau[3] = {0, 0, 0}, h[3] = {0, 0, 0};
  for (int i = 0; i < kNumArms; ++i) {
    const double ux = g.sa[i] * g.cb[i], uy = -g.sb[i], uz = g.ca[i] * g.cb[i];
    const double Wu = omega[2 * i], Wl = omega[2 * i + 1];  // s = +1 upper, -1 lower
    // Per-rotor fault factors on c_t and c_q (model/faults.hpp; 1 when healthy).
    const double ku = m.faults.thrust_scale[2 * i] * Wu * Wu, kl = m.faults.thrust_scale[2 * i + 1] * Wl * Wl;
    const double thrust = ct * (ku + kl);
    const double drag = cq * (ku - kl);
    const double h_axial = Ir * (Wu - Wl);
    const double tx = thrust * ux, ty = thrust * uy, tz = thrust * uz;
    const Eigen::Vector3d& r = m.p_BA[i];
    f[0] += tx;
    f[1] += ty;
    f[2] += tz;
    // p_BAi x t_i - drag u_i
    tau[0] += (r.y() * tz - r.z() * ty) - drag * ux;
    tau[1] += (r.z() * tx - r.x() * tz) - drag * uy;
    tau[2] += (r.x() * ty - r.y() * tx) - drag * uz;
    h[0] += h_axial * ux;
    h[1] += h_axial * uy;
    h[2] += h_axial * uz;
  }
  ArmSums s;
  s.f_B = Eigen::Vector3d(f[0], f[1], f[2]);
  s.tau_B = Eigen::Vector3d(tau[0], tau[1], tau[2]);
  s.h_B = Eigen::Vector3d(h[0], h[1], h[2]);
  return s;
}

}  // namespace

void reducedRhs(const Model& m, const ActuatorFlow& flow, double t, const double* y, double* ydot,
                const ContactPatch* patch) {
  GimbalTrig g;
  double omega[kNumRotors];
  flow.trigAt(t, g, omega);
  ArmSums s = armSums(m, g, omega);
  const Eigen::Quaterniond q_WB(y[ridx::kQ], y[ridx::kQ + 1], y[ridx::kQ + 2], y[ridx::kQ + 3]);
  const Eigen::Map<const Eigen::Vector3d> L_B(y + ridx::kL);
  const Eigen::Vector3d w_B = m.J_B_inv * (L_B - s.h_B);
  if (contactActive(m, patch)) {
    ContactSample c;
    contactSample(m.params.tool.contact, *patch, Eigen::Map<const Eigen::Vector3d>(y + ridx::kP),
                  Eigen::Map<const Eigen::Vector3d>(y + ridx::kV), q_WB.normalized().toRotationMatrix(), w_B, c);
    s.f_B += c.f_B;
    s.tau_B += c.tau_B;
  }
  if (m.drag_on) {
    Eigen::Vector3d f_aero_B, tau_aero_B;
    aeroWrench(m, q_WB.normalized(), y + ridx::kV, f_aero_B, tau_aero_B);
    s.f_B += f_aero_B;
    s.tau_B += tau_aero_B;
  }
  Eigen::Map<Eigen::Vector3d>(ydot + ridx::kP) = Eigen::Map<const Eigen::Vector3d>(y + ridx::kV);
  // As in rhs(): rotate with the normalised quaternion.
  Eigen::Map<Eigen::Vector3d>(ydot + ridx::kV) = m.g_W + q_WB.normalized() * s.f_B / m.mass;
  quaternionRate(y + ridx::kQ, w_B, ydot + ridx::kQ);
  Eigen::Map<Eigen::Vector3d>(ydot + ridx::kL) = s.tau_B - w_B.cross(L_B);
}

void reducedContactEvents(const Model& m, const ActuatorFlow& flow, double t, const double* y,
                          const ContactPatch& patch, double* g) {
  GimbalTrig trig;
  double omega[kNumRotors];
  flow.trigAt(t, trig, omega);
  const Eigen::Vector3d h_B = armSums(m, trig, omega).h_B;
  const Eigen::Vector3d w_B = m.J_B_inv * (Eigen::Map<const Eigen::Vector3d>(y + ridx::kL) - h_B);
  const Eigen::Quaterniond q_WB(y[ridx::kQ], y[ridx::kQ + 1], y[ridx::kQ + 2], y[ridx::kQ + 3]);
  contactEvents(m.params.tool.contact, patch, Eigen::Map<const Eigen::Vector3d>(y + ridx::kP),
                Eigen::Map<const Eigen::Vector3d>(y + ridx::kV), q_WB.normalized().toRotationMatrix(), w_B, g);
}

void toReduced(const Model& m, const double* x, double* y) {
  for (int k = 0; k < 10; ++k) y[k] = x[k];  // p_W, v_W, q_WB share their indices
  const Eigen::Vector3d L_B = m.J_B * Eigen::Map<const Eigen::Vector3d>(x + idx::kW) + rotorMomentum(m, x);
  Eigen::Map<Eigen::Vector3d>(y + ridx::kL) = L_B;
}

void fromReduced(const Model& m, const ActuatorFlow& flow, double t, const double* y, double* x) {
  for (int k = 0; k < 10; ++k) x[k] = y[k];
  flow.writeState(t, x);
  GimbalTrig g;
  double omega[kNumRotors];
  flow.trigAt(t, g, omega);
  const Eigen::Vector3d h_B = armSums(m, g, omega).h_B;
  Eigen::Map<Eigen::Vector3d>(x + idx::kW) = m.J_B_inv * (Eigen::Map<const Eigen::Vector3d>(y + ridx::kL) - h_B);
}

}  // namespace morpheus
