#include "morpheus/control/trajectory.hpp"

#include <algorithm>
#include <cmath>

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

}  // namespace

DesiredState Trajectory::at(double t) const {
  DesiredState d;
  if (type == Type::kConstantRate) {
    const Pose& p0 = poses.front();
    const double tau = t - p0.t;
    d.p_W = p0.p_W;
    d.R_WD = p0.R_WD * expSO3(rate_D * tau);
    d.w_D = rate_D;
    return d;
  }
  auto it = std::upper_bound(poses.begin(), poses.end(), t, [](double tt, const Pose& p) { return tt < p.t; });
  if (it == poses.begin()) {
    d.p_W = poses.front().p_W;
    d.R_WD = poses.front().R_WD;
    return d;
  }
  const Pose& a = *(it - 1);
  if (type == Type::kSetpoints || it == poses.end()) {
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
  const Eigen::Vector3d dp = b.p_W - a.p_W;
  d.p_W = a.p_W + s * dp;
  d.v_W = ds * dp;
  d.a_W = dds * dp;
  const Eigen::Vector3d phi = logSO3(a.R_WD.transpose() * b.R_WD);
  d.R_WD = a.R_WD * expSO3(s * phi);
  d.w_D = ds * phi;
  d.dw_D = dds * phi;
  return d;
}

}  // namespace morpheus
