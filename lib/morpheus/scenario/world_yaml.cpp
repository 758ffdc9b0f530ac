#include "morpheus/scenario/world_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>

#include "morpheus/scenario/trajectory_yaml.hpp"
#include "morpheus/world/mesh.hpp"

namespace morpheus {

namespace fs = std::filesystem;

namespace {

Placement readPlacement(MapReader& r) {
  Placement p;
  r.ranged("position", p.position_W, scenarioKey("world.meshes.position"));
  p.q_WO = Eigen::Quaterniond(readAttitude(r));  // quaternion or rpy, as the trajectory's poses
  return p;
}

// A name unique among the world's objects (meshes and primitives share one namespace).
std::string readObjectName(MapReader& r, const std::string& fallback, const std::vector<std::string>& taken) {
  std::string name = fallback;
  YAML::Node n = r.get("name");
  if (n) name = readString(n, r.childPath("name"), r.source());
  if (name.empty()) failAt(n, r.childPath("name"), r.source(), "expected a non-empty name");
  if (std::find(taken.begin(), taken.end(), name) != taken.end()) {
    failAt(n ? n : r.node(), n ? r.childPath("name") : r.path(), r.source(),
           "duplicate world object name '" + name + "'; give each mesh and primitive its own `name`");
  }
  return name;
}

std::vector<std::string> objectNames(const WorldConfig& w) {
  std::vector<std::string> names;
  for (const auto& m : w.meshes) names.push_back(m.name);
  for (const auto& p : w.primitives) names.push_back(p.name);
  return names;
}

void readMesh(MapReader& r, const fs::path& dir, WorldConfig& w) {
  const YamlSource& src = r.source();
  MeshPlacement m;
  const YAML::Node file = r.require("file");
  const std::string rel = readString(file, r.childPath("file"), src);
  m.file = (fs::path(rel).is_absolute() ? fs::path(rel) : dir / rel).lexically_normal().string();
  m.where = locate(file, r.childPath("file"), src);
  m.name = readObjectName(r, fs::path(rel).stem().string(), objectNames(w));
  m.pose = readPlacement(r);
  if (YAML::Node sn = r.get("scale")) {
    const KeySpec& spec = scenarioKey("world.meshes.scale");
    m.scale = sn.IsScalar() ? Eigen::Vector3d::Constant(readInRange(sn, r.childPath("scale"), src, spec))
                            : Eigen::Vector3d(readVectorInRange(sn, r.childPath("scale"), src, 3, spec));
  }
  r.finish();
  m.mesh = std::make_shared<const TriangleMesh>(loadMesh(m.file, m.where));
  w.meshes.push_back(std::move(m));
}

void readPrimitive(MapReader& r, WorldConfig& w, std::size_t index) {
  const YamlSource& src = r.source();
  Primitive p;
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src, {"plane", "box", "cylinder", "sphere"});
  p.kind = type == "plane" ? Primitive::Kind::kPlane
           : type == "box" ? Primitive::Kind::kBox
           : type == "cylinder" ? Primitive::Kind::kCylinder
                                : Primitive::Kind::kSphere;
  p.where = locate(r.node(), r.path(), src);
  p.name = readObjectName(r, type + std::to_string(index + 1), objectNames(w));
  p.pose = readPlacement(r);
  // The dimensions each type takes; the others are errors.
  const bool box = p.kind == Primitive::Kind::kBox, round = p.kind == Primitive::Kind::kCylinder ||
                                                           p.kind == Primitive::Kind::kSphere;
  const std::pair<const char*, bool> dims[] = {
      {"size", box}, {"radius", round}, {"length", p.kind == Primitive::Kind::kCylinder}};
  for (const auto& [dim, wanted] : dims) {
    if (!wanted) {
      if (YAML::Node x = r.get(dim)) failAt(x, r.childPath(dim), src, "a " + type + " has no '" + dim + "'");
      continue;
    }
    const YAML::Node x = r.require(dim);
    const KeySpec& spec = scenarioKey(std::string("world.primitives.") + dim);
    if (box) {
      p.size = readVectorInRange(x, r.childPath(dim), src, 3, spec);
    } else if (std::string(dim) == "radius") {
      p.radius = readInRange(x, r.childPath(dim), src, spec);
    } else {
      p.length = readInRange(x, r.childPath(dim), src, spec);
    }
  }
  r.finish();
  w.primitives.push_back(std::move(p));
}

// A list of maps, each read by `each`.
template <class F>
void readList(MapReader& r, const char* name, F each) {
  YAML::Node n = r.get(name);
  if (!n) return;
  const std::string path = r.childPath(name);
  if (!n.IsSequence()) failAt(n, path, r.source(), "expected a sequence of maps");
  for (std::size_t i = 0; i < n.size(); ++i) {
    MapReader er(n[i], path + "[" + std::to_string(i) + "]", r.source());
    each(er, i);
  }
}

// The area-weighted centroid of a mesh as placed (scaled per axis, then posed): a non-uniform
// scale changes the triangles' areas, so the centroid is taken after scaling.
Eigen::Vector3d placedCentroid(const MeshPlacement& m) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Eigen::Vector3i& t : m.mesh->triangles) {
    const Eigen::Vector3d a = m.scale.cwiseProduct(m.mesh->vertices[t[0]]);
    const Eigen::Vector3d b = m.scale.cwiseProduct(m.mesh->vertices[t[1]]);
    const Eigen::Vector3d c = m.scale.cwiseProduct(m.mesh->vertices[t[2]]);
    const double A = 0.5 * (b - a).cross(c - a).norm();
    sum += A * (a + b + c) / 3.0;
    area += A;
  }
  const Eigen::Vector3d local = area > 0.0 ? Eigen::Vector3d(sum / area) : Eigen::Vector3d::Zero();
  return m.pose.position_W + m.pose.q_WO * local;
}

}  // namespace

