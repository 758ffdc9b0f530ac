#include "morpheus/scenario.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "morpheus/yaml_reader.hpp"

namespace morpheus {

namespace fs = std::filesystem;

ActuatorCommand OpenLoopSchedule::at(double t) const {
  // Last point with p.t <= t (points are few; a linear scan would do, but keep it O(log n)).
  auto it = std::upper_bound(points.begin(), points.end(), t,
                             [](double tt, const Point& p) { return tt < p.t; });
  if (it == points.begin()) return points.front().cmd;
  const Point& a = *(it - 1);
  if (interpolation == Interpolation::kStep || it == points.end()) return a.cmd;
  const Point& b = *it;
  const double s = (t - a.t) / (b.t - a.t);
  ActuatorCommand c;
  c.alpha = a.cmd.alpha + s * (b.cmd.alpha - a.cmd.alpha);
  c.beta = a.cmd.beta + s * (b.cmd.beta - a.cmd.beta);
  c.omega = a.cmd.omega + s * (b.cmd.omega - a.cmd.omega);
  return c;
}

namespace {

constexpr double kIntegerTol = 1e-9;

long exactRatio(double num, double den) {
  const double r = num / den;
  return std::llround(r);
}
bool isIntegerRatio(double num, double den) {
  const double r = num / den;
  return std::abs(r - std::round(r)) <= kIntegerTol * std::max(1.0, std::abs(r)) && std::round(r) >= 1;
}

// ---- --set overrides -------------------------------------------------------------------
std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return parts;
}

bool isIndex(const std::string& s) {
  return !s.empty() && s.size() < 6 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

void applySet(YAML::Node& root, const std::string& arg, YamlSource& src) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("command line: --set '" + arg + "': expected PATH=VALUE, e.g. --set controller.rate=500");
  }
  const std::string path = arg.substr(0, eq);
  const std::string text = arg.substr(eq + 1);
  const std::vector<std::string> parts = splitPath(path);
  for (const auto& p : parts) {
    if (p.empty()) throw InputError("command line: --set '" + arg + "': empty component in the key path");
  }
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError("command line: --set '" + arg + "': the value is not valid YAML: " + e.msg);
  }
  if (!value.IsDefined() || value.IsNull()) {
    throw InputError("command line: --set '" + arg + "': empty value");
  }
  // The vehicle given as a file path becomes {file: PATH} so that its keys can be overridden.
  if (parts.size() > 1 && parts[0] == "vehicle" && root["vehicle"] && root["vehicle"].IsScalar()) {
    YAML::Node m(YAML::NodeType::Map);
    m["file"] = root["vehicle"];
    root["vehicle"] = m;
  }
  std::string norm;  // the path as the readers spell it: a.b[2].c
  YAML::Node cur = root;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& key = parts[i];
    const bool last = i + 1 == parts.size();
    if (cur.IsSequence() && isIndex(key)) {
      const std::size_t k = std::stoul(key);
      if (k >= cur.size()) {
        throw InputError("command line: --set '" + arg + "': index " + key + " is out of range (the sequence " +
                         norm + " has " + std::to_string(cur.size()) + " entries)");
      }
      norm += "[" + key + "]";
      if (last) {
        cur[k] = value;
      } else {
        YAML::Node next = cur[k];
        cur.reset(next);
      }
      continue;
    }
    if (!cur.IsMap() && !(cur.IsNull() && i > 0)) {
      throw InputError("command line: --set '" + arg + "': '" + (norm.empty() ? key : norm) +
                       "' is not a map of keys");
    }
    norm = joinPath(norm, key);
    if (last) {
      cur[key] = value;
    } else {
      if (!cur[key] || cur[key].IsNull()) cur[key] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[key];
      cur.reset(next);
    }
  }
  src.overrides[norm] = "--set " + arg;
}

// ---- sections --------------------------------------------------------------------------

