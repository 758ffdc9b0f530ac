// Reading the scenario's `world` and `camera` sections (README "Scenario schema", world keys),
// kept apart from scenario.cpp. Meshes are loaded here, at scenario load, so that a missing or
// unreadable mesh is bad input (exit 2) before anything is written.
#pragma once

#include <filesystem>
#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// `world`: meshes (files relative to scenario_dir), primitives, stop_on_collision.
void readWorld(MapReader& top, const std::filesystem::path& scenario_dir, Scenario& s);
// `camera`: the target, resolved to a point in W (needs the world read first and the vehicle's
// camera enabled).
void readCamera(MapReader& top, Scenario& s);

// The world's and the camera's rows of the scenario key table.
std::vector<KeySpec> worldKeys();

}  // namespace morpheus
