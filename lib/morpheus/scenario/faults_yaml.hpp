// Reading the scenario's `faults` section (README "Faults", docs/faults.md), kept apart from
// scenario.cpp.
#pragma once

#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// `faults: {detection: {delay: s}, events: [{t, type, arm, ...}, ...]}` into s.faults (needs
// the vehicle and the duration read first).
void readFaults(MapReader& top, Scenario& s);

// The faults' rows of the scenario key table.
std::vector<KeySpec> faultKeys();

}  // namespace morpheus