void readVehicle(MapReader& top, const fs::path& scenario_dir, Scenario& s) {
  YAML::Node n = top.get("vehicle");
  if (!n) return;  // built-in defaults
  const YamlSource& src = top.source();
  if (!n.IsScalar() && !n.IsMap()) {
    failAt(n, "vehicle", src, "expected a vehicle file path or a map of vehicle keys (optionally with 'file')");
  }
  std::unique_ptr<MapReader> inline_reader;
  if (n.IsMap()) inline_reader = std::make_unique<MapReader>(n, "vehicle", src);
  // (yaml-cpp: assigning an absent node to an existing Node throws, so pick the node in one go.)
  const YAML::Node file_node = n.IsScalar() ? n : inline_reader->get("file");
  if (file_node) {
    const std::string rel = readString(file_node, "vehicle.file", src);
    const fs::path vpath = fs::path(rel).is_absolute() ? fs::path(rel) : scenario_dir / rel;
    std::error_code ec;
    if (!fs::is_regular_file(vpath, ec)) {
      failAt(file_node, n.IsScalar() ? "vehicle" : "vehicle.file", src,
             "vehicle file '" + vpath.string() + "' does not exist or is not a file");
    }
    YamlSource vsrc;
    vsrc.file = vpath.string();
    YAML::Node vroot = loadYamlFile(vsrc.file);
    MapReader vr(vroot, "", vsrc);
    applyVehicleYaml(vr, s.vehicle);
    vr.finish();
  }
  if (inline_reader) {
    applyVehicleYaml(*inline_reader, s.vehicle);
    inline_reader->finish();
  }
}

void readActuators(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("actuators");
  if (!n) return;
  MapReader r(n, "actuators", top.source());
  r.boolean("ideal", s.ideal_actuators);
  if (YAML::Node sn = r.get("servo")) {
    MapReader sr(sn, r.childPath("servo"), top.source());
    applyServoModelYaml(sr, s.vehicle.servo);
    sr.finish();
  }
  if (YAML::Node rn = r.get("rotor")) {
    MapReader rr(rn, r.childPath("rotor"), top.source());
    applyRotorModelYaml(rr, s.vehicle.rotor);
    rr.finish();
  }
  r.finish();
}

void readEnvironment(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("environment");
  if (!n) return;
  MapReader r(n, "environment", top.source());
  r.vec3("gravity", s.gravity_W);
  r.finish();
}

Eigen::Matrix3d readAttitude(MapReader& r);

void readInitial(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("initial_state");
  if (!n) return;
  MapReader r(n, "initial_state", top.source());
  r.vec3("position", s.initial.p_W);
  r.vec3("velocity", s.initial.v_W);
  r.vec3("angular_velocity", s.initial.w_B);
  s.initial.q_WB = Eigen::Quaterniond(readAttitude(r));
  r.finish();
}

void readCommandFields(MapReader& r, const Scenario& s, ActuatorCommand& cmd, bool first) {
  const YamlSource& src = r.source();
  const ServoParams& sv = s.vehicle.servo;
  const RotorParams& ro = s.vehicle.rotor;
  auto angles = [&](const char* key, Vector4& out, double lo, double hi) {
    YAML::Node n = first ? r.require(key) : r.get(key);
    if (!n) return;
    out = readVector(n, r.childPath(key), src, 4);
    for (int i = 0; i < 4; ++i) {
      if (out[i] < lo || out[i] > hi) {
        failAt(n[i], r.childPath(key) + "[" + std::to_string(i) + "]", src,
               "angle " + fmt::format("{}", out[i]) + " rad is outside the servo range [" + fmt::format("{}", lo) +
                   ", " + fmt::format("{}", hi) + "] rad");
      }
    }
  };
  angles("alpha", cmd.alpha, sv.alpha_min, sv.alpha_max);
  angles("beta", cmd.beta, sv.beta_min, sv.beta_max);
  YAML::Node on = first ? r.require("omega") : r.get("omega");
  if (on) {
    const Eigen::VectorXd w = readVectorOneOf(on, r.childPath("omega"), src, {4, 8});
    for (int i = 0; i < w.size(); ++i) {
      if (w[i] < ro.speed_min || w[i] > ro.speed_max) {
        failAt(on[i], r.childPath("omega") + "[" + std::to_string(i) + "]", src,
               "rotor speed " + fmt::format("{}", w[i]) + " rad/s is outside [speed_min, speed_max] = [" +
                   fmt::format("{}", ro.speed_min) + ", " + fmt::format("{}", ro.speed_max) + "] rad/s");
      }
    }
    for (int j = 0; j < 8; ++j) cmd.omega[j] = w.size() == 4 ? w[j / 2] : w[j];
  }
}

