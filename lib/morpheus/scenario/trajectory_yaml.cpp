#include "morpheus/scenario/trajectory_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <memory>
#include <stdexcept>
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
    // Radians. No rotation needs an angle beyond 2 pi, and one there is most likely in degrees
    // ([0, -24, 180]): an error, not a silent turn.
    for (int i = 0; i < 3; ++i) {
      if (std::abs(rpy[i]) > 2.0 * M_PI) {
        const char* const names[] = {"roll", "pitch", "yaw"};
        failAt(en, r.childPath("rpy"), src,
               std::string(names[i]) + " = " + formatNumber(rpy[i]) +
                   " is beyond 2 pi: rpy is in radians, and this looks like degrees (" + formatNumber(rpy[i]) +
                   " deg = " + formatNumber(rpy[i] * M_PI / 180.0) + " rad); expected each |angle| <= 2 pi");
      }
    }
    return (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  return Eigen::Matrix3d::Identity();
}

namespace {

const char* const kTypes[] = {"setpoints", "poses", "constant_rate", "segments"};

const KeySpec& segKey(const std::string& name) { return keySpec(scenarioKeys(), "trajectory.segments." + name); }

std::string indexed(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// A direction: three finite numbers, not all zero (|v| > 1e-9), returned normalised.
Eigen::Vector3d readDirection(const YAML::Node& n, const std::string& path, const YamlSource& src) {
  const Eigen::Vector3d v = readVec3(n, path, src);
  if (!(v.norm() > 1e-9)) failAt(n, path, src, "expected a nonzero direction [x, y, z], got the zero vector");
  return v.normalized();
}

void readLegacy(MapReader& r, Scenario& s) {
  const YamlSource& src = r.source();
  YAML::Node pts = r.require("points");
  const std::string ppath = r.childPath("points");
  if (!pts.IsSequence() || pts.size() == 0) failAt(pts, ppath, src, "expected a non-empty sequence of {t, position, rpy|quaternion}");
  for (std::size_t i = 0; i < pts.size(); ++i) {
    MapReader pr(pts[i], indexed(ppath, i), src);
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
}

// What a segment needs from its predecessor: where it ends, and its attitude there.
struct SegmentStart {
  double t0 = 0.0;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();
};

// trajectory.start's rpy or quaternion when given (segment 0 is checked against it).
struct StartAttitude {
  bool given = false;
  YAML::Node node;
  std::string path;
};

void readWaypoints(MapReader& r, const SegmentStart& start, Segment& seg) {
  const YamlSource& src = r.source();
  YAML::Node pts = r.require("points");
  const std::string ppath = r.childPath("points");
  if (!pts.IsSequence() || pts.size() == 0) {
    failAt(pts, ppath, src, "expected a non-empty sequence of {t, position} (t relative to the segment's start)");
  }
  std::vector<double> times;
  std::vector<Eigen::Vector3d> points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    MapReader pr(pts[i], indexed(ppath, i), src);
    YAML::Node tn = pr.require("t");
    const double t = readNumber(tn, pr.childPath("t"), src);
    const double prev = times.empty() ? 0.0 : times.back();
    if (!(t > prev) || t > 1e9) {
      failAt(tn, pr.childPath("t"), src,
             "expected a waypoint time in (" + formatNumber(prev) + ", 1e9] s: times are relative to the segment's "
             "start (its first point, the previous segment's end, is at t = 0) and increase strictly");
    }
    times.push_back(t);
    points.push_back(readVec3(pr.require("position"), pr.childPath("position"), src));
    pr.finish();
  }
  seg.position.kind = PositionSegment::Kind::kWaypoints;
  seg.position.p0_W = start.p_W;
  seg.position.pieces = minimumSnapPieces(start.p_W, times, points);
  seg.duration = times.back();
  // The solve is exact for sane timing; piece durations many orders apart make it ill-conditioned.
  double scale = 1.0;
  for (const Eigen::Vector3d& p : points) scale = std::max(scale, p.norm());
  for (std::size_t i = 0; i < points.size(); ++i) {  // each piece's end (u = 1) at its waypoint
    const Eigen::Vector3d end = seg.position.pieces[i].c.colwise().sum().transpose();
    if ((end - points[i]).norm() > 1e-9 * scale) {
      failAt(pts, ppath, src, "the minimum-snap solve through these waypoints is ill-conditioned (times too uneven)");
    }
  }
}

void readHelix(MapReader& r, const SegmentStart& start, Segment& seg) {
  const YamlSource& src = r.source();
  Helix& h = seg.position.helix;
  const YAML::Node cn = r.require("centre");
  h.centre_W = readVec3(cn, r.childPath("centre"), src);
  if (YAML::Node a = r.get("axis")) h.axis_W = readDirection(a, r.childPath("axis"), src);
  h.radius = readInRange(r.require("radius"), r.childPath("radius"), src, segKey("radius"));
  r.ranged("pitch", h.pitch, segKey("pitch"));
  YAML::Node tn = r.require("turns");
  h.turns = readInRange(tn, r.childPath("turns"), src, segKey("turns"));
  if (h.turns == 0.0) failAt(tn, r.childPath("turns"), src, "expected a nonzero number of turns (the sign sets the sense)");
  r.ranged("start_angle", h.start_angle, segKey("start_angle"));
  helixBasis(h.axis_W, h.e1_W, h.e2_W);
  seg.position.kind = PositionSegment::Kind::kHelix;
  seg.position.p0_W = h.pointAt(h.start_angle);
  if ((seg.position.p0_W - start.p_W).norm() > 1e-6) {
    auto text = [](const Eigen::Vector3d& v) { return schema::vectorText(v.data(), 3); };
    failAt(cn, r.childPath("centre"), src,
           "the helix starts at " + text(seg.position.p0_W) + " m (centre + radius (cos a e1 + sin a e2), a = "
           "start_angle), but the previous segment ends at " + text(start.p_W) +
               " m; segments start where the previous one ended: add a waypoints segment to the helix's start");
  }
}

// A yaw about the locked axis: a number (constant, rad) or {from, to, t0, t1}.
void readYaw(const YAML::Node& n, const std::string& path, const YamlSource& src, double duration, YawProfile& y) {
  if (n.IsScalar()) {
    y.psi0 = y.psi1 = readInRange(n, path, src, segKey("attitude.yaw"));
    return;
  }
  MapReader r(n, path, src);
  y.psi0 = readInRange(r.require("from"), r.childPath("from"), src, segKey("attitude.yaw"));
  y.psi1 = readInRange(r.require("to"), r.childPath("to"), src, segKey("attitude.yaw"));
  y.t0 = 0.0;
  y.t1 = duration;
  r.ranged("t0", y.t0, segKey("attitude.t0"));
  r.ranged("t1", y.t1, segKey("attitude.t1"));
  if (!(y.t0 < y.t1) || y.t1 > duration) {
    failAt(n, path, src, "expected 0 <= t0 < t1 <= the segment's duration (" + formatNumber(duration) + " s)");
  }
  r.finish();
}

// The box of W a segment's path visits (a dense scan, as checkPointing's).
Eigen::AlignedBox3d pathBox(const Segment& seg) {
  const int n = static_cast<int>(std::clamp(seg.duration * 1000.0, 200.0, 20000.0));
  Eigen::AlignedBox3d box;
  for (int k = 0; k <= n; ++k) box.extend(samplePosition(seg, seg.duration * k / n).p);
  return box;
}

// `{type: mesh, object: NAME, reach: R}`: the smoothed normal field of world mesh NAME as placed
// (scaled per axis, then posed; a mirroring scale reverses the triangles' winding).
void readMeshSurface(MapReader& r, const WorldConfig& world, const Segment& seg, Surface& sf) {
  const YamlSource& src = r.source();
  const YAML::Node on = r.require("object");
  const std::string name = readString(on, r.childPath("object"), src);
  const MeshPlacement* m = nullptr;
  for (const MeshPlacement& c : world.meshes) {
    if (c.name == name) m = &c;
  }
  if (!m) {
    std::string names;
    for (const MeshPlacement& c : world.meshes) names += (names.empty() ? "" : ", ") + c.name;
    failAt(on, r.childPath("object"), src,
           "no world mesh named '" + name + "' (world.meshes: " + (names.empty() ? "none" : names) + ")");
  }
  const double reach = readInRange(r.require("reach"), r.childPath("reach"), src, segKey("radius"));
  std::vector<Eigen::Vector3d> v_W;
  v_W.reserve(m->mesh->vertices.size());
  for (const Eigen::Vector3d& v : m->mesh->vertices) {
    v_W.emplace_back(m->pose.position_W + m->pose.q_WO * m->scale.cwiseProduct(v));
  }
  std::vector<Eigen::Vector3i> tris = m->mesh->triangles;
  if (m->scale.prod() < 0.0) {
    for (Eigen::Vector3i& t : tris) std::swap(t[1], t[2]);
  }
  try {
    sf.field = std::make_shared<const SurfaceField>(v_W, tris, reach, pathBox(seg));
  } catch (const std::invalid_argument& e) {
    failAt(r.node(), r.path(), src, std::string("surface of mesh '") + name + "': " + e.what());
  }
}

void readSurface(const YAML::Node& n, const std::string& path, const YamlSource& src, const WorldConfig& world,
                 const Segment& seg, Surface& sf) {
  MapReader r(n, path, src);
  const std::string type =
      readChoice(r.require("type"), r.childPath("type"), src, {"plane", "sphere", "cylinder", "mesh"});
  sf.kind = type == "plane"    ? Surface::Kind::kPlane
            : type == "sphere" ? Surface::Kind::kSphere
            : type == "mesh"   ? Surface::Kind::kMesh
                               : Surface::Kind::kCylinder;
  if (sf.kind == Surface::Kind::kMesh) {
    readMeshSurface(r, world, seg, sf);
  } else if (sf.kind == Surface::Kind::kPlane) {
    sf.point_W = readVec3(r.require("point"), r.childPath("point"), src);
    sf.dir_W = readDirection(r.require("normal"), r.childPath("normal"), src);
  } else {
    sf.point_W = readVec3(r.require("centre"), r.childPath("centre"), src);
    sf.radius = readInRange(r.require("radius"), r.childPath("radius"), src, segKey("radius"));
    if (sf.kind == Surface::Kind::kCylinder) sf.dir_W = readDirection(r.require("axis"), r.childPath("axis"), src);
  }
  r.finish();
}

// axis_B, ref_B (orthogonalised against axis_B) and ref_W of a pointing attitude.
void readPointingAxes(MapReader& r, const Eigen::Vector3d& axis_default, const Eigen::Vector3d& ref_default,
                      AttitudeSegment& att) {
  const YamlSource& src = r.source();
  att.axis_B = axis_default.normalized();
  Eigen::Vector3d ref_B = ref_default;
  if (YAML::Node a = r.get("axis")) att.axis_B = readDirection(a, r.childPath("axis"), src);
  YAML::Node un = r.get("up_axis");
  if (un) ref_B = readDirection(un, r.childPath("up_axis"), src);
  if (YAML::Node w = r.get("up")) att.ref_W = readDirection(w, r.childPath("up"), src);
  const Eigen::Vector3d perp = ref_B - ref_B.dot(att.axis_B) * att.axis_B;
  if (!(perp.norm() > 1e-3)) {
    failAt(un ? un : r.node(), un ? r.childPath("up_axis") : r.path(), src,
           "up_axis is parallel to axis: expected a body axis at an angle to it (it is kept nearest to `up`)");
  }
  att.ref_B = perp.normalized();
}

}  // namespace

namespace {

constexpr double kMinTargetDistance = 0.05;  // m: look_at target this close to the path is an error
const double kMinUpAngle = 5.0 * M_PI / 180.0;  // rad: the locked direction this close to +-up is an error

std::string at(double t) { return " at t = " + formatNumber(t) + " s of the segment"; }

// A mesh's smoothed normal at a path point must be well defined: surface within reach carrying
// at least 1 % of the weight a plane through p would (pi R^2 / 4; a plane at distance d carries
// pi R^2 (1 - d^2/R^2)^4 / 4, so this admits a plane up to 0.83 R away), seen from its outward
// side, and with normals that agree (|N| >= weight / 2: a mean within 60 degrees).
void checkMeshNormal(const SurfaceField& f, const Eigen::Vector3d& p, const YAML::Node& geometry,
                     const std::string& gpath, const YamlSource& src, double tau) {
  const SurfaceField::Sample s = f.sample(p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const double R = f.reach();
  if (!(s.weight >= 0.01 * M_PI * R * R / 4.0)) {
    failAt(geometry, gpath, src,
           "too little of the mesh is within reach (" + formatNumber(R) + " m) of the desired position" + at(tau) +
               ": raise `reach` (it must exceed the path's distance from the surface by about a fifth)");
  }
  if (!(s.facing > 0.0)) {
    failAt(geometry, gpath, src,
           "the path is behind the mesh's surface within reach" + at(tau) +
               " (its triangles, counter-clockwise seen from outside, face away from the path)");
  }
  if (!(s.N.norm() >= 0.5 * s.weight)) {
    failAt(geometry, gpath, src,
           "the mesh's normals within reach disagree" + at(tau) + " (their weighted mean has length " +
               formatNumber(s.N.norm() / s.weight) + " of 1, less than 0.5): lower `reach`");
  }
}

// The pointing attitude must be defined along the whole segment (a dense scan of the path at load):
// the direction exists (target off the path, position outside the surface) and stays away from the
// reference line +-up, where the roll rule has its only singularity.
void checkPointing(const Segment& seg, MapReader& r, const YAML::Node& geometry, const std::string& gpath) {
  const AttitudeSegment& att = seg.attitude;
  const YamlSource& src = r.source();
  const int n = static_cast<int>(std::clamp(seg.duration * 1000.0, 200.0, 20000.0));
  const bool look = att.kind == AttitudeSegment::Kind::kLookAt;
  for (int k = 0; k <= n; ++k) {
    const double tau = seg.duration * k / n;
    const Eigen::Vector3d p = samplePosition(seg, tau).p;
    const Eigen::Vector3d u = pointingVector(att, p);
    const Surface& sf = att.surface;
    if (look && u.norm() < kMinTargetDistance) {
      failAt(geometry, gpath, src, "the look-at target is on the path (within " + formatNumber(kMinTargetDistance) +
                                       " m of the desired position" + at(tau) + "): the direction to it is undefined");
    }
    if (!look && sf.kind == Surface::Kind::kPlane && !(sf.dir_W.dot(p - sf.point_W) > 0.0)) {
      failAt(geometry, gpath, src, "the path is not on the outward side of the plane" + at(tau) + " (the tool must point into it)");
    }
    if (!look && sf.kind == Surface::Kind::kMesh) {
      checkMeshNormal(*sf.field, p, geometry, gpath, src, tau);
    } else if (!look && sf.kind != Surface::Kind::kPlane && !(u.norm() > sf.radius)) {
      failAt(geometry, gpath, src, std::string("the path is inside the ") + (sf.kind == Surface::Kind::kSphere ? "sphere" : "cylinder") +
                                       at(tau) + ": the inward normal is taken from outside the surface only");
    }
    if (u.normalized().cross(att.ref_W).norm() < std::sin(kMinUpAngle)) {
      failAt(r.node(), r.path(), src,
             "the locked axis's direction comes within 5 degrees of the line of `up` " +
                 schema::vectorText(att.ref_W.data(), 3) + at(tau) +
                 ", where the roll about it is undefined: give an `up` away from every direction on this segment");
    }
  }
}

Eigen::Vector3d toolAxis(const VehicleParams& v) {
  const Eigen::Vector3d d = v.tool.contact.p_BT - v.tool.rod_base_B;
  return d.norm() > 1e-9 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d(Eigen::Vector3d::UnitX());
}

void readPointingAttitude(MapReader& r, const Scenario& s, const std::string& type, Segment& seg) {
  const YamlSource& src = r.source();
  AttitudeSegment& att = seg.attitude;
  YAML::Node geometry;
  std::string gpath;
  if (type == "look_at") {
    att.kind = AttitudeSegment::Kind::kLookAt;
    geometry = r.require("target");
    gpath = r.childPath("target");
    att.target_W = readVec3(geometry, gpath, src);
    readPointingAxes(r, s.vehicle.camera.axis_B, s.vehicle.camera.up_B, att);
  } else {
    att.kind = AttitudeSegment::Kind::kSurfaceNormal;
    geometry = r.require("surface");
    gpath = r.childPath("surface");
    readSurface(geometry, gpath, src, s.world, seg, att.surface);
    readPointingAxes(r, toolAxis(s.vehicle), Eigen::Vector3d::UnitZ(), att);
  }
  if (YAML::Node y = r.get("yaw")) readYaw(y, r.childPath("yaw"), src, seg.duration, att.yaw);
  checkPointing(seg, r, geometry, gpath);
}

enum AttitudeFlags { kToNext = 1, kFollows = 2 };

// The segment's attitude (hold when absent). Flags: kToNext for an interpolate without a target
// attitude (it ends at the next segment's start attitude, resolved by the caller); kFollows when
// the attitude starts from the previous end (hold, interpolate).
int readSegmentAttitude(MapReader& sr, const Scenario& s, const SegmentStart& start, Segment& seg) {
  const YamlSource& src = sr.source();
  AttitudeSegment& att = seg.attitude;
  att.kind = AttitudeSegment::Kind::kFixed;
  att.R0_WD = start.R_WD;
  YAML::Node n = sr.get("attitude");
  if (!n) return kFollows;
  MapReader r(n, sr.childPath("attitude"), src);
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src,
                                      {"hold", "fixed", "interpolate", "look_at", "surface_normal"});
  bool to_next = false;
  if (type == "look_at" || type == "surface_normal") {
    readPointingAttitude(r, s, type, seg);
  } else if (YAML::Node y = r.get("yaw")) {
    failAt(y, r.childPath("yaw"), src, "a yaw applies to attitude types look_at and surface_normal only");
  }
  if (type == "fixed" || type == "interpolate") {
    const bool has_rotation = r.has("rpy") || r.has("quaternion");
    const Eigen::Matrix3d R1 = readAttitude(r);
    if (type == "fixed" && !has_rotation) failAt(n, r.path(), src, "attitude type fixed needs 'rpy' or 'quaternion'");
    att.R0_WD = type == "fixed" ? R1 : start.R_WD;
    if (type == "interpolate") {
      att.kind = AttitudeSegment::Kind::kInterpolate;
      to_next = !has_rotation;
      const Eigen::AngleAxisd aa(start.R_WD.transpose() * R1);
      att.phi_D = aa.angle() * aa.axis();
      att.t1 = seg.duration;
      r.ranged("t0", att.t0, segKey("attitude.t0"));
      r.ranged("t1", att.t1, segKey("attitude.t1"));
      if (!(att.t0 < att.t1) || att.t1 > seg.duration) {
        failAt(n, r.path(), src, "expected 0 <= t0 < t1 <= the segment's duration (" + formatNumber(seg.duration) + " s)");
      }
    }
  }
  r.finish();
  return (to_next ? kToNext : 0) | (type == "hold" || type == "interpolate" ? kFollows : 0);
}

}  // namespace

namespace {

// One segment: its position part, attitude and pressing. Returns readSegmentAttitude's flags.
int readSegment(const YAML::Node& n, const std::string& path, const YamlSource& src, const Scenario& s,
                 const SegmentStart& start, Segment& seg) {
  MapReader r(n, path, src);
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src, {"pause", "waypoints", "helix"});
  seg.t0 = start.t0;
  if (type == "waypoints") {
    if (YAML::Node d = r.get("duration")) {
      failAt(d, r.childPath("duration"), src, "a waypoints segment lasts until its last point's t: no 'duration'");
    }
    readWaypoints(r, start, seg);
  } else {
    seg.duration = readInRange(r.require("duration"), r.childPath("duration"), src, segKey("duration"));
    seg.position.p0_W = start.p_W;
    if (type == "helix") readHelix(r, start, seg);
  }
  const int flags = readSegmentAttitude(r, s, start, seg);
  if (YAML::Node p = r.get("press")) seg.press = readInRange(p, r.childPath("press"), src, segKey("press"));
  r.finish();
  return flags;
}

double rotationAngle(const Eigen::Matrix3d& R) { return Eigen::AngleAxisd(R).angle(); }

// The previous segment ends where this one starts: p by construction; R_WD and w_D checked here.
void checkJoin(const Segment& prev, const Segment& seg, const YAML::Node& n, const std::string& path,
               const YamlSource& src) {
  const PositionSample pe = samplePosition(prev, prev.duration), ps = samplePosition(seg, 0.0);
  const RotationJet re = sampleAttitude(prev, prev.duration, pe), rs = sampleAttitude(seg, 0.0, ps);
  Eigen::Vector3d we, dwe, ws, dws;
  angularRates(re, we, dwe);
  angularRates(rs, ws, dws);
  const double jump = rotationAngle(re.R.transpose() * rs.R);
  if (jump > 1e-6 || (re.R * we - rs.R * ws).norm() > 1e-6) {
    const Eigen::Quaterniond q(rs.R);
    const double qv[4] = {q.w(), q.x(), q.y(), q.z()};
    failAt(n, path, src,
           "the desired attitude jumps by " + formatNumber(jump * 180.0 / M_PI) +
               " degrees at the start of this segment (t = " + formatNumber(seg.t0) +
               " s): end the previous segment at this segment's start attitude, quaternion " +
               schema::vectorText(qv, 4) + ", e.g. with `attitude: {type: interpolate}` (no target: it ends at the "
               "next segment's start attitude)");
  }
}

// Finish a target-less interpolate: it ends at the next segment's start attitude, which must not
// itself follow from the previous end (hold, interpolate).
void resolveToNext(Segment& prev, const Segment& next, bool next_follows, const YAML::Node& n, const std::string& path,
                   const YamlSource& src) {
  if (next_follows) {
    failAt(n, path, src,
           "an interpolate without 'rpy' or 'quaternion' ends at the next segment's start attitude: the next "
           "segment's attitude must be fixed, look_at or surface_normal");
  }
  const RotationJet rs = sampleAttitude(next, 0.0, samplePosition(next, 0.0));
  const Eigen::AngleAxisd aa(prev.attitude.R0_WD.transpose() * rs.R);
  prev.attitude.phi_D = aa.angle() * aa.axis();
}

}  // namespace

