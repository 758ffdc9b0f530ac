#include "morpheus/model/dynamics.hpp"

#include "morpheus/model/small_angle.hpp"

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
      spin{+1, -1, +1, -1, +1, -1, +1, -1},
      drag_on(p.drag.active()) {}

void aeroWrench(const Model& m, const Eigen::Quaterniond& q_WB, const double* v_W, Eigen::Vector3d& f_B,
                Eigen::Vector3d& tau_B) {
  Eigen::Vector3d v_air_W = Eigen::Map<const Eigen::Vector3d>(v_W);
  if (m.wind_W) v_air_W -= *m.wind_W;
  bodyDrag(m.params.drag, q_WB.conjugate() * v_air_W, f_B, tau_B);
}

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
inline void servoDerivative(const ServoParams& s, double rate_max, double a, double v, double c, double lo,
                            double hi, double& a_dot, double& v_dot) {
  if (s.response == ServoResponse::kFirstOrder) {
    a_dot = clampAbs((c - a) / s.time_constant, rate_max);
    v_dot = 0.0;
    return;
  }
  const double wn = s.natural_frequency;
  double acc = wn * wn * (c - a) - 2.0 * s.damping * wn * v;
  // Rate limit: the rate state saturates at +-rate_max.
  if ((v >= rate_max && acc > 0.0) || (v <= -rate_max && acc < 0.0)) acc = 0.0;
  a_dot = v;
  // Hard stop (dynamics.hpp): at the stop with v = 0 (after the impact event) and pushed outward,
  // the servo rests: a' = 0, v' = 0. v outward at the stop only occurs between an impact and its
  // event (or within an RK4 step); the outward motion and acceleration are gated there too.
  if (a >= hi && v >= 0.0) {
    a_dot = 0.0;
    acc = std::min(acc, 0.0);
  } else if (a <= lo && v <= 0.0) {
    a_dot = 0.0;
    acc = std::max(acc, 0.0);
  }
  v_dot = acc;
}

// Servo channel k's range (0..3 alpha, 4..7 beta).
inline void servoRange(const ServoParams& s, int k, double& lo, double& hi) {
  lo = k < 4 ? s.alpha_min : s.beta_min;
  hi = k < 4 ? s.alpha_max : s.beta_max;
}

}  // namespace

void actuatorDerivatives(const Model& m, const ActuatorCommand& cmd, const double* x, double* xdot) {
  if (m.ideal_actuators) {
    for (int k = idx::kAlpha; k < idx::kSize; ++k) xdot[k] = 0.0;
    return;
  }
  const ServoParams& s = m.params.servo;
  for (int i = 0; i < kNumArms; ++i) {
    servoDerivative(s, servoRateMax(m, i), x[idx::kAlpha + i], x[idx::kAlphaRate + i], cmd.alpha[i], s.alpha_min,
                    s.alpha_max, xdot[idx::kAlpha + i], xdot[idx::kAlphaRate + i]);
    servoDerivative(s, servoRateMax(m, 4 + i), x[idx::kBeta + i], x[idx::kBetaRate + i], cmd.beta[i], s.beta_min,
                    s.beta_max, xdot[idx::kBeta + i], xdot[idx::kBetaRate + i]);
  }
  const double inv_tm = 1.0 / m.params.rotor.time_constant;
  for (int j = 0; j < kNumRotors; ++j) {
    xdot[idx::kOmega + j] = (cmd.omega[j] - x[idx::kOmega + j]) * inv_tm;
  }
}

static_assert(idx::kBeta == idx::kAlpha + 4 && idx::kBetaRate == idx::kAlphaRate + 4,
              "servo channel k: angle kAlpha + k, rate kAlphaRate + k");

bool hasServoConstraints(const Model& m) {
  return !m.ideal_actuators && m.params.servo.response == ServoResponse::kSecondOrder;
}

void servoConstraintEvents(const Model& m, const double* x, double* g) {
  const ServoParams& s = m.params.servo;
  for (int k = 0; k < kNumServos; ++k) {
    double lo = 0.0, hi = 0.0;
    servoRange(s, k, lo, hi);
    const double a = x[idx::kAlpha + k], v = x[idx::kAlphaRate + k];
    // One function per constraint pair (CVODE's root search costs per function and step): the
    // two stops are far apart, so at most one of a - hi and lo - a is near zero at a time.
    g[2 * k] = std::max(a - hi, lo - a);
    g[2 * k + 1] = std::abs(v) - servoRateMax(m, k);
  }
}

bool projectServoStates(const Model& m, double* x) {
  if (!hasServoConstraints(m)) return false;
  const ServoParams& s = m.params.servo;
  bool changed = false;
  for (int k = 0; k < kNumServos; ++k) {
    double lo = 0.0, hi = 0.0;
    servoRange(s, k, lo, hi);
    double& a = x[idx::kAlpha + k];
    double& v = x[idx::kAlphaRate + k];
    double a1 = a, v1 = clampAbs(v, servoRateMax(m, k));
    if (a1 >= hi) {
      a1 = hi;
      v1 = std::min(v1, 0.0);  // plastic impact: the outward rate is absorbed by the stop
    } else if (a1 <= lo) {
      a1 = lo;
      v1 = std::max(v1, 0.0);
    }
    changed = changed || a1 != a || v1 != v;
    a = a1;
    v = v1;
  }
  return changed;
}

