// The wind's part of the run: the per-tick update of the held wind (Simulation::updateWind) and
// summary.json's `wind` (the parameters as resolved).
#pragma once

#include <nlohmann/json.hpp>

#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// summary.json `wind` when the scenario has one: mean, turbulence (sigmas, scale lengths,
// altitude, frame), gusts with their durations.
void addWindJson(const Scenario& s, nlohmann::json& j);

}  // namespace morpheus
