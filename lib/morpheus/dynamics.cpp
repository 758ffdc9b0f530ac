#include "morpheus/dynamics.hpp"

#include "morpheus/small_angle.hpp"

#include <algorithm>
#include <cmath>

namespace morpheus {

Model::Model(const VehicleParams& p, bool ideal, const Eigen::Vector3d& gravity_W)
    : params(p),
      ideal_actuators(ideal),
      g_W(gravity_W),
      mass(p.mass),
      J_B(p.inertia),
      J_B_inv(p.inertia.inverse()),
      p_BA(p.arm_positions),
      spin{+1, -1, +1, -1, +1, -1, +1, -1} {}

Eigen::Vector3d thrustDirection(double a, double b) {
  const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
  return {sa * cb, -sb, ca * cb};
}
Eigen::Vector3d thrustDirectionDAlpha(double a, double b) {
  const double sa = std::sin(a), ca = std::cos(a), cb = std::cos(b);
  return {ca * cb, 0.0, -sa * cb};
}
Eigen::Vector3d thrustDirectionDBeta(double a, double b) {
  const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
  return {-sa * sb, -cb, -ca * sb};
}

namespace {

inline double clampAbs(double v, double limit) { return std::min(std::max(v, -limit), limit); }

// One servo channel: angle a, rate v (second order), command c, range [lo, hi].
inline void servoDerivative(const ServoParams& s, double a, double v, double c, double lo, double hi,
                            double& a_dot, double& v_dot) {
  if (s.response == ServoResponse::kFirstOrder) {
    a_dot = clampAbs((c - a) / s.time_constant, s.rate_max);
    v_dot = 0.0;
    return;
  }
  const double wn = s.natural_frequency;
  double acc = wn * wn * (c - a) - 2.0 * s.damping * wn * v;
  // Rate limit: the rate state does not grow beyond +-rate_max.
  if ((v >= s.rate_max && acc > 0.0) || (v <= -s.rate_max && acc < 0.0)) acc = 0.0;
  a_dot = v;
  // Hard stop at the ends of the range: the angle does not move further outward.
  if ((a >= hi && v > 0.0) || (a <= lo && v < 0.0)) {
    a_dot = 0.0;
    if ((a >= hi && acc > 0.0) || (a <= lo && acc < 0.0)) acc = 0.0;
  }
  v_dot = acc;
}

}  // namespace

void actuatorDerivatives(const Model& m, const ActuatorCommand& cmd, const double* x, double* xdot) {
  if (m.ideal_actuators) {
    for (int k = idx::kAlpha; k < idx::kSize; ++k) xdot[k] = 0.0;
    return;
  }
  const ServoParams& s = m.params.servo;
  for (int i = 0; i < kNumArms; ++i) {
    servoDerivative(s, x[idx::kAlpha + i], x[idx::kAlphaRate + i], cmd.alpha[i], s.alpha_min,
                    s.alpha_max, xdot[idx::kAlpha + i], xdot[idx::kAlphaRate + i]);
    servoDerivative(s, x[idx::kBeta + i], x[idx::kBetaRate + i], cmd.beta[i], s.beta_min, s.beta_max,
                    xdot[idx::kBeta + i], xdot[idx::kBetaRate + i]);
  }
  const double inv_tm = 1.0 / m.params.rotor.time_constant;
  for (int j = 0; j < kNumRotors; ++j) {
    xdot[idx::kOmega + j] = (cmd.omega[j] - x[idx::kOmega + j]) * inv_tm;
  }
}

void gimbalTrig(const double* x, GimbalTrig& g) {
  for (int i = 0; i < kNumArms; ++i) {
    g.sa[i] = std::sin(x[idx::kAlpha + i]);
    g.ca[i] = std::cos(x[idx::kAlpha + i]);
    g.sb[i] = std::sin(x[idx::kBeta + i]);
    g.cb[i] = std::cos(x[idx::kBeta + i]);
  }
}

void gimbalTrigFrom(const double* x, const double* x_ref, const GimbalTrig& ref, GimbalTrig& g) {
  for (int i = 0; i < kNumArms; ++i) {
    double s = 0.0, c = 1.0;
    sinCosSmall(x[idx::kAlpha + i] - x_ref[idx::kAlpha + i], s, c);
    g.sa[i] = ref.sa[i] * c + ref.ca[i] * s;  // sin(a_ref + d)
    g.ca[i] = ref.ca[i] * c - ref.sa[i] * s;
    sinCosSmall(x[idx::kBeta + i] - x_ref[idx::kBeta + i], s, c);
    g.sb[i] = ref.sb[i] * c + ref.cb[i] * s;
    g.cb[i] = ref.cb[i] * c - ref.sb[i] * s;
  }
}

BodyWrench bodyWrench(const Model& m, const double* x, const double* xdot, const GimbalTrig* trig) {
  GimbalTrig own;
  if (!trig) {
    gimbalTrig(x, own);
    trig = &own;
  }
  const double ct = m.params.rotor.thrust_coefficient;
  const double cq = m.params.rotor.drag_coefficient;
  const double Ir = m.params.rotor.inertia;
  const Eigen::Map<const Eigen::Vector3d> w_B(x + idx::kW);
  BodyWrench wr;
  for (int i = 0; i < kNumArms; ++i) {
    const double sa = trig->sa[i], ca = trig->ca[i], sb = trig->sb[i], cb = trig->cb[i];
    // u and its partials as in thrustDirection, thrustDirectionDAlpha and thrustDirectionDBeta
    // (one sin/cos per angle instead of three).
    const Eigen::Vector3d u(sa * cb, -sb, ca * cb);
    const double ad = xdot[idx::kAlpha + i], bd = xdot[idx::kBeta + i];
    const Eigen::Vector3d u_dot(ca * cb * ad - sa * sb * bd, -cb * bd, -sa * cb * ad - ca * sb * bd);
    double thrust = 0.0, drag_axial = 0.0, h_axial = 0.0, h_axial_dot = 0.0;
    for (int k = 0; k < 2; ++k) {
      const int j = 2 * i + k;
      const double W = x[idx::kOmega + j];
      const double W_dot = xdot[idx::kOmega + j];
      thrust += ct * W * W;
      drag_axial += m.spin[j] * cq * W * W;
      h_axial += m.spin[j] * Ir * W;
      h_axial_dot += m.spin[j] * Ir * W_dot;
    }
    const Eigen::Vector3d t_B = thrust * u;  // N, thrust of the arm's pair
    wr.f_B += t_B;
    wr.tau_lever_B += m.p_BA[i].cross(t_B);
    wr.tau_drag_B -= drag_axial * u;
    // h = h_axial u;  h' = h_axial' u + h_axial u'
    const Eigen::Vector3d h = h_axial * u;
    wr.tau_rotor_B -= h_axial_dot * u + h_axial * u_dot + w_B.cross(h);
  }
  return wr;
}

void rhs(const Model& m, const ActuatorCommand& cmd, const double* x, double* xdot, BodyWrench* wrench_out,
         const GimbalTrig* trig) {
  actuatorDerivatives(m, cmd, x, xdot);
  const BodyWrench wr = bodyWrench(m, x, xdot, trig);

  const Eigen::Map<const Eigen::Vector3d> v_W(x + idx::kV);
  const Eigen::Quaterniond q_WB(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
  const Eigen::Vector3d w_B = Eigen::Map<const Eigen::Vector3d>(x + idx::kW);

  Eigen::Map<Eigen::Vector3d>(xdot + idx::kP) = v_W;
  // The quaternion may drift slightly off unit length between ticks; rotate with the normalised one.
  Eigen::Map<Eigen::Vector3d>(xdot + idx::kV) = m.g_W + q_WB.normalized() * wr.f_B / m.mass;
  quaternionRate(x + idx::kQ, w_B, xdot + idx::kQ);
  const Eigen::Vector3d Jw = m.J_B * w_B;
  Eigen::Map<Eigen::Vector3d>(xdot + idx::kW) = m.J_B_inv * (wr.tau_B() - w_B.cross(Jw));
  if (wrench_out) *wrench_out = wr;
}

void setActuatorsToCommand(const ActuatorCommand& cmd, StateVector& x) {
  x.segment<4>(idx::kAlpha) = cmd.alpha;
  x.segment<4>(idx::kBeta) = cmd.beta;
  x.segment<8>(idx::kAlphaRate).setZero();
  x.segment<8>(idx::kOmega) = cmd.omega;
}

void renormalizeQuaternion(StateVector& x, bool force) {
  const double n = x.segment<4>(idx::kQ).norm();
  if (force || std::abs(n - 1.0) > kQuaternionNormTolerance) x.segment<4>(idx::kQ) /= n;
}

void applyTick(const Model& m, const ActuatorCommand& cmd, StateVector& x, bool input_changed) {
  renormalizeQuaternion(x, input_changed);
  if (m.ideal_actuators) setActuatorsToCommand(cmd, x);
}

bool sameCommand(const ActuatorCommand& a, const ActuatorCommand& b) {
  return a.alpha == b.alpha && a.beta == b.beta && a.omega == b.omega;
}

Eigen::Quaterniond quaternionWB(const StateVector& x) {
  return Eigen::Quaterniond(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
}

Eigen::Matrix3d rotationWB(const StateVector& x) { return quaternionWB(x).normalized().toRotationMatrix(); }

Vector4 armThrusts(const Model& m, const StateVector& x) {
  Vector4 t;
  const double ct = m.params.rotor.thrust_coefficient;
  for (int i = 0; i < kNumArms; ++i) {
    const double w1 = x[idx::kOmega + 2 * i], w2 = x[idx::kOmega + 2 * i + 1];
    t[i] = ct * (w1 * w1 + w2 * w2);
  }
  return t;
}

bool allFinite(const StateVector& x) { return x.allFinite(); }

}  // namespace morpheus
