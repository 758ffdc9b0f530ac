// Reference trajectories with analytic derivatives (p, v, a in W; R_WD, w_D, w_D' in D).
//
//   setpoints:     piecewise-constant poses (steps): zero derivatives.
//   poses:         rest-to-rest quintic between consecutive poses: p(s) = p0 + s(t) (p1 - p0),
//                  R(s) = R0 exp(s(t) theta [k]x) with theta k = log(R0^T R1), so that
//                  w_D = s' theta k and w_D' = s'' theta k (constant axis in D); s(t) the quintic
//                  10 u^3 - 15 u^4 + 6 u^5 of u = (t - t0) / (t1 - t0).
//   constant_rate: a fixed position and R_WD(t) = R0 exp(t [w]x), w_D = w constant, w_D' = 0.
// Before the first pose time and after the last one the pose is held.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "morpheus/control/controller.hpp"

namespace morpheus {

struct Pose {
  double t = 0.0;                                     // s
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();      // m
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();
};

struct Trajectory {
  enum class Type { kSetpoints, kPoses, kConstantRate };
  Type type = Type::kSetpoints;
  std::vector<Pose> poses;                          // setpoints / poses, t strictly increasing
  Eigen::Vector3d rate_D = Eigen::Vector3d::Zero();  // constant_rate, rad/s in D

  // Desired state at t. No allocation.
  DesiredState at(double t) const;
};

}  // namespace morpheus