namespace {

// Maximal runs of consecutive pressing segments, one force each, ramped in and out.
void buildPressRuns(Trajectory& tr, double ramp, const std::vector<YAML::Node>& nodes, const std::string& spath,
                    const YamlSource& src) {
  for (std::size_t i = 0; i < tr.segments.size(); ++i) {
    const Segment& seg = tr.segments[i];
    if (seg.press == 0.0) continue;
    const std::string path = indexed(spath, i) + ".press";
    if (!tr.press_runs.empty() && tr.press_runs.back().t1 == seg.t0 && i > 0 && tr.segments[i - 1].press > 0.0) {
      if (tr.press_runs.back().force != seg.press) {
        failAt(nodes[i]["press"], path, src, "consecutive pressing segments must press with the same force (" +
                                                 formatNumber(tr.press_runs.back().force) + " N before this one)");
      }
      tr.press_runs.back().t1 = seg.t0 + seg.duration;
    } else {
      tr.press_runs.push_back({seg.t0, seg.t0 + seg.duration, seg.press, ramp});
    }
  }
  for (const PressRun& run : tr.press_runs) {
    if (run.t1 - run.t0 < 2.0 * ramp) {
      std::size_t i = 0;
      while (tr.segments[i].t0 < run.t0) ++i;
      failAt(nodes[i]["press"], indexed(spath, i) + ".press", src,
             "a contact phase (consecutive pressing segments) lasts " + formatNumber(run.t1 - run.t0) +
                 " s, less than twice trajectory.press_ramp (" + formatNumber(ramp) + " s)");
    }
  }
}

void readStart(MapReader& r, SegmentStart& start, StartAttitude& given) {
  YAML::Node n = r.require("start");
  MapReader sr(n, r.childPath("start"), r.source());
  start.p_W = readVec3(sr.require("position"), sr.childPath("position"), r.source());
  for (const char* k : {"rpy", "quaternion"}) {
    if (sr.has(k)) {
      given.given = true;
      given.node.reset(sr.get(k));  // reset: rebinds the handle, never writes into the tree
      given.path = sr.childPath(k);
    }
  }
  start.R_WD = readAttitude(sr);
  sr.finish();
}

// A first segment with an attitude of its own (fixed, look_at, surface_normal) starts at that
// attitude; a start attitude given beside it must be the same, or it would be silently ignored.
void checkStartJoin(const SegmentStart& start, const StartAttitude& given, const Segment& seg0, const YamlSource& src) {
  if (!given.given) return;
  const RotationJet rs = sampleAttitude(seg0, 0.0, samplePosition(seg0, 0.0));
  const double jump = Eigen::AngleAxisd(start.R_WD.transpose() * rs.R).angle();
  if (jump <= 1e-6) return;
  const Eigen::Quaterniond q(rs.R);
  const double qv[4] = {q.w(), q.x(), q.y(), q.z()};
  failAt(given.node, given.path, src,
         "the start attitude differs by " + formatNumber(jump * 180.0 / M_PI) +
             " degrees from the first segment's own attitude at t = 0 (which the trajectory follows): give "
             "the first segment's attitude, quaternion " + schema::vectorText(qv, 4) +
             ", or leave the start's attitude out");
}

void readSegments(MapReader& r, Scenario& s) {
  const YamlSource& src = r.source();
  Trajectory& tr = s.trajectory;
  SegmentStart start;
  StartAttitude start_attitude;
  readStart(r, start, start_attitude);
  tr.tool_axis_B = toolAxis(s.vehicle);
  if (YAML::Node a = r.get("tool_axis")) tr.tool_axis_B = readDirection(a, r.childPath("tool_axis"), src);
  double ramp = 0.5;
  r.ranged("press_ramp", ramp, keySpec(scenarioKeys(), "trajectory.press_ramp"));
  YAML::Node segs = r.require("segments");
  const std::string spath = r.childPath("segments");
  if (!segs.IsSequence() || segs.size() == 0) failAt(segs, spath, src, "expected a non-empty sequence of segments");
  std::vector<YAML::Node> nodes;
  int prev_flags = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    nodes.push_back(segs[i]);
    Segment seg;
    const int flags = readSegment(segs[i], indexed(spath, i), src, s, start, seg);
    if (i == 0 && !(flags & kFollows)) checkStartJoin(start, start_attitude, seg, src);
    if (prev_flags & kToNext) {
      resolveToNext(tr.segments.back(), seg, flags & kFollows, segs[i - 1]["attitude"],
                    indexed(spath, i - 1) + ".attitude", src);
    }
    if (i > 0) {
      const bool has = static_cast<bool>(segs[i]["attitude"]);
      checkJoin(tr.segments.back(), seg, has ? segs[i]["attitude"] : segs[i],
                indexed(spath, i) + (has ? ".attitude" : ""), src);
    }
    tr.segments.push_back(seg);
    prev_flags = flags;
    const Segment& last = tr.segments.back();
    const PositionSample pe = samplePosition(last, last.duration);
    start = {last.t0 + last.duration, pe.p, sampleAttitude(last, last.duration, pe).R};
  }
  if (prev_flags & kToNext) {
    failAt(segs[segs.size() - 1]["attitude"], indexed(spath, segs.size() - 1) + ".attitude", src,
           "an interpolate without 'rpy' or 'quaternion' ends at the next segment's start attitude, but this is the "
           "last segment");
  }
  buildPressRuns(tr, ramp, nodes, spath, src);
  if (!tr.press_runs.empty() && !s.vehicle.tool.contact.enabled) {
    std::size_t i = 0;
    while (tr.segments[i].press == 0.0) ++i;
    failAt(nodes[i]["press"], indexed(spath, i) + ".press", src,
           "`press` pushes with the vehicle's tool, which is disabled: enable it (vehicle `tool: {enabled: true}`) "
           "or remove the press");
  }
}

}  // namespace