void gimbalTrig(const double* x, GimbalTrig& g) {
  for (int i = 0; i < kNumArms; ++i) {
    // Angles read into locals first: g may alias x for the compiler, which would then not merge
    // each sin/cos pair into one sincos call.
    const double a = x[idx::kAlpha + i], b = x[idx::kBeta + i];
    const double sa = std::sin(a), ca = std::cos(a), sb = std::sin(b), cb = std::cos(b);
    g.sa[i] = sa;
    g.ca[i] = ca;
    g.sb[i] = sb;
    g.cb[i] = cb;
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
  // Sums in local scalars (x and xdot may alias anything for the compiler; Eigen temporaries
  // written to wr every arm cost twice the arithmetic).
  double f[3] = {0, 0, 0}, lever[3] = {0, 0, 0}, drag[3] = {0, 0, 0}, rotor[3] = {0, 0, 0}, h[3] = {0, 0, 0};
  for (int i = 0; i < kNumArms; ++i) {
    const double sa = trig->sa[i], ca = trig->ca[i], sb = trig->sb[i], cb = trig->cb[i];
    // u and its time derivative as in thrustDirection, thrustDirectionDAlpha and
    // thrustDirectionDBeta (one sin/cos per angle instead of three).
    const double ux = sa * cb, uy = -sb, uz = ca * cb;
    const double ad = xdot[idx::kAlpha + i], bd = xdot[idx::kBeta + i];
    const double udx = uz * ad - sa * sb * bd, udy = -cb * bd, udz = -ux * ad - ca * sb * bd;
    const int j0 = 2 * i, j1 = 2 * i + 1;
    const double W0 = x[idx::kOmega + j0], W1 = x[idx::kOmega + j1];
    const double s0 = m.spin[j0], s1 = m.spin[j1];
    // Per-rotor fault factors on c_t and c_q (1 when healthy: bitwise the healthy sums).
    const double k0 = m.faults.thrust_scale[j0] * W0 * W0, k1 = m.faults.thrust_scale[j1] * W1 * W1;
    const double thrust = ct * (k0 + k1);             // N, the arm's pair
    const double drag_axial = cq * (s0 * k0 + s1 * k1);  // N m along u
    const double h_axial = Ir * (s0 * W0 + s1 * W1);                // N m s along u
    const double h_axial_dot = Ir * (s0 * xdot[idx::kOmega + j0] + s1 * xdot[idx::kOmega + j1]);
    const double tx = thrust * ux, ty = thrust * uy, tz = thrust * uz;
    const Eigen::Vector3d& r = m.p_BA[i];
    f[0] += tx;
    f[1] += ty;
    f[2] += tz;
    lever[0] += r.y() * tz - r.z() * ty;
    lever[1] += r.z() * tx - r.x() * tz;
    lever[2] += r.x() * ty - r.y() * tx;
    drag[0] -= drag_axial * ux;
    drag[1] -= drag_axial * uy;
    drag[2] -= drag_axial * uz;
    // h_i = h_axial u;  h_i' = h_axial' u + h_axial u'
    rotor[0] -= h_axial_dot * ux + h_axial * udx;
    rotor[1] -= h_axial_dot * uy + h_axial * udy;
    rotor[2] -= h_axial_dot * uz + h_axial * udz;
    h[0] += h_axial * ux;
    h[1] += h_axial * uy;
    h[2] += h_axial * uz;
  }
  // tau_rotor = -sum_i (h_i' + w x h_i) = -sum_i h_i' - w x h
  const double wx = x[idx::kW], wy = x[idx::kW + 1], wz = x[idx::kW + 2];
  rotor[0] -= wy * h[2] - wz * h[1];
  rotor[1] -= wz * h[0] - wx * h[2];
  rotor[2] -= wx * h[1] - wy * h[0];
  BodyWrench wr;
  wr.f_B = Eigen::Vector3d(f[0], f[1], f[2]);
  wr.tau_lever_B = Eigen::Vector3d(lever[0], lever[1], lever[2]);
  wr.tau_drag_B = Eigen::Vector3d(drag[0], drag[1], drag[2]);
  wr.tau_rotor_B = Eigen::Vector3d(rotor[0], rotor[1], rotor[2]);
  return wr;
}

namespace {

// The right-hand side without contact (kContact false: the contact-free code, instruction for
// instruction) and with it (the contact force and moment added to the body wrench).
template <bool kContact>
inline void rhsImpl(const Model& m, const ActuatorCommand& cmd, const double* x, double* xdot, BodyWrench* wrench_out,
                    const GimbalTrig* trig, const ContactPatch* patch) {
  actuatorDerivatives(m, cmd, x, xdot);
  BodyWrench wr = bodyWrench(m, x, xdot, trig);
  if constexpr (kContact) {
    ContactSample c;
    contactSampleAt(m, patch, x, c);
    wr.f_contact_B = c.f_B;
    wr.tau_contact_B = c.tau_B;
    wr.f_B += c.f_B;
  }

  const Eigen::Map<const Eigen::Vector3d> v_W(x + idx::kV);
  const Eigen::Quaterniond q_WB(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
  if (m.drag_on) {
    aeroWrench(m, q_WB.normalized(), x + idx::kV, wr.f_aero_B, wr.tau_aero_B);
    wr.f_B += wr.f_aero_B;
  }
  const Eigen::Vector3d w_B = Eigen::Map<const Eigen::Vector3d>(x + idx::kW);

  Eigen::Map<Eigen::Vector3d>(xdot + idx::kP) = v_W;
  // The quaternion may drift slightly off unit length between ticks; rotate with the normalised one.
  Eigen::Map<Eigen::Vector3d>(xdot + idx::kV) = m.g_W + q_WB.normalized() * wr.f_B / m.mass;
  quaternionRate(x + idx::kQ, w_B, xdot + idx::kQ);
  const Eigen::Vector3d Jw = m.J_B * w_B;
  // Without contact the three torques' sum, as before contact existed (bitwise; tau_B() would
  // add tau_contact_B = 0 and turn a -0 into +0).
  Eigen::Vector3d tau_B = wr.tau_lever_B + wr.tau_drag_B + wr.tau_rotor_B;
  if constexpr (kContact) tau_B += wr.tau_contact_B;
  if (m.drag_on) tau_B += wr.tau_aero_B;
  Eigen::Map<Eigen::Vector3d>(xdot + idx::kW) = m.J_B_inv * (tau_B - w_B.cross(Jw));
  if (wrench_out) *wrench_out = wr;
}

}  // namespace

void rhs(const Model& m, const ActuatorCommand& cmd, const double* x, double* xdot, BodyWrench* wrench_out,
         const GimbalTrig* trig, const ContactPatch* patch) {
  if (contactActive(m, patch)) {
    rhsImpl<true>(m, cmd, x, xdot, wrench_out, trig, patch);
  } else {
    rhsImpl<false>(m, cmd, x, xdot, wrench_out, trig, patch);
  }
}

Eigen::Vector3d tipPositionW(const Model& m, const double* x) {
  const Eigen::Quaterniond q_WB(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
  return Eigen::Map<const Eigen::Vector3d>(x + idx::kP) + q_WB.normalized() * m.params.tool.contact.p_BT;
}

void contactSampleAt(const Model& m, const ContactPatch* patch, const double* x, ContactSample& out) {
  if (!contactActive(m, patch)) {
    out = ContactSample{};
    return;
  }
  const Eigen::Quaterniond q_WB(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
  contactSample(m.params.tool.contact, *patch, Eigen::Map<const Eigen::Vector3d>(x + idx::kP),
                Eigen::Map<const Eigen::Vector3d>(x + idx::kV), q_WB.normalized().toRotationMatrix(),
                Eigen::Map<const Eigen::Vector3d>(x + idx::kW), out);
}

void contactEventsAt(const Model& m, const ContactPatch& patch, const double* x, double* g) {
  const Eigen::Quaterniond q_WB(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
  contactEvents(m.params.tool.contact, patch, Eigen::Map<const Eigen::Vector3d>(x + idx::kP),
                Eigen::Map<const Eigen::Vector3d>(x + idx::kV), q_WB.normalized().toRotationMatrix(),
                Eigen::Map<const Eigen::Vector3d>(x + idx::kW), g);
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

Eigen::Vector3d rotorMomentum(const Model& m, const double* x) {
  const double Ir = m.params.rotor.inertia;
  Eigen::Vector3d h_B = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumArms; ++i) {
    const int j0 = 2 * i, j1 = 2 * i + 1;
    const double h_axial = Ir * (m.spin[j0] * x[idx::kOmega + j0] + m.spin[j1] * x[idx::kOmega + j1]);
    if (h_axial != 0.0) h_B += h_axial * thrustDirection(x[idx::kAlpha + i], x[idx::kBeta + i]);
  }
  return h_B;
}

void snapActuatorsToCommand(const Model& m, const ActuatorCommand& cmd, StateVector& x) {
  const Eigen::Vector3d h_before = rotorMomentum(m, x.data());
  setActuatorsToCommand(cmd, x);
  const Eigen::Vector3d dh = rotorMomentum(m, x.data()) - h_before;
  // Skipped when nothing changed (every arm's pair at equal speeds, as the allocator sets them):
  // the state is then bitwise the one the snap alone gives.
  if (dh.x() != 0.0 || dh.y() != 0.0 || dh.z() != 0.0) x.segment<3>(idx::kW) -= m.J_B_inv * dh;
}

void applyTick(const Model& m, const ActuatorCommand& cmd, StateVector& x, bool input_changed) {
  renormalizeQuaternion(x, input_changed);
  if (m.ideal_actuators) snapActuatorsToCommand(m, cmd, x);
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
