// replay.json (docs/export.md "Manifest") and the export's files.
#include <Eigen/Geometry>
#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "morpheus/export/export.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/scenario/export_yaml.hpp"

namespace morpheus {

namespace {

using json = nlohmann::json;

json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Mesh files as absolute paths (the run directory may be anywhere; the GLB embeds the geometry).
std::string absolute(const std::string& file) { return std::filesystem::absolute(file).lexically_normal().string(); }

bool hasColumn(const ExportRunInfo& info, const std::string& c) {
  return std::find(info.csv_columns.begin(), info.csv_columns.end(), c) != info.csv_columns.end();
}

std::string partFile(const Scenario& s, int part) { return absolute(exportPartFile(s.output, part)); }

json environment(const Scenario& s) {
  json env = json::array();
  for (const auto& m : s.world.meshes) {
    const Eigen::Quaterniond q = m.pose.q_WO.normalized();
    env.push_back({{"node", environmentNode(m.name)}, {"object", m.name}, {"mesh_file", absolute(m.file)},
                   {"position_W", vec3(m.pose.position_W)}, {"quaternion_WM", {q.w(), q.x(), q.y(), q.z()}},
                   {"scale", vec3(m.scale)}});
  }
  const char* kinds[] = {"plane", "box", "cylinder", "sphere"};
  for (const auto& p : s.world.primitives) {
    const Eigen::Quaterniond q = p.pose.q_WO.normalized();
    json e = {{"node", environmentNode(p.name)}, {"object", p.name}, {"mesh_file", nullptr},
              {"primitive", kinds[static_cast<int>(p.kind)]}, {"position_W", vec3(p.pose.position_W)},
              {"quaternion_WM", {q.w(), q.x(), q.y(), q.z()}}};
    if (p.kind == Primitive::Kind::kBox) e["size"] = vec3(p.size);
    if (p.kind == Primitive::Kind::kCylinder || p.kind == Primitive::Kind::kSphere) e["radius"] = p.radius;
    if (p.kind == Primitive::Kind::kCylinder) e["length"] = p.length;
    env.push_back(e);
  }
  return env;
}

json armNodes(const Scenario& s, int i) {
  const std::string n = std::to_string(i + 1);
  const double off = s.vehicle.shapes.rotor_offset;
  json nodes = json::array();
  nodes.push_back({{"node", armAlphaNode(i + 1)}, {"mesh_file", partFile(s, kExportGimbalOuter)},
                   {"parent", "body"}, {"translation_B", vec3(s.vehicle.arm_positions[static_cast<std::size_t>(i)])},
                   {"axis", {0, 1, 0}}, {"drive", {{"angle", "alpha" + n}}}});
  nodes.push_back({{"node", armBetaNode(i + 1)}, {"mesh_file", partFile(s, kExportGimbalInner)},
                   {"parent", armAlphaNode(i + 1)}, {"axis", {1, 0, 0}}, {"drive", {{"angle", "beta" + n}}}});
  for (int j = 0; j < 2; ++j) {
    const bool upper = j == 0;
    json r = {{"node", rotorNode(i + 1, upper)}, {"mesh_file", partFile(s, kExportRotor)},
              {"parent", armBetaNode(i + 1)}, {"translation", {0, 0, upper ? off : -off}},
              {"axis", {0, 0, upper ? 1 : -1}}, {"drive", {{"spin", "omega" + n + (upper ? "_upper" : "_lower")}}},
              {"animated", s.output.export_spin}};
    nodes.push_back(r);
  }
  return nodes;
}

json vehicle(const Scenario& s, const std::vector<ExportSample>& samples) {
  const std::string body_file = partFile(s, kExportBody);
  json nodes = json::array();
  (void)samples;
  nodes.push_back({{"node", "body"}, {"mesh_file", body_file}, {"parent", nullptr},
                   {"drive", {{"translation", {"px", "py", "pz"}}, {"rotation", {"qw", "qx", "qy", "qz"}}}},
                   {"translation_split",
                    "in the glTF, p_W = translation(flight_origin) + translation(body): flight_origin holds p_W "
                    "rounded to multiples of 1/1024 m (exact in float32), body the remainder; a viewer driving the "
                    "body from the CSV sets flight_origin to zero and body to (px, py, pz)"}});
  for (int i = 0; i < 4; ++i) {
    for (auto& n : armNodes(s, i)) nodes.push_back(n);
  }
  if (s.vehicle.tool.contact.enabled) {
    nodes.push_back({{"node", "tool"}, {"mesh_file", partFile(s, kExportTool)}, {"parent", "body"},
                     {"tip_B", vec3(s.vehicle.tool.contact.p_BT)}, {"tip_radius", s.vehicle.tool.contact.tip_radius}});
  }
  if (s.vehicle.camera.enabled) {
    const CameraParams& c = s.vehicle.camera;
    nodes.push_back({{"node", "camera"}, {"mesh_file", partFile(s, kExportCamera)}, {"parent", "body"},
                     {"translation_B", vec3(c.p_BC)}, {"axis_B", vec3(c.axis_B)}, {"up_B", vec3(c.up_B)},
                     {"view_node", "camera_view"}, {"fov_x_rad", c.hfov}, {"fov_y_rad", c.vfov},
                     {"image_width", c.width}, {"image_height", c.height}});
  }
  return {{"root", "body"}, {"root_parent", "flight_origin"}, {"nodes", nodes}};
}

json columns(const Scenario& s, const ExportRunInfo& info) {
  json c;
  c["desired_path"] = s.mode == Scenario::ControlMode::kGeometric && hasColumn(info, "px_d")
                          ? json{"px_d", "py_d", "pz_d"}
                          : json(nullptr);
  json plots = json::array();
  for (const char* k : {"ep", "psi", "fc_n", "clearance", "cam_err"}) {
    if (hasColumn(info, k)) plots.push_back(k);
  }
  c["plots"] = plots;
  return c;
}

}  // namespace

std::string replayManifest(const Scenario& s, const std::vector<ExportSample>& samples, const ExportRunInfo& info) {
  json j;
  j["format"] = "morpheus-replay";
  j["version"] = 1;
  j["scenario"] = s.name;
  j["status"] = info.status;
  j["partial"] = info.partial;
  j["gltf"] = kFlightGlb;
  j["csv"] = info.csv_columns.empty() ? json(nullptr) : json("trajectory.csv");
  j["summary"] = "summary.json";
  j["frames"] = "world W is z-up, metres; the glTF scene is y-up: (X,Y,Z)_gltf = (x, z, -y)_W";
  j["root_node"] = "W_to_gltf";
  j["animation"] = "flight";
  j["export_rate"] = s.output.export_rate;
  j["samples"] = samples.size();
  j["times"] = samples.empty() ? json(nullptr) : json{samples.front().t, samples.back().t};
  j["environment"] = environment(s);
  j["vehicle"] = vehicle(s, samples);
  j["camera_target_W"] = s.vehicle.camera.enabled && s.camera_target.kind != CameraTarget::Kind::kNone
                             ? vec3(s.camera_target.point_W)
                             : json(nullptr);
  j["columns"] = columns(s, info);
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

void writeExportPartial(const Scenario& s, const FlightRecorder& rec, const ExportRunInfo& info, const std::string& dir) {
  writePartialFile(dir + "/" + kFlightGlb, flightGlb(s, rec.samples()));
  writePartialFile(dir + "/" + kReplayJson, replayManifest(s, rec.samples(), info));
}

void commitExport(const std::string& dir) {
  commitFile(dir + "/" + kFlightGlb);
  commitFile(dir + "/" + kReplayJson);
}

}  // namespace morpheus
