// summary.json's world, tool and camera parts (README "Outputs"): everything needed to recompute
// the clearance, contact and camera columns from the CSV's poses.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/metrics.hpp"
#include "morpheus/sim/simulation.hpp"

namespace morpheus {

// j["world"] (meshes, primitives, the vehicle's collision shapes, tool and contact parameters,
// camera and target), j["collisions"] and j["nearest_part"] / j["nearest_object"], when the
// scenario has a world, a tool or a camera.
void addWorldJson(const Scenario& s, const Simulation& sim, const Metrics& metrics, nlohmann::json& j);

// "collision at t = ... s: part 'body' touches 'wall' (vehicle at [x, y, z] m); ..."
std::string collisionMessage(const Simulation& sim);

}  // namespace morpheus