Eigen::Vector3d readGain(const YAML::Node& n, const std::string& path, const YamlSource& src) {
  Eigen::Vector3d g;
  if (n.IsScalar()) {
    g.setConstant(readPositive(n, path, src));
  } else {
    g = readVec3(n, path, src);
    for (int i = 0; i < 3; ++i) {
      if (!(g[i] > 0.0)) failAt(n[i], path + "[" + std::to_string(i) + "]", src, "expected a gain > 0");
    }
  }
  return g;
}

Eigen::Matrix3d readAttitude(MapReader& r) {
  YAML::Node qn = r.get("quaternion");
  YAML::Node en = r.get("rpy");
  const YamlSource& src = r.source();
  if (qn && en) failAt(r.node(), r.path(), src, "give either 'quaternion' or 'rpy', not both");
  if (qn) {
    const Eigen::Vector4d q = readVector(qn, r.childPath("quaternion"), src, 4);
    if (std::abs(q.norm() - 1.0) > 1e-6) {
      failAt(qn, r.childPath("quaternion"), src,
             "expected a unit quaternion [w, x, y, z] (norm within 1e-6 of 1), got norm " + fmt::format("{}", q.norm()));
    }
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  }
  if (en) {
    const Eigen::Vector3d rpy = readVec3(en, r.childPath("rpy"), src);
    return (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  return Eigen::Matrix3d::Identity();
}

void readGeometric(MapReader& r, Scenario& s) {
  const YamlSource& src = r.source();
  s.mode = Scenario::ControlMode::kGeometric;
  if (YAML::Node g = r.get("gains")) {
    MapReader gr(g, r.childPath("gains"), src);
    if (YAML::Node n = gr.get("kp")) s.gains.kp = readGain(n, gr.childPath("kp"), src);
    if (YAML::Node n = gr.get("kv")) s.gains.kv = readGain(n, gr.childPath("kv"), src);
    if (YAML::Node n = gr.get("kR")) s.gains.kR = readGain(n, gr.childPath("kR"), src);
    if (YAML::Node n = gr.get("kw")) s.gains.kw = readGain(n, gr.childPath("kw"), src);
    gr.finish();
  }
}

void readAllocator(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("allocator");
  if (!n) return;
  const YamlSource& src = top.source();
  if (s.mode != Scenario::ControlMode::kGeometric) {
    failAt(n, "allocator", src, "the allocator applies to controller.type: geometric only");
  }
  MapReader r(n, "allocator", src);
  r.boolean("closed_form", s.allocator.use_closed_form);
  if (YAML::Node m = r.get("saturation")) {
    s.allocator.saturation = readChoice(m, r.childPath("saturation"), src, {"keep_torque", "scale_wrench"}) ==
                                     "keep_torque"
                                 ? SaturationStrategy::kKeepTorque
                                 : SaturationStrategy::kScaleWrench;
  }
  if (YAML::Node g = r.get("gimbal_lock")) {
    MapReader gr(g, r.childPath("gimbal_lock"), src);
    gr.boolean("hybrid", s.allocator.gimbal_lock_hybrid);
    gr.positive("blend_start", s.allocator.blend_start);
    gr.positive("blend_full", s.allocator.blend_full);
    gr.positive("penalty", s.allocator.lock_penalty);
    gr.finish();
    if (!(s.allocator.blend_start < s.allocator.blend_full) || s.allocator.blend_full > M_PI / 2) {
      failAt(g, gr.path(), src, "expected 0 < blend_start < blend_full <= pi/2 rad");
    }
  }
  r.finish();
}

void readTrajectory(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("trajectory");
  const YamlSource& src = top.source();
  if (s.mode != Scenario::ControlMode::kGeometric) {
    if (n) failAt(n, "trajectory", src, "a trajectory needs controller.type: geometric");
    return;
  }
  if (!n) failAt(top.node(), "", src, "missing required key 'trajectory' (controller.type: geometric)");
  MapReader r(n, "trajectory", src);
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src, {"setpoints", "poses", "constant_rate"});
  s.trajectory.type = type == "setpoints" ? Trajectory::Type::kSetpoints
                      : type == "poses"   ? Trajectory::Type::kPoses
                                          : Trajectory::Type::kConstantRate;
  YAML::Node pts = r.require("points");
  const std::string ppath = r.childPath("points");
  if (!pts.IsSequence() || pts.size() == 0) failAt(pts, ppath, src, "expected a non-empty sequence of {t, position, rpy|quaternion}");
  for (std::size_t i = 0; i < pts.size(); ++i) {
    MapReader pr(pts[i], ppath + "[" + std::to_string(i) + "]", src);
    Pose p;
    p.t = readNonNegative(pr.require("t"), pr.childPath("t"), src);
    if (i > 0 && !(p.t > s.trajectory.poses.back().t)) {
      failAt(pts[i]["t"], pr.childPath("t"), src, "times must increase strictly from point to point");
    }
    p.p_W = readVec3(pr.require("position"), pr.childPath("position"), src);
    p.R_WD = readAttitude(pr);
    pr.finish();
    s.trajectory.poses.push_back(p);
  }
  if (s.trajectory.type == Trajectory::Type::kConstantRate) {
    s.trajectory.rate_D = readVec3(r.require("rate"), r.childPath("rate"), src);
    if (pts.size() != 1) failAt(pts, ppath, src, "constant_rate takes exactly one point (the start pose)");
  } else {
    r.allow("rate");
    if (r.get("rate")) failAt(r.get("rate"), r.childPath("rate"), src, "'rate' applies to type: constant_rate only");
  }
  r.finish();
}

void readController(MapReader& top, Scenario& s) {
  const YamlSource& src = top.source();
  YAML::Node n = top.require("controller");
  MapReader r(n, "controller", src);
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src, {"open_loop", "geometric"});
  r.positive("rate", s.control_rate);
  if (type == "geometric") {
    readGeometric(r, s);
    for (const char* k : {"interpolation", "schedule"}) {
      if (YAML::Node x = r.get(k)) failAt(x, r.childPath(k), src, "applies to controller.type: open_loop only");
    }
    r.finish();
    return;
  }
  if (YAML::Node g = r.get("gains")) failAt(g, r.childPath("gains"), src, "applies to controller.type: geometric only");
  if (YAML::Node in = r.get("interpolation")) {
    s.schedule.interpolation = readChoice(in, r.childPath("interpolation"), src, {"step", "linear"}) == "step"
                                   ? OpenLoopSchedule::Interpolation::kStep
                                   : OpenLoopSchedule::Interpolation::kLinear;
  }
  YAML::Node sched = r.require("schedule");
  const std::string spath = r.childPath("schedule");
  if (!sched.IsSequence() || sched.size() == 0) {
    failAt(sched, spath, src, "expected a non-empty sequence of {t, alpha, beta, omega} points");
  }
  ActuatorCommand prev;
  for (std::size_t i = 0; i < sched.size(); ++i) {
    const std::string ppath = spath + "[" + std::to_string(i) + "]";
    MapReader pr(sched[i], ppath, src);
    OpenLoopSchedule::Point p;
    p.t = readNonNegative(pr.require("t"), pr.childPath("t"), src);
    if (i == 0 && p.t != 0.0) failAt(sched[i]["t"], pr.childPath("t"), src, "the first point must be at t = 0");
    if (i > 0 && !(p.t > s.schedule.points.back().t)) {
      failAt(sched[i]["t"], pr.childPath("t"), src, "times must increase strictly from point to point");
    }
    p.cmd = prev;
    readCommandFields(pr, s, p.cmd, i == 0);
    pr.finish();
    prev = p.cmd;
    s.schedule.points.push_back(p);
  }
  r.finish();
}

