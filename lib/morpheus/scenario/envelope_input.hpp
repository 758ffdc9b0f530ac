// The `envelope` command's input: a scenario file or a vehicle file, told apart by their keys.
#pragma once

#include <string>
#include <vector>

#include "morpheus/model/vehicle.hpp"

namespace morpheus {

struct EnvelopeInput {
  enum class Kind { kScenario, kVehicle };
  Kind kind = Kind::kVehicle;
  std::string file;
  std::string name;  // the scenario's name, or the vehicle file's stem (names the output directory)
  VehicleParams vehicle;
};

// A scenario: a map with `duration`, `vehicle` or any other scenario-only section (controller,
// trajectory, ...). A vehicle file: a map whose keys are vehicle keys (mass, arm_positions,
// rotor, ...). `sets` are PATH=VALUE overrides as for a scenario (for a vehicle file: only
// vehicle.KEY). Throws InputError (file:line:column) for anything else.
EnvelopeInput loadEnvelopeInput(const std::string& path, const std::vector<std::string>& sets);

}  // namespace morpheus
