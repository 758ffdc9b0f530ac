// Reading the scenario's `sweep` section (README "Batch runs and sweeps", docs/batch.md), kept
// apart from scenario.cpp. Strict like the rest: unknown keys, a parameter with no or two
// distributions, empty grids, inverted ranges are errors naming file:line:column.
#pragma once

#include <filesystem>
#include <vector>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// `sweep`: seed, count, parameters. `root` is the scenario tree with the --set overrides applied
// (the nominal values of `scale:` parameters are read from it, from the vehicle file for
// `vehicle.*` paths, or from the schema's default). Needs s.seed read first.
void readSweep(MapReader& top, const YAML::Node& root, const std::filesystem::path& scenario_dir, Scenario& s);

// The sweep's rows of the scenario key table.
std::vector<KeySpec> sweepKeys();

// Upper bounds: draws per grid point, and runs of one sweep.
inline constexpr long kMaxSweepRuns = 1000000;

}  // namespace morpheus
