#include "morpheus/model/vehicle.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <initializer_list>
#include <utility>

#include "morpheus/io/yaml_reader.hpp"

namespace morpheus {

namespace {

// Symmetric to 1e-9 relative, positive definite, and principal moments obeying the triangle
// inequality (a rigid body's moments satisfy I1 + I2 >= I3 for every permutation).
std::string inertiaProblem(const Eigen::Matrix3d& J) {
  const double scale = J.cwiseAbs().maxCoeff();
  if (!(scale > 0.0)) return "the inertia is zero";
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) return "the inertia is not symmetric";
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(J);
  const Eigen::Vector3d& l = es.eigenvalues();
  const std::string moments =
      formatNumber(l[0]) + ", " + formatNumber(l[1]) + ", " + formatNumber(l[2]) + " kg m^2";
  if (!(l.minCoeff() > 0.0)) return "the inertia is not positive definite (principal moments " + moments + ")";
  const KeySpec& spec = vehicleKey("inertia");
  if (l.minCoeff() < spec.lo || l.maxCoeff() > spec.hi) {
    return "expected principal moments in " + rangeText(spec) + ", got " + moments;
  }
  const double tol = 1e-12 * l.sum();
  if (l[0] + l[1] < l[2] - tol) {
    return "the principal moments " + moments + " violate the triangle inequality I1 + I2 >= I3";
  }
  return "";
}

}  // namespace

namespace {

KeySpec inertiaKey(const VehicleParams& d) {
  KeySpec k = schema::plain(KeySpec::Kind::kMatrix, "inertia",
                            "3x3 row-major [[a, b, c], ...] or diagonal [a, b, c]",
                            "[" + schema::vectorText(Eigen::Vector3d(d.inertia.row(0)).data(), 3) + ", " +
                                schema::vectorText(Eigen::Vector3d(d.inertia.row(1)).data(), 3) + ", " +
                                schema::vectorText(Eigen::Vector3d(d.inertia.row(2)).data(), 3) + "]",
                            "about the centre of mass, in B: symmetric, positive definite, principal moments "
                            "within the range and obeying the triangle inequality I1 + I2 >= I3");
  k.lo = 1e-8;  // the range of the principal moments
  k.hi = 1e4;
  k.unit = "kg m^2";
  return k;
}

}  // namespace

