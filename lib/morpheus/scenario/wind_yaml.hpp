// Reading the scenario's `environment.wind` (README "Wind", docs/wind.md), kept apart from
// scenario.cpp.
#pragma once

#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// `environment.wind` of the environment map (parsed strictly; the turbulence's defaults that
// depend on the rest of the scenario are resolved by resolveWind).
void readWind(MapReader& environment, Scenario& s);
// After the initial state and the vehicle are read: the turbulence's altitude default, its
// intensities and scale lengths, the gusts' durations from their lengths, and the check that the
// vehicle has a body drag for the wind to act through. Throws InputError at environment.wind.
void resolveWind(Scenario& s);

// The wind's rows of the scenario key table.
std::vector<KeySpec> windKeys();

}  // namespace morpheus