void readIntegrator(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("integrator");
  if (!n) return;
  const YamlSource& src = top.source();
  MapReader r(n, "integrator", src);
  if (YAML::Node m = r.get("method")) {
    const std::string name =
        readChoice(m, r.childPath("method"), src, {"cvode_adams", "cvode_bdf", "arkode_erk", "rk4"});
    s.integrator.method = name == "cvode_adams"  ? IntegratorMethod::kCvodeAdams
                          : name == "cvode_bdf"  ? IntegratorMethod::kCvodeBdf
                          : name == "arkode_erk" ? IntegratorMethod::kArkodeErk
                                                 : IntegratorMethod::kRk4;
  }
  r.positive("rtol", s.integrator.rtol);
  r.positive("atol", s.integrator.atol);
  r.nonNegative("max_step", s.integrator.max_step);
  r.boolean("continue_history", s.integrator.continue_history);
  r.boolean("reuse_initial_step", s.integrator.reuse_initial_step);
  r.boolean("exact_actuators", s.integrator.exact_actuators);
  if (YAML::Node m = r.get("max_steps")) {
    const long long v = readInteger(m, r.childPath("max_steps"), src);
    if (v < 1 || v > 100000000) failAt(m, r.childPath("max_steps"), src, "expected an integer in [1, 1e8]");
    s.integrator.max_steps = static_cast<long>(v);
  }
  if (YAML::Node m = r.get("max_order")) {
    const long long v = readInteger(m, r.childPath("max_order"), src);
    const int limit = s.integrator.method == IntegratorMethod::kCvodeBdf ? 5 : 12;
    if (v < 0 || v > limit) {
      failAt(m, r.childPath("max_order"), src,
             "expected 0 (automatic) or an order in [1, " + std::to_string(limit) + "] for this method");
    }
    s.integrator.max_order = static_cast<int>(v);
  }
  if (YAML::Node m = r.get("substeps")) {
    const long long v = readInteger(m, r.childPath("substeps"), src);
    if (v < 1 || v > 100000) failAt(m, r.childPath("substeps"), src, "expected an integer in [1, 100000]");
    s.integrator.substeps = static_cast<int>(v);
  }
  if (s.integrator.rtol < 1e-14 || s.integrator.rtol > 1e-1) {
    failAt(r.get("rtol"), r.childPath("rtol"), src, "expected a relative tolerance in [1e-14, 0.1]");
  }
  r.finish();
}