namespace {

// The collision shapes, the tool and the camera mount (world/world.hpp, model/contact.hpp,
// model/camera.hpp).
std::vector<KeySpec> shapeKeys(const VehicleParams& d) {
  using namespace schema;
  const VehicleShapes& s = d.shapes;
  return {
      openBelow(vector("shapes.body_size", "[3] numbers", 0.0, 10.0, "m", vectorText(s.body_size.data(), 3),
                       "collision box of the body: full extents along x_B, y_B, z_B, centred at the centre of mass")),
      openBelow(number("shapes.rotor_radius", 0.0, 5.0, "m", s.rotor_radius, "collision disc (cylinder) of each rotor")),
      openBelow(number("shapes.rotor_thickness", 0.0, 1.0, "m", s.rotor_thickness, "the disc's thickness")),
      number("shapes.rotor_offset", 0.0, 1.0, "m", s.rotor_offset,
             "upper disc centred at p_BAi + offset u_i, lower at p_BAi - offset u_i (u_i the arm's thrust axis)"),
  };
}

std::vector<KeySpec> toolKeys(const VehicleParams& d) {
  using K = KeySpec::Kind;
  using namespace schema;
  const ToolParams& t = d.tool;
  const ContactParams& c = t.contact;
  return {
      plain(K::kBool, "tool.enabled", "bool", c.enabled ? "true" : "false",
            "a body-fixed rod ending in a tip sphere in compliant contact with the world"),
      vector("tool.rod_base", "[3] numbers", -10.0, 10.0, "m", vectorText(t.rod_base_B.data(), 3),
             "where the rod starts, in B (it ends at the tip centre)"),
      openBelow(number("tool.rod_radius", 0.0, 1.0, "m", t.rod_radius, "collision cylinder of the rod")),
      vector("tool.tip", "[3] numbers", -10.0, 10.0, "m", vectorText(c.p_BT.data(), 3),
             "p_BT, tip sphere centre in B; the sphere must lie outside the body box (`shapes.body_size`)"),
      openBelow(number("tool.tip_radius", 0.0, 1.0, "m", c.tip_radius, "r, the tip sphere's radius")),
      openBelow(number("tool.stiffness", 0.0, 1e9, "N/m^e", c.stiffness,
                       "k: normal force f_n = k d^e (1 + c d'), d the penetration (Hunt-Crossley)")),
      number("tool.exponent", 1.0, 3.0, "", c.exponent, "e: 1 linear, 1.5 Hertz"),
      number("tool.damping", 0.0, 1e3, "s/m", c.damping, "c, Hunt-Crossley damping"),
      number("tool.friction", 0.0, 10.0, "", c.friction, "mu, Coulomb friction coefficient"),
      openBelow(number("tool.stiction_velocity", 0.0, 10.0, "m/s", c.stiction_velocity,
                       "v_s, regularisation of the Coulomb law (sliding speeds below it are treated as stuck)")),
  };
}

std::vector<KeySpec> cameraKeys(const VehicleParams& d) {
  using K = KeySpec::Kind;
  using namespace schema;
  const CameraParams& c = d.camera;
  const double below_pi = std::nextafter(M_PI, 0.0);
  return {
      plain(K::kBool, "camera.enabled", "bool", c.enabled ? "true" : "false",
            "a body-fixed pinhole camera (CSV `cam_err cam_u cam_v target_in_view`; the scenario's `camera.target`)"),
      vector("camera.position", "[3] numbers", -10.0, 10.0, "m", vectorText(c.p_BC.data(), 3), "p_BC, in B"),
      vector("camera.axis", "[3] numbers, not zero", -1e3, 1e3, "", vectorText(c.axis_B.data(), 3),
             "optical axis in B (normalised)"),
      vector("camera.up", "[3] numbers, not parallel to the axis", -1e3, 1e3, "", vectorText(c.up_B.data(), 3),
             "image up in B (orthogonalised against the axis); image right = axis x up"),
      note(openBelow(number("camera.hfov", 0.0, below_pi, "rad", c.hfov, "full horizontal field of view")), "(0, pi) rad"),
      note(openBelow(number("camera.vfov", 0.0, below_pi, "rad", c.vfov, "full vertical field of view")), "(0, pi) rad"),
      integer("camera.width", 1.0, 1e5, c.width, "image width, px"),
      integer("camera.height", 1.0, 1e5, c.height, "image height, px"),
  };
}

}  // namespace

