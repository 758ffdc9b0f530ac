#include "morpheus/scenario/envelope_input.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

namespace {

std::set<std::string> topLevel(const std::vector<KeySpec>& table) {
  std::set<std::string> keys;
  for (const KeySpec& k : table) keys.insert(k.path.substr(0, k.path.find_first_of(".[")));
  return keys;
}

bool isScenario(const YAML::Node& root) {
  const std::set<std::string> scenario = topLevel(scenarioKeys());
  const std::set<std::string> vehicle = topLevel(vehicleKeys());
  for (const auto& kv : root) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (k == "duration" || k == "vehicle") return true;
    if (scenario.count(k) && !vehicle.count(k)) return true;
  }
  return false;
}

bool isVehicle(const YAML::Node& root) {
  const std::set<std::string> vehicle = topLevel(vehicleKeys());
  for (const auto& kv : root) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (k != "name" && vehicle.count(k)) return true;
  }
  return false;
}

}  // namespace

EnvelopeInput loadEnvelopeInput(const std::string& path, const std::vector<std::string>& sets) {
  YamlSource src;
  src.file = path;
  const YAML::Node root = loadYamlFile(path);
  const char* expected =
      "expected a scenario (a map with duration, vehicle, controller, ...) or a vehicle file (a map with mass, "
      "inertia, arm_positions, rotor, servo, ...)";
  if (!root.IsMap()) throw InputError(locate(root, "", src) + ": " + expected);
  EnvelopeInput in;
  in.file = path;
  if (isScenario(root)) {
    const Scenario s = loadScenario(path, sets);
    in.kind = EnvelopeInput::Kind::kScenario;
    in.name = s.name;
    in.vehicle = s.vehicle;
    return in;
  }
  if (!isVehicle(root)) throw InputError(locate(root, "", src) + ": " + expected);
  for (const std::string& arg : sets) {
    if (arg.rfind("vehicle.", 0) != 0) {
      throw InputError("command line: --set '" + arg + "': " + path +
                       " is a vehicle file: only vehicle keys can be set (--set vehicle.KEY=VALUE)");
    }
  }
  in.kind = EnvelopeInput::Kind::kVehicle;
  in.vehicle = loadVehicleFile(path, sets);
  in.name = std::filesystem::path(path).stem().string();
  return in;
}

}  // namespace morpheus
