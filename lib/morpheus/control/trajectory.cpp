#include "morpheus/control/trajectory.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace morpheus {

namespace {

// exp([v]x) for a rotation vector v.
Eigen::Matrix3d expSO3(const Eigen::Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, v / a).toRotationMatrix();
}

// log(R) as a rotation vector.
Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// ---- second-order jets: a quantity with its first two time derivatives (the chain rule) ----
struct SJet {
  double v = 0.0, d = 0.0, dd = 0.0;
};
struct VJet {
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), d = Eigen::Vector3d::Zero(), dd = Eigen::Vector3d::Zero();
};

SJet dot(const VJet& a, const VJet& b) {
  return {a.v.dot(b.v), a.d.dot(b.v) + a.v.dot(b.d), a.dd.dot(b.v) + 2.0 * a.d.dot(b.d) + a.v.dot(b.dd)};
}
VJet cross(const VJet& a, const VJet& b) {
  return {a.v.cross(b.v), a.d.cross(b.v) + a.v.cross(b.d),
          a.dd.cross(b.v) + 2.0 * a.d.cross(b.d) + a.v.cross(b.dd)};
}
VJet scale(const SJet& s, const VJet& x) {
  return {s.v * x.v, s.d * x.v + s.v * x.d, s.dd * x.v + 2.0 * s.d * x.d + s.v * x.dd};
}
VJet minus(const VJet& a, const VJet& b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
// x / |x|: f = (x.x)^(-1/2), f' = -f^3 q'/2, f'' = 3 f^5 q'^2 / 4 - f^3 q'' / 2.
VJet normalized(const VJet& x) {
  const SJet q = dot(x, x);
  const double f = 1.0 / std::sqrt(q.v);
  const double f3 = f * f * f;
  return scale({f, -0.5 * f3 * q.d, 0.75 * f3 * f * f * q.d * q.d - 0.5 * f3 * q.dd}, x);
}

// R1 R2 with derivatives (product rule).
RotationJet product(const RotationJet& a, const RotationJet& b) {
  RotationJet r;
  r.R = a.R * b.R;
  r.dR = a.dR * b.R + a.R * b.dR;
  r.ddR = a.ddR * b.R + 2.0 * a.dR * b.dR + a.R * b.ddR;
  return r;
}

// R0 exp(s [phi]x) for a scalar s(t) with derivatives: R' = R s' K, R'' = R (s'^2 K^2 + s'' K).
RotationJet rotationAbout(const Eigen::Matrix3d& R0, const Eigen::Vector3d& phi, const SJet& s) {
  RotationJet r;
  const Eigen::Matrix3d K = skew(phi);
  r.R = R0 * expSO3(s.v * phi);
  r.dR = r.R * (s.d * K);
  r.ddR = r.R * (s.d * s.d * K * K + s.dd * K);
  return r;
}

// The septic scaled to [t0, t1] (value, first and second time derivative).
SJet septicOver(double tau, double t0, double t1) {
  if (!(t1 > t0)) return {tau >= t0 ? 1.0 : 0.0, 0.0, 0.0};
  const double T = t1 - t0;
  double s[4];
  septic((tau - t0) / T, s);
  return {s[0], s[1] / T, s[2] / (T * T)};
}

// The frame locking axis_B on the unit direction jet d with ref_B as close as possible to ref_W:
// E = [d, b, d x b] with b the unit projection of ref_W normal to d; R = E C^T, C = [a, r, a x r].
RotationJet pointingFrame(const AttitudeSegment& att, const VJet& dir) {
  const VJet d = normalized(dir);
  VJet ref;
  ref.v = att.ref_W;
  const VJet b = normalized(minus(ref, scale(dot(ref, d), d)));
  const VJet c = cross(d, b);
  Eigen::Matrix3d Ct;
  Ct.row(0) = att.axis_B.transpose();
  Ct.row(1) = att.ref_B.transpose();
  Ct.row(2) = att.axis_B.cross(att.ref_B).transpose();
  RotationJet r;
  r.R << d.v, b.v, c.v;
  r.dR << d.d, b.d, c.d;
  r.ddR << d.dd, b.dd, c.dd;
  r.R = r.R * Ct;
  r.dR = r.dR * Ct;
  r.ddR = r.ddR * Ct;
  return r;
}

// The direction jet a pointing attitude locks on (pointingVector with derivatives).
VJet pointingJet(const AttitudeSegment& att, const PositionSample& ps) {
  VJet u;
  if (att.kind == AttitudeSegment::Kind::kLookAt) {
    u = {att.target_W - ps.p, -ps.v, -ps.a};
  } else if (att.surface.kind == Surface::Kind::kPlane) {
    u.v = -att.surface.dir_W;
  } else if (att.surface.kind == Surface::Kind::kSphere) {
    u = {att.surface.point_W - ps.p, -ps.v, -ps.a};
  } else if (att.surface.kind == Surface::Kind::kMesh) {
    const SurfaceField::Sample s = att.surface.field->sample(ps.p, ps.v, ps.a);
    u = {-s.N, -s.dN, -s.ddN};
  } else {
    const Eigen::Vector3d& k = att.surface.dir_W;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - k * k.transpose();  // normal to the axis
    u = {P * (att.surface.point_W - ps.p), -P * ps.v, -P * ps.a};
  }
  return u;
}

PositionSample sampleWaypoints(const PositionSegment& pos, double tau) {
  const auto& pieces = pos.pieces;
  auto it = std::upper_bound(pieces.begin(), pieces.end(), tau, [](double t, const PolyPiece& p) { return t < p.t0; });
  const PolyPiece& pc = it == pieces.begin() ? pieces.front() : *(it - 1);
  const double u = std::clamp((tau - pc.t0) / pc.T, 0.0, 1.0);
  // Horner for the value and the first three u-derivatives.
  Eigen::Vector3d d[4] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                          Eigen::Vector3d::Zero()};
  for (int k = 7; k >= 0; --k) {
    const Eigen::Vector3d ck = pc.c.row(k).transpose();
    d[3] = d[3] * u + d[2];
    d[2] = d[2] * u + d[1];
    d[1] = d[1] * u + d[0];
    d[0] = d[0] * u + ck;
  }
  // d[m] is the m-th u-derivative divided by m! (Horner on the Taylor coefficients).
  PositionSample ps;
  ps.p = d[0];
  ps.v = d[1] / pc.T;
  ps.a = 2.0 * d[2] / (pc.T * pc.T);
  ps.j = 6.0 * d[3] / (pc.T * pc.T * pc.T);
  return ps;
}

