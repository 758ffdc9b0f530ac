// Reading the trajectory export's keys of the scenario's `output` section (README "Trajectory
// export", docs/export.md), kept apart from scenario.cpp. The vehicle part meshes are loaded here,
// at scenario load, so that a missing part mesh is bad input (exit 2) before anything is written.
#pragma once

#include <string>
#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// The vehicle part meshes the export embeds, in the order of OutputConfig::export_parts; the file
// of part k is <output.export_meshes>/<exportPartNames()[k]>.glb (docs/meshes.md "Vehicle parts").
enum ExportPart : int { kExportBody, kExportGimbalOuter, kExportGimbalInner, kExportRotor, kExportTool, kExportCamera };
const std::vector<std::string>& exportPartNames();
std::string exportPartFile(const OutputConfig& output, int part);

// `output.export`, `output.export_rate`, `output.export_spin`, `output.export_meshes` from the
// output section's reader (before its finish()); loads the part meshes when the export is on.
void readExportKeys(MapReader& output, Scenario& s);
// Cross-check once the whole scenario is read: the float32 key times of the animation (glTF) must
// stay strictly increasing up to the duration.
void checkExportTimes(const YAML::Node& root, const YamlSource& src, const Scenario& s);

// The export's rows of the scenario key table.
std::vector<KeySpec> exportKeys();

}  // namespace morpheus
