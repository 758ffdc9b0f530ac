#include "morpheus/scenario/faults_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <string>

namespace morpheus {

namespace {

const std::vector<std::string> kTypes = {"rotor_dead", "rotor_thrust", "servo_stuck", "servo_rate", "arm_lost"};

double readDelay(MapReader& r, double fallback) {
  double delay = fallback;
  if (YAML::Node d = r.get("detection")) {
    MapReader dr(d, r.childPath("detection"), r.source());
    dr.ranged("delay", delay, scenarioKey("faults.detection.delay"));
    dr.finish();
  }
  return delay;
}

// The servo range of channel `servo` (0 alpha, 1 beta) for a stuck angle.
void checkAngle(const YAML::Node& n, const std::string& path, const YamlSource& src, const ServoParams& sv,
                int servo, double angle) {
  const double lo = servo == 0 ? sv.alpha_min : sv.beta_min, hi = servo == 0 ? sv.alpha_max : sv.beta_max;
  if (angle < lo || angle > hi) {
    failAt(n, path, src,
           "expected an angle within the servo's range [" + formatNumber(lo) + ", " + formatNumber(hi) + "] rad");
  }
}

FaultEvent readEvent(MapReader& r, const Scenario& s, double global_delay) {
  const YamlSource& src = r.source();
  FaultEvent e;
  e.where = locate(r.node(), r.path(), src);
  const YAML::Node tn = r.require("t");
  e.t = readInRange(tn, r.childPath("t"), src, scenarioKey("faults.events.t"));
  if (e.t > s.duration) failAt(tn, r.childPath("t"), src, "expected a time within the run (duration " + formatNumber(s.duration) + " s)");
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src, kTypes);
  e.kind = type == "rotor_dead"     ? FaultEvent::Kind::kRotorDead
           : type == "rotor_thrust" ? FaultEvent::Kind::kRotorThrust
           : type == "servo_stuck"  ? FaultEvent::Kind::kServoStuck
           : type == "servo_rate"   ? FaultEvent::Kind::kServoRate
                                    : FaultEvent::Kind::kArmLost;
  e.arm = static_cast<int>(readIntegerInRange(r.require("arm"), r.childPath("arm"), src, scenarioKey("faults.events.arm"))) - 1;
  const bool rotor = e.kind == FaultEvent::Kind::kRotorDead || e.kind == FaultEvent::Kind::kRotorThrust;
  const bool servo = e.kind == FaultEvent::Kind::kServoStuck || e.kind == FaultEvent::Kind::kServoRate;
  if (rotor) e.rotor = readChoice(r.require("rotor"), r.childPath("rotor"), src, {"upper", "lower"}) == "upper" ? 0 : 1;
  if (servo) e.servo = readChoice(r.require("servo"), r.childPath("servo"), src, {"alpha", "beta"}) == "alpha" ? 0 : 1;
  if (e.kind == FaultEvent::Kind::kRotorThrust) {
    e.factor = readInRange(r.require("factor"), r.childPath("factor"), src, scenarioKey("faults.events.factor"));
  }
  if (e.kind == FaultEvent::Kind::kServoStuck) {
    if (YAML::Node an = r.get("angle")) {
      e.has_angle = true;
      e.angle = readNumber(an, r.childPath("angle"), src);
      checkAngle(an, r.childPath("angle"), src, s.vehicle.servo, e.servo, e.angle);
    }
  }
  if (e.kind == FaultEvent::Kind::kServoRate) {
    const YAML::Node rn = r.require("rate_max");
    e.rate_max = readInRange(rn, r.childPath("rate_max"), src, scenarioKey("faults.events.rate_max"));
    if (e.rate_max >= s.vehicle.servo.rate_max) {
      failAt(rn, r.childPath("rate_max"), src,
             "expected a reduced rate limit, below the vehicle's servo.rate_max = " +
                 formatNumber(s.vehicle.servo.rate_max) + " rad/s");
    }
  }
  e.detection_delay = readDelay(r, global_delay);
  r.finish();
  return e;
}

}  // namespace

void readFaults(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("faults");
  if (!n) return;
  MapReader r(n, "faults", top.source());
  const double delay = readDelay(r, 0.0);
  const YAML::Node ev = r.require("events");
  if (!ev.IsSequence() || ev.size() == 0) {
    failAt(ev, r.childPath("events"), top.source(), "expected a non-empty sequence of fault events {t, type, arm, ...}");
  }
  for (std::size_t i = 0; i < ev.size(); ++i) {
    MapReader er(ev[i], r.childPath("events") + "[" + std::to_string(i) + "]", top.source());
    s.faults.events.push_back(readEvent(er, s, delay));
  }
  r.finish();
}

std::vector<KeySpec> faultKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  return {
      plain(K::kMap, "faults", "map", "none",
            "actuator faults (docs/faults.md): `detection` and `events`; a run with faults gets health columns and "
            "a `faults` section in summary.json. `--set faults.events.N.KEY=V` sets event N's key"),
      number("faults.detection.delay", 0.0, 1e3, "s", 0.0,
             "how long after a fault the controller learns of it (0: at once); an event's own `detection.delay` "
             "overrides it"),
      plain(K::kList, "faults.events", "list of events", "required",
            "each applied at the first control tick at or after its `t`"),
      number("faults.events.t", 0.0, 1e9, "s", 0.0, "when the fault happens (within the duration)"),
      plain(K::kChoice, "faults.events.type", "`rotor_dead`, `rotor_thrust`, `servo_stuck`, `servo_rate`, `arm_lost`",
            "required",
            "a motor stops (speed command 0); a rotor's thrust and drag coefficients scaled by `factor`; a servo "
            "stuck where it is (or at `angle`); a servo's rate limit lowered to `rate_max`; both motors of an arm "
            "dead (mass and inertia unchanged)"),
      integer("faults.events.arm", 1, 4, 1, "the arm (1..4)"),
      plain(K::kChoice, "faults.events.rotor", "`upper` or `lower`", "required (rotor faults)", "which rotor of the arm"),
      plain(K::kChoice, "faults.events.servo", "`alpha` or `beta`", "required (servo faults)", "which servo of the arm"),
      number("faults.events.factor", 0.0, 1.0, "", 1.0, "rotor_thrust: the factor on c_t and c_q (0: propeller lost)"),
      note(number("faults.events.angle", -INFINITY, INFINITY, "rad", 0.0,
                  "servo_stuck: the angle it sticks at (absent: where it is at t)"),
           "the servo's range"),
      openBelow(number("faults.events.rate_max", 0.0, 1e6, "rad/s", 0.0,
                       "servo_rate: the new rate limit (below the vehicle's `servo.rate_max`)")),
      number("faults.events.detection.delay", 0.0, 1e3, "s", 0.0, "this event's detection delay"),
  };
}

}  // namespace morpheus