void readTrajectory(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("trajectory");
  const YamlSource& src = top.source();
  if (s.mode != Scenario::ControlMode::kGeometric) {
    if (n) failAt(n, "trajectory", src, "a trajectory needs controller.type: geometric");
    return;
  }
  if (!n) failAt(top.node(), "", src, "missing required key 'trajectory' (controller.type: geometric)");
  MapReader r(n, "trajectory", src);
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src,
                                      std::vector<std::string>(std::begin(kTypes), std::end(kTypes)));
  s.trajectory.type = type == "setpoints"       ? Trajectory::Type::kSetpoints
                      : type == "poses"         ? Trajectory::Type::kPoses
                      : type == "constant_rate" ? Trajectory::Type::kConstantRate
                                                : Trajectory::Type::kSegments;
  if (s.trajectory.type == Trajectory::Type::kSegments) {
    readSegments(r, s);
  } else {
    readLegacy(r, s);
  }
  r.finish();
}

std::vector<KeySpec> trajectoryKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const double inf = INFINITY;
  const std::string seg = "trajectory.segments.";
  const std::string att = seg + "attitude.";
  std::vector<KeySpec> keys = {
      plain(K::kChoice, "trajectory.type", "`setpoints`, `poses`, `constant_rate` or `segments`", "required (geometric)",
            "`setpoints`: each pose held from its `t` (steps); `poses`: rest-to-rest quintic between consecutive "
            "poses (translation, and rotation about the fixed axis of R_0^T R_1), analytic v, a, w, w'; "
            "`constant_rate`: one pose rotating at `rate`; `segments`: a list of position segments with attitudes "
            "and pressing (the rows `trajectory.segments.*`; Trajectories, below)"),
      plain(K::kList, "trajectory.points", "list", "required (setpoints, poses, constant_rate)",
            "`{t, position: [3] m (W), rpy: [3] rad or quaternion: [w, x, y, z]}` (R_WD); `t` >= 0 s, strictly "
            "increasing. Before the first `t` and after the last the pose is held"),
      vector("trajectory.rate", "[3] numbers", -inf, inf, "rad/s", "", "constant_rate only, in the desired frame"),
      plain(K::kMap, "trajectory.start", "`{position: [3] m, rpy or quaternion}`", "required (segments)",
            "segments: the pose at t = 0, where the first segment starts (R_WD identity without rpy/quaternion). A "
            "first segment with its own attitude (fixed, look_at, surface_normal) starts at that: a start attitude "
            "given beside it must equal it (checked)"),
      vector("trajectory.tool_axis", "[3] numbers", -inf, inf, "", "the vehicle's tool direction",
             "segments: the body axis (B, normalised; not zero) along which `press` pushes; default "
             "p_BT - rod_base_B of the vehicle's tool"),
      openBelow(number("trajectory.press_ramp", 0.0, 1e3, "s", 0.5,
                       "segments: the force of a contact phase ramps in over its first and out over its last "
                       "press_ramp seconds (septic)")),
      plain(K::kList, "trajectory.segments", "list of maps", "required (segments)",
            "each segment starts where the previous ended (its position, attitude and time; times inside a "
            "segment are relative to its start) and starts and ends at rest (v = a = jerk = 0)"),
      plain(K::kChoice, seg + "type", "`pause`, `waypoints` or `helix`", "required",
            "`pause`: hold the position for `duration`; `waypoints`: minimum-snap path through `points` (degree-7 "
            "pieces, continuous to the 6th derivative at interior points); `helix`: `centre`, `axis`, `radius`, "
            "`pitch`, `turns`, `start_angle` over `duration`, angle and rise by a septic time scaling"),
      openBelow(number(seg + "duration", 0.0, 1e9, "s", 0.0, "pause and helix: the segment's length")),
      plain(K::kList, seg + "points", "list of `{t, position}`", "required (waypoints)",
            "waypoints: `t` in (0, 1e9] s relative to the segment's start, strictly increasing; `position` [3] m "
            "(W). The segment lasts until the last `t`. Piece durations about 1000 times apart make the solve "
            "ill-conditioned (an error)"),
      vector(seg + "centre", "[3] numbers", -inf, inf, "m", "required (helix)", "helix: the centre of its base circle (W)"),
      vector(seg + "axis", "[3] numbers", -inf, inf, "", "[0, 0, 1]",
             "helix: the axis (W, normalised, not zero); the angle is measured from e1 (x_W projected normal to the "
             "axis, y_W if the axis is within 45 degrees of x_W) towards e2 = axis x e1"),
      openBelow(number(seg + "radius", 0.0, 1e6, "m", 1.0, "helix radius (required); also a surface's radius and a mesh surface's reach")),
      number(seg + "pitch", -1e6, 1e6, "m", 0.0, "helix: rise along the axis per turn"),
      number(seg + "turns", -1e6, 1e6, "", 1.0, "helix: turns (required, not 0; > 0 counter-clockwise about the axis)"),
      number(seg + "start_angle", -inf, inf, "rad", 0.0,
             "helix: the start angle; the helix must start where the previous segment ends (within 1e-6 m)"),
      openBelow(number(seg + "press", 0.0, 1e4, "N", 0.0,
                       "the desired normal force of a contact phase: feed-forward f_ff_W = F(t) R_WD tool_axis "
                       "(docs/control.md, Pressing); consecutive pressing segments form one phase, one force. Needs "
                       "the vehicle's tool (`tool.enabled`; an error without it)")),
      plain(K::kChoice, att + "type", "`hold`, `fixed`, `interpolate`, `look_at` or `surface_normal`", "hold",
            "`hold`: the previous end attitude; `fixed`: `rpy` or `quaternion`; `interpolate`: from the previous "
            "end to `rpy`/`quaternion` (or, without them, to the next segment's start attitude) about a fixed axis, "
            "septic over [t0, t1]; `look_at`: `axis` at `target`; `surface_normal`: `axis` along the inward normal "
            "of `surface`. The attitude must be continuous at segment joins (checked)"),
      vector(att + "rpy", "[3] numbers, or `quaternion: [w, x, y, z]`", -inf, inf, "rad", "",
             "fixed, interpolate: the attitude R_WD (as in `trajectory.points`)"),
      number(att + "t0", 0.0, 1e9, "s", 0.0, "interpolate, yaw: start of the rotation, relative to the segment"),
      number(att + "t1", 0.0, 1e9, "s", 0.0, "interpolate, yaw: its end (default: the segment's duration)"),
      vector(att + "target", "[3] numbers", -inf, inf, "m", "required (look_at)",
             "look_at: the world point; at least 0.05 m from the path everywhere"),
      plain(K::kMap, att + "surface", "map", "required (surface_normal)",
            "`{type: plane, point, normal}` (outward normal, path on its side), `{type: sphere, centre, radius}` "
            "or `{type: cylinder, centre, axis, radius}` (path outside); m, W; or `{type: mesh, object, reach}`: the "
            "smoothed normal of world mesh `object` (world.meshes name), the mean of its normals within `reach` m "
            "of the path, kernel-weighted (docs/world.md \"Mesh surfaces\")"),
      vector(att + "axis", "[3] numbers", -inf, inf, "", "camera axis / tool direction",
             "look_at, surface_normal: the locked body axis (B); default the vehicle's camera `axis` (look_at) or "
             "tool direction (surface_normal)"),
      vector(att + "up_axis", "[3] numbers", -inf, inf, "", "camera up / [0, 0, 1]",
             "the body axis (B, orthogonalised against `axis`) kept as close as possible to `up`; default the "
             "camera's `up` (look_at) or z_B (surface_normal)"),
      vector(att + "up", "[3] numbers", -inf, inf, "", "[0, 0, 1]",
             "the world reference direction (W); the locked direction must stay more than 5 degrees from +-up "
             "(checked along the segment)"),
      number(att + "yaw", -inf, inf, "rad", 0.0,
             "look_at, surface_normal: rotation about the locked axis, a number or `{from, to, t0, t1}` (septic)"),
  };
  return keys;
}

}  // namespace morpheus