PositionSample sampleHelix(const Helix& h, double tau, double T) {
  double s[4];
  septic(tau / T, s);
  const double Phi = 2.0 * M_PI * h.turns;  // total angle
  const double H = h.pitch * h.turns;       // total rise along the axis
  const double phi = h.start_angle + Phi * s[0];
  const double w = Phi * s[1] / T, dw = Phi * s[2] / (T * T), ddw = Phi * s[3] / (T * T * T);
  const Eigen::Vector3d A = std::cos(phi) * h.e1_W + std::sin(phi) * h.e2_W;   // radial
  const Eigen::Vector3d B = -std::sin(phi) * h.e1_W + std::cos(phi) * h.e2_W;  // tangential, A' = phi' B
  PositionSample ps;
  ps.p = h.centre_W + h.radius * A + H * s[0] * h.axis_W;
  ps.v = h.radius * w * B + H * s[1] / T * h.axis_W;
  ps.a = h.radius * (dw * B - w * w * A) + H * s[2] / (T * T) * h.axis_W;
  ps.j = h.radius * ((ddw - w * w * w) * B - 3.0 * w * dw * A) + H * s[3] / (T * T * T) * h.axis_W;
  return ps;
}

DesiredState legacyAt(const Trajectory& tr, double t);

}  // namespace

void septic(double u, double out[4]) {
  if (u <= 0.0 || u >= 1.0) {
    out[0] = u <= 0.0 ? 0.0 : 1.0;
    out[1] = out[2] = out[3] = 0.0;
    return;
  }
  const double u2 = u * u, u3 = u2 * u;
  out[0] = u3 * u * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)));
  out[1] = u3 * (140.0 + u * (-420.0 + u * (420.0 - 140.0 * u)));
  out[2] = u2 * (420.0 + u * (-1680.0 + u * (2100.0 - 840.0 * u)));
  out[3] = u * (840.0 + u * (-5040.0 + u * (8400.0 - 4200.0 * u)));
}

Eigen::Vector3d Helix::pointAt(double phi) const {
  return centre_W + radius * (std::cos(phi) * e1_W + std::sin(phi) * e2_W) +
         pitch * (phi - start_angle) / (2.0 * M_PI) * axis_W;
}