const std::vector<KeySpec>& vehicleKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  static const VehicleParams d;
  static const std::vector<KeySpec> keys = {
      plain(K::kString, "name", "string", d.name, "recorded in summary.json"),
      number("mass", 1e-3, 1e4, "kg", d.mass, "total mass"),
      inertiaKey(d),
      vector("arm_positions", "4 x [x, y, z] numbers", -10.0, 10.0, "m",
             "[" + vectorText(d.arm_positions[0].data(), 3) + ", " + vectorText(d.arm_positions[1].data(), 3) +
                 ", " + vectorText(d.arm_positions[2].data(), 3) + ", " +
                 vectorText(d.arm_positions[3].data(), 3) + "]",
             "p_BAi, gimbal centre of arm i = 1..4 in B (any layout; lz allowed)"),
      number("rotor.thrust_coefficient", 1e-10, 1e-2, "N/(rad/s)^2", d.rotor.thrust_coefficient,
             "c_t per rotor: thrust c_t W^2"),
      number("rotor.drag_coefficient", 1e-12, 1e-3, "N m/(rad/s)^2", d.rotor.drag_coefficient,
             "c_q per rotor: drag torque c_q W^2"),
      number("rotor.inertia", 1e-9, 1.0, "kg m^2", d.rotor.inertia, "I_r, rotor and motor bell about the spin axis"),
      number("rotor.speed_min", 0.0, 1e5, "rad/s", d.rotor.speed_min, "below speed_max"),
      number("rotor.speed_max", 1.0, 1e5, "rad/s", d.rotor.speed_max,
             "the arm's maximum thrust is 2 c_t speed_max^2 (20 N by default)"),
      number("rotor.time_constant", 1e-9, 1e3, "s", d.rotor.time_constant, "T_m: first-order lag W' = (W_cmd - W) / T_m"),
      note(number("servo.alpha_min", -M_PI, M_PI, "rad", d.servo.alpha_min, "alpha range (about y_B), below alpha_max"),
           "[-pi, pi] rad"),
      note(number("servo.alpha_max", -M_PI, M_PI, "rad", d.servo.alpha_max, ""), "[-pi, pi] rad"),
      note(number("servo.beta_min", -M_PI / 2, M_PI / 2, "rad", d.servo.beta_min,
                  "beta range (about the rotated x axis), below beta_max"),
           "[-pi/2, pi/2] rad"),
      note(number("servo.beta_max", -M_PI / 2, M_PI / 2, "rad", d.servo.beta_max, ""), "[-pi/2, pi/2] rad"),
      number("servo.rate_max", 1e-6, 1e6, "rad/s", d.servo.rate_max, "|angle rate| limit of every servo"),
      plain(K::kChoice, "servo.response", "`first_order` or `second_order`", "first_order",
            "first order a' = sat(+-rate_max)((a_cmd - a) / T); second order a'' = w_n^2 (a_cmd - a) - 2 zeta w_n a' "
            "with |a'| <= rate_max and a hard stop at the ends of the range"),
      number("servo.time_constant", 1e-9, 1e3, "s", d.servo.time_constant, "T, first order"),
      number("servo.natural_frequency", 1e-3, 1e7, "rad/s", d.servo.natural_frequency, "w_n, second order"),
      number("servo.damping", 1e-3, 100.0, "", d.servo.damping, "zeta, second order"),
      plain(K::kMap, "sensors", "map", "none",
            "the vehicle's sensors (imu, magnetometer, barometer, gnss, mocap, force_torque, encoders, rotor_speed): "
            "the maps of the scenario's `sensors.NAME` keys (Scenario keys above, README \"Sensors\")"),
  };
  static const std::vector<KeySpec> all = [] {
    std::vector<KeySpec> k = keys;
    for (auto&& section : {shapeKeys(d), toolKeys(d), cameraKeys(d), dragKeys(d.drag), px4Keys()}) k.insert(k.end(), section.begin(), section.end());
    return k;
  }();
  return all;
}

const KeySpec& vehicleKey(const std::string& path) { return keySpec(vehicleKeys(), path); }

void applyRotorModelYaml(MapReader& r, RotorParams& rotor) {
  r.ranged("time_constant", rotor.time_constant, vehicleKey("rotor.time_constant"));
}

void applyServoModelYaml(MapReader& r, ServoParams& servo) {
  if (YAML::Node n = r.get("response")) {
    servo.response = readChoice(n, r.childPath("response"), r.source(), {"first_order", "second_order"}) ==
                             "first_order"
                         ? ServoResponse::kFirstOrder
                         : ServoResponse::kSecondOrder;
  }
  r.ranged("time_constant", servo.time_constant, vehicleKey("servo.time_constant"));
  r.ranged("natural_frequency", servo.natural_frequency, vehicleKey("servo.natural_frequency"));
  r.ranged("damping", servo.damping, vehicleKey("servo.damping"));
}