void readOutput(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("output");
  if (!n) return;
  const YamlSource& src = top.source();
  MapReader r(n, "output", src);
  if (YAML::Node d = r.get("dir")) s.output.dir = readString(d, r.childPath("dir"), src);
  r.positive("log_rate", s.output.log_rate);
  r.boolean("csv", s.output.csv);
  if (YAML::Node w = r.get("writer_thread")) {
    const std::string path = r.childPath("writer_thread");
    if (w.IsScalar() && w.Scalar() == "auto") {  // quoted or not, as readChoice's strings
      s.output.writer_thread = OutputConfig::WriterThread::kAuto;
    } else if (const std::optional<bool> b = boolWord(w)) {
      s.output.writer_thread = *b ? OutputConfig::WriterThread::kOn : OutputConfig::WriterThread::kOff;
    } else {
      readChoice(w, path, src, {"auto", "true", "false"});  // fails, naming the choices
      // Only a quoted "true" or "false" gets here: a string, not a boolean.
      failAt(w, path, src, "expected auto, true or false, got the string '" + w.Scalar() + "' (write it unquoted)");
    }
  }
  r.finish();
}

void readLimits(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("limits");
  if (!n) return;
  MapReader r(n, "limits", top.source());
  r.positive("max_position", s.limits.max_position);
  r.positive("max_speed", s.limits.max_speed);
  r.positive("max_rate", s.limits.max_rate);
  r.positive("max_residual", s.limits.max_residual);
  r.finish();
}

void readExpect(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("expect");
  if (!n) return;
  const YamlSource& src = top.source();
  MapReader r(n, "expect", src);
  std::vector<std::string> names = openLoopMetricNames();
  if (s.mode == Scenario::ControlMode::kGeometric) {
    names.insert(names.end(), closedLoopMetricNames().begin(), closedLoopMetricNames().end());
  }
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string metric = it->first.Scalar();
    if (std::find(names.begin(), names.end(), metric) == names.end()) {
      const auto& cl = closedLoopMetricNames();
      if (std::find(cl.begin(), cl.end(), metric) != cl.end()) {
        failAt(it->first, r.childPath(metric), src, "this metric needs controller.type: geometric");
      }
      continue;  // finish() reports it
    }
    Expectation e;
    e.metric = metric;
    MapReader er(r.get(metric), r.childPath(metric), src);
    if (YAML::Node m = er.get("max")) {
      e.has_max = true;
      e.max = readNumber(m, er.childPath("max"), src);
    }
    if (YAML::Node m = er.get("min")) {
      e.has_min = true;
      e.min = readNumber(m, er.childPath("min"), src);
    }
    er.finish();
    if (!e.has_max && !e.has_min) failAt(r.get(metric), er.path(), src, "expected {max: VALUE} and/or {min: VALUE}");
    s.expect.push_back(e);
  }
  for (const auto& m : names) r.allow(m);
  r.finish();
}

