// The vehicle file's `px4` section: the PX4 link's actuator mapping (model/vehicle.hpp, Px4Params).
//
//   px4:
//     outputs:   # HIL_ACTUATOR_CONTROLS.controls[0], [1], ... (at most 16)
//       - {actuator: rotor_pair, arm: 1}               # u in [0, 1] over [speed_min, speed_max]
//       - {actuator: alpha, arm: 1, min: -1.5, max: 1.5}  # u in [-1, 1] over [min, max] rad
//       - {actuator: none}                            # an output not used
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/model/vehicle.hpp"

namespace morpheus {

namespace {

Px4OutputSpec readOutput(MapReader& r) {
  const YamlSource& src = r.source();
  Px4OutputSpec o;
  const std::string a = readChoice(r.require("actuator"), r.childPath("actuator"), src, {"none", "rotor_pair", "alpha", "beta"});
  o.actuator = a == "rotor_pair" ? Px4Actuator::kRotorPair
               : a == "alpha"    ? Px4Actuator::kAlpha
               : a == "beta"     ? Px4Actuator::kBeta
                                 : Px4Actuator::kNone;
  if (o.actuator == Px4Actuator::kNone) {
    r.finish();
    return o;
  }
  o.arm = static_cast<int>(readIntegerInRange(r.require("arm"), r.childPath("arm"), src, vehicleKey("px4.outputs.arm"))) - 1;
  if (YAML::Node n = r.get("min")) o.min = readNumber(n, r.childPath("min"), src), o.has_min = true;
  if (YAML::Node n = r.get("max")) o.max = readNumber(n, r.childPath("max"), src), o.has_max = true;
  r.finish();
  return o;
}

// The actuator's range in the vehicle.
void actuatorRange(const VehicleParams& v, Px4Actuator a, double& lo, double& hi) {
  lo = a == Px4Actuator::kRotorPair ? v.rotor.speed_min : a == Px4Actuator::kAlpha ? v.servo.alpha_min : v.servo.beta_min;
  hi = a == Px4Actuator::kRotorPair ? v.rotor.speed_max : a == Px4Actuator::kAlpha ? v.servo.alpha_max : v.servo.beta_max;
}

}  // namespace

void applyPx4Yaml(MapReader& r, VehicleParams& p) {
  const YamlSource& src = r.source();
  const YAML::Node n = r.require("outputs");
  const std::string path = r.childPath("outputs");
  if (!n.IsSequence() || n.size() == 0 || n.size() > 16) {
    failAt(n, path, src, "expected a sequence of 1 to 16 outputs {actuator: rotor_pair|alpha|beta|none, arm: 1..4, min, max}");
  }
  p.px4 = Px4Params{};
  p.px4.given = true;
  p.px4.where = locate(n, path, src);
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = path + "[" + std::to_string(i) + "]";
    MapReader er(n[i], item, src);
    Px4OutputSpec o = readOutput(er);
    if (o.actuator != Px4Actuator::kNone) {
      double lo = 0, hi = 0;
      actuatorRange(p, o.actuator, lo, hi);
      for (const auto& [key, given, value] : {std::tuple{"min", o.has_min, o.min}, std::tuple{"max", o.has_max, o.max}}) {
        if (given && !(value >= lo && value <= hi)) {
          failAt(n[i][key], item + "." + key, src,
                 "expected a value within the actuator's range [" + formatNumber(lo) + ", " + formatNumber(hi) + "]");
        }
      }
    }
    p.px4.outputs[i] = o;
  }
}

std::array<Px4OutputSpec, 16> px4Outputs(const VehicleParams& v) {
  std::array<Px4OutputSpec, 16> out = v.px4.outputs;
  if (!v.px4.given) {
    for (int i = 0; i < 4; ++i) {
      out[i].actuator = Px4Actuator::kRotorPair;
      out[4 + i].actuator = Px4Actuator::kAlpha;
      out[8 + i].actuator = Px4Actuator::kBeta;
      out[i].arm = out[4 + i].arm = out[8 + i].arm = i;
    }
  }
  for (Px4OutputSpec& o : out) {
    if (o.actuator == Px4Actuator::kNone) continue;
    double lo = 0, hi = 0;
    actuatorRange(v, o.actuator, lo, hi);
    if (!o.has_min) o.min = lo;
    if (!o.has_max) o.max = hi;
  }
  return out;
}

std::vector<KeySpec> px4Keys() {
  using K = KeySpec::Kind;
  using namespace schema;
  return {
      plain(K::kMap, "px4", "map", "none",
            "the PX4 link's actuator mapping (`morpheus-sim px4`, README \"The PX4 link\"): without it, outputs 0..3 "
            "drive the rotor pairs of arms 1..4, 4..7 their alpha and 8..11 their beta, each over its whole range"),
      plain(K::kList, "px4.outputs", "list of 1..16 outputs", "required",
            "entry i maps HIL_ACTUATOR_CONTROLS.controls[i]; outputs beyond the list are not used"),
      plain(K::kChoice, "px4.outputs.actuator", "`rotor_pair`, `alpha`, `beta` or `none`", "required",
            "rotor_pair: both rotors of the arm, u in [0, 1]; alpha, beta: the arm's servo, u in [-1, 1]; u outside is "
            "clamped (and counted in summary.json's link section)"),
      integer("px4.outputs.arm", 1, 4, 1, "the arm (1..4); required unless actuator is none"),
      plain(K::kNumber, "px4.outputs.min", "number", "the actuator's minimum",
            "rad/s or rad at u = 0 (rotor_pair) or u = -1 (servos); within the actuator's range"),
      plain(K::kNumber, "px4.outputs.max", "number", "the actuator's maximum",
            "rad/s or rad at u = 1; within the actuator's range (max < min reverses the output)"),
  };
}

}  // namespace morpheus