void helixBasis(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
  const Eigen::Vector3d ref = std::abs(axis.x()) > std::sqrt(0.5) ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
  e1 = (ref - ref.dot(axis) * axis).normalized();
  e2 = axis.cross(e1);
}

std::vector<PolyPiece> minimumSnapPieces(const Eigen::Vector3d& p0_W, const std::vector<double>& times,
                                         const std::vector<Eigen::Vector3d>& points_W) {
  const int n = static_cast<int>(times.size());
  if (n == 0 || points_W.size() != times.size()) throw std::invalid_argument("minimumSnapPieces: bad sizes");
  std::vector<double> T(n);
  for (int i = 0; i < n; ++i) T[i] = times[i] - (i ? times[i - 1] : 0.0);
  // D^m u^k at u = 0 and u = 1.
  auto at1 = [](int k, int m) {
    double f = 1.0;
    for (int i = 0; i < m; ++i) f *= (k - i);
    return k >= m ? f : 0.0;
  };
  auto at0 = [&](int k, int m) { return k == m ? at1(k, m) : 0.0; };
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(8 * n, 8 * n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(8 * n, 3);
  int row = 0;
  for (int i = 0; i < n; ++i) {  // positions at both ends of every piece
    A(row, 8 * i) = 1.0;
    b.row(row++) = (i ? points_W[i - 1] : p0_W).transpose();
    for (int k = 0; k < 8; ++k) A(row, 8 * i + k) = 1.0;
    b.row(row++) = points_W[i].transpose();
  }
  for (int m = 1; m <= 3; ++m) {  // rest at both ends
    for (int k = 0; k < 8; ++k) {
      A(row, k) = at0(k, m);
      A(row + 1, 8 * (n - 1) + k) = at1(k, m);
    }
    row += 2;
  }
  for (int i = 1; i < n; ++i) {  // derivatives 1..6 continuous at interior waypoints (time units)
    for (int m = 1; m <= 6; ++m, ++row) {
      // T_ref^m (p_{i-1}^(m)(1) / T_{i-1}^m - p_i^(m)(0) / T_i^m) = 0, T_ref the shorter piece:
      // both factors <= 1, the larger exactly 1 (balanced rows for uneven piece durations).
      const double Tref = std::min(T[i - 1], T[i]);
      const double left = std::pow(Tref / T[i - 1], m), right = std::pow(Tref / T[i], m);
      for (int k = 0; k < 8; ++k) {
        A(row, 8 * (i - 1) + k) = left * at1(k, m);
        A(row, 8 * i + k) = -right * at0(k, m);
      }
    }
  }
  const Eigen::MatrixXd c = A.fullPivLu().solve(b);
  std::vector<PolyPiece> pieces(n);
  for (int i = 0; i < n; ++i) {
    pieces[i].t0 = i ? times[i - 1] : 0.0;
    pieces[i].T = T[i];
    pieces[i].c = c.block<8, 3>(8 * i, 0);
  }
  return pieces;
}

PositionSample samplePosition(const Segment& seg, double tau) {
  tau = std::clamp(tau, 0.0, seg.duration);
  switch (seg.position.kind) {
    case PositionSegment::Kind::kWaypoints:
      return sampleWaypoints(seg.position, tau);
    case PositionSegment::Kind::kHelix:
      return sampleHelix(seg.position.helix, tau, seg.duration);
    case PositionSegment::Kind::kPause:
      break;
  }
  PositionSample ps;
  ps.p = seg.position.p0_W;
  return ps;
}

Eigen::Vector3d pointingVector(const AttitudeSegment& att, const Eigen::Vector3d& p_W) {
  PositionSample ps;
  ps.p = p_W;
  return pointingJet(att, ps).v;
}

RotationJet sampleAttitude(const Segment& seg, double tau, const PositionSample& ps) {
  const AttitudeSegment& att = seg.attitude;
  tau = std::clamp(tau, 0.0, seg.duration);
  switch (att.kind) {
    case AttitudeSegment::Kind::kFixed: {
      RotationJet r;
      r.R = att.R0_WD;
      return r;
    }
    case AttitudeSegment::Kind::kInterpolate:
      return rotationAbout(att.R0_WD, att.phi_D, septicOver(tau, att.t0, att.t1));
    case AttitudeSegment::Kind::kLookAt:
    case AttitudeSegment::Kind::kSurfaceNormal:
      break;
  }
  RotationJet frame = pointingFrame(att, pointingJet(att, ps));
  const YawProfile& y = att.yaw;
  if (y.psi0 == 0.0 && y.psi1 == 0.0) return frame;
  const SJet s = septicOver(tau, y.t0, y.t1);
  const double dpsi = y.psi1 - y.psi0;
  return product(frame, rotationAbout(Eigen::Matrix3d::Identity(), att.axis_B,
                                      {y.psi0 + dpsi * s.v, dpsi * s.d, dpsi * s.dd}));
}

void angularRates(const RotationJet& rj, Eigen::Vector3d& w_D, Eigen::Vector3d& dw_D) {
  const Eigen::Matrix3d W = rj.R.transpose() * rj.dR;                          // [w]x
  const Eigen::Matrix3d dW = rj.dR.transpose() * rj.dR + rj.R.transpose() * rj.ddR;  // [w']x
  w_D = 0.5 * vee(W - W.transpose());
  dw_D = 0.5 * vee(dW - dW.transpose());
}

double pressForce(const std::vector<PressRun>& runs, double t) {
  for (const PressRun& r : runs) {
    if (t <= r.t0 || t >= r.t1) continue;
    double in[4], out[4];
    septic((t - r.t0) / r.ramp, in);
    septic((r.t1 - t) / r.ramp, out);
    return r.force * std::min(in[0], out[0]);
  }
  return 0.0;
}

double Trajectory::endTime() const {
  return segments.empty() ? 0.0 : segments.back().t0 + segments.back().duration;
}

DesiredState Trajectory::at(double t) const {
  if (type != Type::kSegments) return legacyAt(*this, t);
  auto it = std::upper_bound(segments.begin(), segments.end(), t, [](double tt, const Segment& s) { return tt < s.t0; });
  const Segment& seg = it == segments.begin() ? segments.front() : *(it - 1);
  const double tau = t - seg.t0;
  const PositionSample ps = samplePosition(seg, tau);
  const RotationJet rj = sampleAttitude(seg, tau, ps);
  DesiredState d;
  d.p_W = ps.p;
  d.v_W = ps.v;
  d.a_W = ps.a;
  d.j_W = ps.j;
  d.R_WD = rj.R;
  angularRates(rj, d.w_D, d.dw_D);
  const double f = pressForce(press_runs, t);
  if (f != 0.0) d.f_ff_W = f * (rj.R * tool_axis_B);
  return d;
}

namespace {

DesiredState legacyAt(const Trajectory& tr, double t) {
  const std::vector<Pose>& poses = tr.poses;
  DesiredState d;
  if (tr.type == Trajectory::Type::kConstantRate) {
    const Pose& p0 = poses.front();
    const double tau = t - p0.t;
    d.p_W = p0.p_W;
    d.R_WD = p0.R_WD * expSO3(tr.rate_D * tau);
    d.w_D = tr.rate_D;
    return d;
  }
  auto it = std::upper_bound(poses.begin(), poses.end(), t, [](double tt, const Pose& p) { return tt < p.t; });
  if (it == poses.begin()) {
    d.p_W = poses.front().p_W;
    d.R_WD = poses.front().R_WD;
    return d;
  }
  const Pose& a = *(it - 1);
  if (tr.type == Trajectory::Type::kSetpoints || it == poses.end()) {
    d.p_W = a.p_W;
    d.R_WD = a.R_WD;
    return d;
  }
  const Pose& b = *it;
  const double T = b.t - a.t;
  const double u = (t - a.t) / T;
  const double s = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  const double ds = u * u * (30.0 + u * (-60.0 + 30.0 * u)) / T;
  const double dds = u * (60.0 + u * (-180.0 + 120.0 * u)) / (T * T);
  const double ddds = (60.0 + u * (-360.0 + 360.0 * u)) / (T * T * T);
  const Eigen::Vector3d dp = b.p_W - a.p_W;
  d.p_W = a.p_W + s * dp;
  d.v_W = ds * dp;
  d.a_W = dds * dp;
  d.j_W = ddds * dp;
  const Eigen::Vector3d phi = logSO3(a.R_WD.transpose() * b.R_WD);
  d.R_WD = a.R_WD * expSO3(s * phi);
  d.w_D = ds * phi;
  d.dw_D = dds * phi;
  return d;
}

}  // namespace

}  // namespace morpheus