namespace {

// Every number key of one section of the table ("tool." + key), read within its range.
void rangedKeys(MapReader& r, const std::string& section, std::initializer_list<std::pair<const char*, double*>> keys) {
  for (const auto& [key, value] : keys) r.ranged(key, *value, vehicleKey(section + key));
}

void applyShapesYaml(MapReader& r, VehicleShapes& s) {
  r.ranged("body_size", s.body_size, vehicleKey("shapes.body_size"));
  rangedKeys(r, "shapes.", {{"rotor_radius", &s.rotor_radius}, {"rotor_thickness", &s.rotor_thickness},
                            {"rotor_offset", &s.rotor_offset}});
}

void applyToolYaml(MapReader& r, ToolParams& t) {
  ContactParams& c = t.contact;
  r.boolean("enabled", c.enabled);
  r.ranged("rod_base", t.rod_base_B, vehicleKey("tool.rod_base"));
  r.ranged("tip", c.p_BT, vehicleKey("tool.tip"));
  rangedKeys(r, "tool.", {{"rod_radius", &t.rod_radius}, {"tip_radius", &c.tip_radius}, {"stiffness", &c.stiffness},
                          {"exponent", &c.exponent}, {"damping", &c.damping}, {"friction", &c.friction},
                          {"stiction_velocity", &c.stiction_velocity}});
}

void applyCameraYaml(MapReader& r, CameraParams& c) {
  const YamlSource& src = r.source();
  r.boolean("enabled", c.enabled);
  r.ranged("position", c.p_BC, vehicleKey("camera.position"));
  r.ranged("axis", c.axis_B, vehicleKey("camera.axis"));
  r.ranged("up", c.up_B, vehicleKey("camera.up"));
  r.ranged("hfov", c.hfov, vehicleKey("camera.hfov"));
  r.ranged("vfov", c.vfov, vehicleKey("camera.vfov"));
  if (YAML::Node n = r.get("width")) c.width = static_cast<int>(readIntegerInRange(n, r.childPath("width"), src, vehicleKey("camera.width")));
  if (YAML::Node n = r.get("height")) {
    c.height = static_cast<int>(readIntegerInRange(n, r.childPath("height"), src, vehicleKey("camera.height")));
  }
  // The frame needs a direction and an up that is not along it (1e-6 rad: far below any real mount).
  const YAML::Node at = r.get("axis") ? r.get("axis") : r.get("up") ? r.get("up") : r.node();
  const std::string path = r.get("axis") ? r.childPath("axis") : r.get("up") ? r.childPath("up") : r.path();
  if (!(c.axis_B.norm() > 1e-9)) failAt(at, path, src, "expected a non-zero optical axis [x, y, z] in B");
  if (!(c.axis_B.normalized().cross(c.up_B).norm() > 1e-6 * c.up_B.norm())) {
    failAt(at, path, src, "expected an image up direction that is not parallel to the optical axis");
  }
}

// The shapes, tool and camera sections, each a map of its own.
void applyPartsYaml(MapReader& r, VehicleParams& p) {
  const std::pair<const char*, void (*)(MapReader&, VehicleParams&)> sections[] = {
      {"shapes", [](MapReader& m, VehicleParams& v) { applyShapesYaml(m, v.shapes); }},
      {"tool", [](MapReader& m, VehicleParams& v) { applyToolYaml(m, v.tool); }},
      {"camera", [](MapReader& m, VehicleParams& v) { applyCameraYaml(m, v.camera); }},
      {"drag", [](MapReader& m, VehicleParams& v) { applyDragYaml(m, v.drag); }}};
  for (const auto& [name, apply] : sections) {
    if (YAML::Node n = r.get(name)) {
      MapReader sr(n, r.childPath(name), r.source());
      apply(sr, p);
      sr.finish();
    }
  }
}

}  // namespace

