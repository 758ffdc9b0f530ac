#include "morpheus/scenario/export_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "morpheus/world/mesh.hpp"

#ifndef MORPHEUS_MESH_DIR
#error "MORPHEUS_MESH_DIR (the project's meshes/ folder) is set by lib/CMakeLists.txt"
#endif

namespace morpheus {

namespace fs = std::filesystem;

namespace {

}  // namespace

const std::vector<std::string>& exportPartNames() {
  static const std::vector<std::string> names = {"body", "gimbal_outer", "gimbal_inner", "rotor", "tool", "camera"};
  return names;
}

std::string exportPartFile(const OutputConfig& output, int part) {
  return (fs::path(output.export_meshes) / (exportPartNames().at(static_cast<std::size_t>(part)) + ".glb")).string();
}

void readExportKeys(MapReader& r, Scenario& s) {
  const YamlSource& src = r.source();
  r.boolean("export", s.output.export_gltf);
  r.ranged("export_rate", s.output.export_rate, scenarioKey("output.export_rate"));
  r.boolean("export_spin", s.output.export_spin);
  s.output.export_meshes = MORPHEUS_MESH_DIR;
  YAML::Node dir = r.get("export_meshes");
  std::string where = locate(r.node(), r.path(), src);
  if (dir) {
    const std::string rel = readString(dir, r.childPath("export_meshes"), src);
    const fs::path base = fs::path(s.file).parent_path();
    s.output.export_meshes = (fs::path(rel).is_absolute() ? fs::path(rel) : base / rel).lexically_normal().string();
    where = locate(dir, r.childPath("export_meshes"), src);
  }
  if (!s.output.export_gltf) return;  // off: nothing loaded
  s.output.export_parts.clear();
  for (int k = 0; k < static_cast<int>(exportPartNames().size()); ++k) {
    s.output.export_parts.push_back(std::make_shared<const TriangleMesh>(loadMesh(exportPartFile(s.output, k), where)));
  }
}

void checkExportTimes(const YAML::Node& root, const YamlSource& src, const Scenario& s) {
  // Key times are float32: two samples 1 / export_rate apart stay distinct and increasing while
  // the spacing exceeds twice the float32 spacing at the duration.
  const float t_end = static_cast<float>(s.duration);
  const double ulp = static_cast<double>(std::nextafter(t_end, INFINITY) - t_end);
  if (2.0 * ulp < 1.0 / s.output.export_rate) return;
  const YAML::Node out = root["output"];
  failAt(out && out.IsMap() && out["export_rate"] ? out["export_rate"] : root["duration"], "output.export_rate", src,
         "the export's float32 key times (glTF) cannot resolve 1 / export_rate at t = duration: lower the export rate "
         "or shorten the run");
}

std::vector<KeySpec> exportKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const Scenario d;
  return {
      plain(K::kBool, "output.export", "bool", d.output.export_gltf ? "true" : "false",
            "write `flight.glb` (glTF 2.0 replay of the flight) and `replay.json` (its manifest); docs/export.md. "
            "false costs nothing"),
      openBelow(number("output.export_rate", 0.0, 1e6, "Hz", d.output.export_rate,
                       "animation samples per second (plus the last tick); must divide `controller.rate` and be at "
                       "least 1 / `duration`")),
      plain(K::kBool, "output.export_spin", "bool", d.output.export_spin ? "true" : "false",
            "animate the rotors' spin (the angle integrated from the rotor speeds at the samples; aliased when a "
            "rotor turns more than half a turn between samples)"),
      plain(K::kString, "output.export_meshes", "path", "the project's `meshes/`",
            "folder of the vehicle part meshes (body.glb, gimbal_outer.glb, gimbal_inner.glb, rotor.glb, tool.glb, "
            "camera.glb; docs/meshes.md); a relative path is relative to the scenario file's folder"),
  };
}

}  // namespace morpheus