void readWorld(MapReader& top, const fs::path& dir, Scenario& s) {
  YAML::Node n = top.get("world");
  if (!n) return;
  MapReader r(n, "world", top.source());
  readList(r, "meshes", [&](MapReader& er, std::size_t) { readMesh(er, dir, s.world); });
  readList(r, "primitives", [&](MapReader& er, std::size_t i) { readPrimitive(er, s.world, i); });
  r.boolean("stop_on_collision", s.world.stop_on_collision);
  r.finish();
}

void readCamera(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("camera");
  const YamlSource& src = top.source();
  if (!n) {
    if (s.vehicle.camera.enabled) {
      failAt(top.node(), "camera", src, "the vehicle's camera is enabled: expected `camera: {target: ...}` in the scenario");
    }
    return;
  }
  if (!s.vehicle.camera.enabled) {
    failAt(n, "camera", src, "a camera target needs the vehicle's camera (vehicle `camera.enabled: true`)");
  }
  MapReader r(n, "camera", src);
  const YAML::Node t = r.require("target");
  const std::string path = r.childPath("target");
  CameraTarget& target = s.camera_target;
  if (t.IsSequence()) {
    target.kind = CameraTarget::Kind::kPoint;
    target.point_W = readVec3(t, path, src);
  } else if (t.IsMap()) {
    MapReader tr(t, path, src);
    const YAML::Node mesh = tr.get("mesh"), prim = tr.get("primitive");
    if (!mesh == !prim) failAt(t, path, src, "expected {mesh: NAME} or {primitive: NAME} (one of them)");
    const YAML::Node name_node = mesh ? mesh : prim;
    const std::string npath = tr.childPath(mesh ? "mesh" : "primitive");
    target.kind = mesh ? CameraTarget::Kind::kMesh : CameraTarget::Kind::kPrimitive;
    target.object = readString(name_node, npath, src);
    tr.finish();
    std::vector<std::string> names;
    if (mesh) {
      for (const auto& m : s.world.meshes) {
        names.push_back(m.name);
        if (m.name == target.object) target.point_W = placedCentroid(m);
      }
    } else {
      for (const auto& p : s.world.primitives) {
        names.push_back(p.name);
        if (p.name == target.object) target.point_W = p.pose.position_W;
      }
    }
    if (std::find(names.begin(), names.end(), target.object) == names.end()) {
      std::string list;
      for (const auto& x : names) list += (list.empty() ? "" : ", ") + x;
      failAt(name_node, npath, src, std::string("no ") + (mesh ? "mesh" : "primitive") + " named '" + target.object +
                                        "' in `world`" + (list.empty() ? "" : " (there: " + list + ")"));
    }
  } else {
    failAt(t, path, src, "expected a point [x, y, z] in W, {mesh: NAME} or {primitive: NAME}");
  }
  r.finish();
}


std::vector<KeySpec> worldKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const double inf = INFINITY;
  return {
      plain(K::kList, "world.meshes", "list of maps", "[]",
            "environment meshes (any format assimp reads; glTF 2.0 `.glb` in `meshes/`), loaded at scenario load: a "
            "missing, unreadable or empty file is bad input (exit 2)"),
      plain(K::kString, "world.meshes.file", "path", "required",
            "the mesh file; a relative path is relative to the scenario file's folder"),
      plain(K::kString, "world.meshes.name", "string", "the file's stem",
            "unique among the world's meshes and primitives (CSV `nearest_part`, summary, `camera.target`)"),
      vector("world.meshes.position", "[3] numbers", -inf, inf, "m", "[0, 0, 0]",
             "the object's origin in W (meshes and primitives)"),
      plain(K::kVector, "world.meshes.rpy", "[3] numbers, rad, or `quaternion: [w, x, y, z]`", "[0, 0, 0]",
            "the object's orientation R_WO = R_z(yaw) R_y(pitch) R_x(roll), or a unit quaternion (meshes and "
            "primitives)"),
      openBelow(vector("world.meshes.scale", "number or [3] numbers", 0.0, 1e6, "", "1",
                       "per-axis scale of the vertices in the mesh's own frame, applied before the pose")),
      plain(K::kList, "world.primitives", "list of maps", "[]",
            "analytic objects `{type, name, position, rpy or quaternion, size | radius, length}`, in their own frame "
            "O: `plane` the half-space z_O <= 0, `box` |x_O| <= size / 2, `cylinder` axis z_O, `sphere`"),
      plain(K::kChoice, "world.primitives.type", "`plane`, `box`, `cylinder` or `sphere`", "required", ""),
      plain(K::kString, "world.primitives.name", "string", "type and number (`box1`)", "unique, as for meshes"),
      openBelow(vector("world.primitives.size", "[3] numbers", 0.0, 1e6, "m", "required (box)", "full extents")),
      required(openBelow(number("world.primitives.radius", 0.0, 1e6, "m", 0.0, "cylinder and sphere"))),
      required(openBelow(number("world.primitives.length", 0.0, 1e6, "m", 0.0, "cylinder, along z_O"))),
      plain(K::kBool, "world.stop_on_collision", "bool", "true",
            "a collision (a vehicle part other than the tool tip touching the world, checked at every control tick and "
            "between ticks) ends the run with status `collision`, exit 1, outputs complete up to and including that "
            "tick's row"),
      plain(K::kVector, "camera.target", "[3] numbers, `{mesh: NAME}` or `{primitive: NAME}`",
            "required with the vehicle's camera",
            "the point the camera metrics refer to: a point in W (m), a mesh's area-weighted surface centroid (as "
            "placed), or a primitive's origin"),
  };
}

}  // namespace morpheus
