#include "morpheus/scenario/trajectory_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

namespace morpheus {

Eigen::Matrix3d readAttitude(MapReader& r) {
  YAML::Node qn = r.get("quaternion");
  YAML::Node en = r.get("rpy");
  const YamlSource& src = r.source();
  if (qn && en) failAt(r.node(), r.path(), src, "give either 'quaternion' or 'rpy', not both");
  if (qn) {
    const Eigen::Vector4d q = readVector(qn, r.childPath("quaternion"), src, 4);
    if (std::abs(q.norm() - 1.0) > 1e-6) {
      failAt(qn, r.childPath("quaternion"), src,
             "expected a unit quaternion [w, x, y, z] (norm within 1e-6 of 1), got norm " + formatNumber(q.norm()));
    }
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  }
  if (en) {
    const Eigen::Vector3d rpy = readVec3(en, r.childPath("rpy"), src);
    return (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  return Eigen::Matrix3d::Identity();
}

void readTrajectory(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("trajectory");
  const YamlSource& src = top.source();
  if (s.mode != Scenario::ControlMode::kGeometric) {
    if (n) failAt(n, "trajectory", src, "a trajectory needs controller.type: geometric");
    return;
  }
  if (!n) failAt(top.node(), "", src, "missing required key 'trajectory' (controller.type: geometric)");
  MapReader r(n, "trajectory", src);
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src, {"setpoints", "poses", "constant_rate"});
  s.trajectory.type = type == "setpoints" ? Trajectory::Type::kSetpoints
                      : type == "poses"   ? Trajectory::Type::kPoses
                                          : Trajectory::Type::kConstantRate;
  YAML::Node pts = r.require("points");
  const std::string ppath = r.childPath("points");
  if (!pts.IsSequence() || pts.size() == 0) failAt(pts, ppath, src, "expected a non-empty sequence of {t, position, rpy|quaternion}");
  for (std::size_t i = 0; i < pts.size(); ++i) {
    MapReader pr(pts[i], ppath + "[" + std::to_string(i) + "]", src);
    Pose p;
    p.t = readNonNegative(pr.require("t"), pr.childPath("t"), src);
    if (i > 0 && !(p.t > s.trajectory.poses.back().t)) {
      failAt(pts[i]["t"], pr.childPath("t"), src, "times must increase strictly from point to point");
    }
    p.p_W = readVec3(pr.require("position"), pr.childPath("position"), src);
    p.R_WD = readAttitude(pr);
    pr.finish();
    s.trajectory.poses.push_back(p);
  }
  if (s.trajectory.type == Trajectory::Type::kConstantRate) {
    s.trajectory.rate_D = readVec3(r.require("rate"), r.childPath("rate"), src);
    if (pts.size() != 1) failAt(pts, ppath, src, "constant_rate takes exactly one point (the start pose)");
  } else {
    r.allow("rate");
    if (r.get("rate")) failAt(r.get("rate"), r.childPath("rate"), src, "'rate' applies to type: constant_rate only");
  }
  r.finish();
}

std::vector<KeySpec> trajectoryKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const double inf = INFINITY;
  return {
      plain(K::kChoice, "trajectory.type", "`setpoints`, `poses` or `constant_rate`", "required (geometric)",
            "`setpoints`: each pose held from its `t` (steps); `poses`: rest-to-rest quintic between consecutive "
            "poses (translation, and rotation about the fixed axis of R_0^T R_1), analytic v, a, w, w'; "
            "`constant_rate`: one pose rotating at `rate`"),
      plain(K::kList, "trajectory.points", "list", "required (geometric)",
            "`{t, position: [3] m (W), rpy: [3] rad or quaternion: [w, x, y, z]}` (R_WD); `t` >= 0 s, strictly "
            "increasing. Before the first `t` and after the last the pose is held"),
      vector("trajectory.rate", "[3] numbers", -inf, inf, "rad/s", "", "constant_rate only, in the desired frame"),
  };
}

}  // namespace morpheus