void applyVehicleYaml(MapReader& r, VehicleParams& p) {
  const YamlSource& src = r.source();
  if (YAML::Node n = r.get("name")) p.name = readString(n, r.childPath("name"), src);
  r.ranged("mass", p.mass, vehicleKey("mass"));
  if (YAML::Node n = r.get("inertia")) {
    const Eigen::Matrix3d J = readMatrix3(n, r.childPath("inertia"), src);
    const std::string problem = inertiaProblem(J);
    if (!problem.empty()) failAt(n, r.childPath("inertia"), src, problem);
    p.inertia = J;
  }
  if (YAML::Node n = r.get("arm_positions")) {
    const std::string path = r.childPath("arm_positions");
    if (!n.IsSequence() || n.size() != 4) {
      failAt(n, path, src, "expected 4 arm positions [[x, y, z], ...] in metres (body frame)");
    }
    for (int i = 0; i < 4; ++i) {
      p.arm_positions[i] = readVectorInRange(n[i], path + "[" + std::to_string(i) + "]", src, 3, vehicleKey("arm_positions"));
    }
  }
  if (YAML::Node n = r.get("rotor")) {
    MapReader rr(n, r.childPath("rotor"), src);
    const std::pair<const char*, double*> rotor_keys[] = {{"thrust_coefficient", &p.rotor.thrust_coefficient},
                                                          {"drag_coefficient", &p.rotor.drag_coefficient},
                                                          {"inertia", &p.rotor.inertia},
                                                          {"speed_min", &p.rotor.speed_min},
                                                          {"speed_max", &p.rotor.speed_max}};
    for (const auto& [key, value] : rotor_keys) rr.ranged(key, *value, vehicleKey(std::string("rotor.") + key));
    applyRotorModelYaml(rr, p.rotor);
    rr.finish();
    if (!(p.rotor.speed_min < p.rotor.speed_max)) {
      const char* key = n["speed_min"] ? "speed_min" : n["speed_max"] ? "speed_max" : nullptr;
      failAt(key ? n[key] : n, key ? rr.childPath(key) : rr.path(),
             src, "expected speed_min < speed_max, got speed_min = " + formatNumber(p.rotor.speed_min) +
                      " rad/s, speed_max = " + formatNumber(p.rotor.speed_max) + " rad/s");
    }
  }
  applyPartsYaml(r, p);
  if (YAML::Node n = r.get("servo")) {
    MapReader sr(n, r.childPath("servo"), src);
    sr.number("alpha_min", p.servo.alpha_min);
    sr.number("alpha_max", p.servo.alpha_max);
    sr.number("beta_min", p.servo.beta_min);
    sr.number("beta_max", p.servo.beta_max);
    sr.ranged("rate_max", p.servo.rate_max, vehicleKey("servo.rate_max"));
    applyServoModelYaml(sr, p.servo);
    sr.finish();
    // Report each range problem at the key that was given here.
    auto rangeCheck = [&](const char* lo_key, const char* hi_key, double lo, double hi, double limit,
                          const char* limit_text) {
      const char* key = n[hi_key] ? hi_key : n[lo_key] ? lo_key : nullptr;
      const YAML::Node at = key ? n[key] : n;
      const std::string path = key ? sr.childPath(key) : sr.path();
      if (!(lo < hi)) {
        failAt(at, path, src, std::string("expected ") + lo_key + " < " + hi_key + ", got " + formatNumber(lo) +
                                  " >= " + formatNumber(hi) + " rad");
      }
      if (lo < -limit - 1e-12 || hi > limit + 1e-12) {
        const char* bad = hi > limit + 1e-12 ? hi_key : lo_key;
        failAt(n[bad] ? n[bad] : n, n[bad] ? sr.childPath(bad) : sr.path(), src,
               std::string("the servo range must lie within ") + limit_text + " rad, got [" + formatNumber(lo) +
                   ", " + formatNumber(hi) + "]");
      }
    };
    rangeCheck("alpha_min", "alpha_max", p.servo.alpha_min, p.servo.alpha_max, M_PI, "[-pi, pi]");
    rangeCheck("beta_min", "beta_max", p.servo.beta_min, p.servo.beta_max, M_PI / 2, "[-pi/2, pi/2]");
  }
  // Last: its values are checked against the actuator ranges read above.
  if (YAML::Node n = r.get("px4")) {
    MapReader pr(n, r.childPath("px4"), src);
    applyPx4Yaml(pr, p);
    pr.finish();
  }
}