bool validName(const std::string& name) {
  return !name.empty() && name.size() <= 128 && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                  c == '-' || c == '.';
         });
}

}  // namespace

const std::vector<std::string>& openLoopMetricNames() {
  static const std::vector<std::string> names = {"max_speed", "max_rate", "final_px", "final_py",
                                                 "final_pz",  "min_pz",   "max_pz"};
  return names;
}

const std::vector<std::string>& closedLoopMetricNames() {
  static const std::vector<std::string> names = {"max_psi",  "max_theta",   "rms_ep",       "max_ep",
                                                 "final_ep", "final_psi",   "final_theta",  "max_residual",
                                                 "saturated_fraction"};
  return names;
}

long Scenario::numTicks() const { return exactRatio(duration, 1.0 / control_rate); }
long Scenario::ticksPerLog() const { return exactRatio(control_rate, output.log_rate); }

Scenario loadScenario(const std::string& path, const std::vector<std::string>& sets) {
  YamlSource src;
  src.file = path;
  YAML::Node root = loadYamlFile(path);
  if (!root.IsMap()) failAt(root, "", src, "expected a scenario: a YAML map of sections (name, duration, ...)");
  for (const auto& arg : sets) applySet(root, arg, src);

  Scenario s;
  s.file = path;
  MapReader top(root, "", src);
  if (YAML::Node n = top.get("name")) {
    s.name = readString(n, "name", src);
    if (!validName(s.name)) {
      failAt(n, "name", src, "expected a name of letters, digits, '_', '-' or '.' (it names the output directory)");
    }
  } else {
    s.name = fs::path(path).stem().string();
    if (!validName(s.name)) s.name = "scenario";
  }
  if (YAML::Node n = top.get("description")) s.description = readString(n, "description", src);
  s.duration = readPositive(top.require("duration"), "duration", src);
  if (YAML::Node n = top.get("seed")) {
    const long long v = readInteger(n, "seed", src);
    if (v < 0) failAt(n, "seed", src, "expected an integer >= 0");
    s.seed = static_cast<std::uint64_t>(v);
  }
  const fs::path dir = fs::path(path).parent_path();
  readVehicle(top, dir, s);
  readActuators(top, s);
  validateVehicle(s.vehicle, locate(root["vehicle"] ? root["vehicle"] : root, "vehicle", src));
  readEnvironment(top, s);
  readInitial(top, s);
  readController(top, s);
  readAllocator(top, s);
  s.allocator.control_period = 1.0 / s.control_rate;
  readTrajectory(top, s);
  readIntegrator(top, s);
  readOutput(top, s);
  readLimits(top, s);
  readExpect(top, s);
  top.finish();

  // Cross-checks of timing.
  if (s.control_rate > 1e6) {
    failAt(root["controller"]["rate"], "controller.rate", src, "expected a control rate in (0, 1e6] Hz");
  }
  if (s.duration * s.control_rate > 1e11) {
    failAt(root["duration"], "duration", src, "the run would take more than 1e11 control ticks");
  }
  if (!isIntegerRatio(s.duration, 1.0 / s.control_rate)) {
    failAt(root["duration"], "duration", src,
           "the duration must be a whole number of control periods (controller.rate = " +
               fmt::format("{}", s.control_rate) + " Hz)");
  }
  if (s.output.log_rate > s.control_rate * (1 + kIntegerTol) || s.output.log_rate * s.duration < 1.0 - kIntegerTol ||
      !isIntegerRatio(s.control_rate, s.output.log_rate)) {
    const YAML::Node out = root["output"];
    const YAML::Node at = out && out.IsMap() && out["log_rate"] ? out["log_rate"] : out ? out : root;
    failAt(at, "output.log_rate", src,
           "the log rate must divide the control rate (" + fmt::format("{}", s.control_rate) +
               " Hz) a whole number of times and give at least one interval within the duration (log_rate >= 1 / "
               "duration)");
  }
  return s;
}

}  // namespace morpheus