void validateVehicle(const VehicleParams& p, const std::string& where) {
  auto fail = [&](const std::string& m) { throw InputError(where + ": vehicle: " + m); };
  const std::string problem = inertiaProblem(p.inertia);
  if (!problem.empty()) fail(problem);
  const RotorParams& r = p.rotor;
  const ServoParams& s = p.servo;
  const std::pair<const char*, double> values[] = {
      {"mass", p.mass},
      {"rotor.thrust_coefficient", r.thrust_coefficient},
      {"rotor.drag_coefficient", r.drag_coefficient},
      {"rotor.inertia", r.inertia},
      {"rotor.speed_min", r.speed_min},
      {"rotor.speed_max", r.speed_max},
      {"rotor.time_constant", r.time_constant},
      {"servo.rate_max", s.rate_max},
      {"servo.time_constant", s.time_constant},
      {"servo.natural_frequency", s.natural_frequency},
      {"servo.damping", s.damping}};
  for (const auto& [key, value] : values) {
    const KeySpec& spec = vehicleKey(key);
    if (!(value >= spec.lo && value <= spec.hi)) {
      fail(std::string("'") + key + "' = " + formatNumber(value) + " is outside " + rangeText(spec));
    }
  }
  if (!(r.speed_min < r.speed_max)) fail("rotor speeds need speed_min < speed_max");
  // The tip sphere touches the world, never the body: it must lie wholly outside the body box.
  const ContactParams& c = p.tool.contact;
  if (c.enabled) {
    const Eigen::Vector3d outside = (c.p_BT.cwiseAbs() - 0.5 * p.shapes.body_size).cwiseMax(0.0);
    if (!(outside.norm() > c.tip_radius)) {
      fail("the tool tip sphere (centre tool.tip = " + schema::vectorText(c.p_BT.data(), 3) + " m, radius " +
           formatNumber(c.tip_radius) + " m) reaches into the body box (shapes.body_size = " +
           schema::vectorText(p.shapes.body_size.data(), 3) + " m); expected it wholly outside");
    }
  }
  if (!(s.alpha_min < s.alpha_max) || !(s.beta_min < s.beta_max)) fail("servo angle ranges are not ordered");
  const std::array<Px4OutputSpec, 16> outputs = px4Outputs(p);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const Px4OutputSpec& o = outputs[i];
    if (o.actuator == Px4Actuator::kNone) continue;
    const double lo = o.actuator == Px4Actuator::kRotorPair ? r.speed_min : o.actuator == Px4Actuator::kAlpha ? s.alpha_min : s.beta_min;
    const double hi = o.actuator == Px4Actuator::kRotorPair ? r.speed_max : o.actuator == Px4Actuator::kAlpha ? s.alpha_max : s.beta_max;
    if (o.min < lo || o.min > hi || o.max < lo || o.max > hi) {
      fail("px4.outputs[" + std::to_string(i) + "]: min and max must lie within the actuator's range [" + formatNumber(lo) +
           ", " + formatNumber(hi) + "]");
    }
  }
  if (s.alpha_min < -M_PI - 1e-12 || s.alpha_max > M_PI + 1e-12) {
    fail("servo alpha range must lie within [-pi, pi] rad");
  }
  if (s.beta_min < -M_PI / 2 - 1e-12 || s.beta_max > M_PI / 2 + 1e-12) {
    fail("servo beta range must lie within [-pi/2, pi/2] rad");
  }
}

}  // namespace morpheus
