#include "morpheus/scenario/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include <fmt/format.h>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/export_yaml.hpp"
#include "morpheus/scenario/trajectory_yaml.hpp"
#include "morpheus/scenario/faults_yaml.hpp"
#include "morpheus/scenario/sensors_yaml.hpp"
#include "morpheus/scenario/wind_yaml.hpp"
#include "morpheus/scenario/world_yaml.hpp"
#include "morpheus/scenario/sweep_yaml.hpp"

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

// How often the data of `n` occurs in `tree`: more than once when YAML aliases share it.
int occurrences(const YAML::Node& tree, const YAML::Node& n, int depth = 0) {
  if (depth > 64) return 0;  // aliases cannot nest deeper in a scenario; guards a cycle
  int count = tree.is(n) ? 1 : 0;
  if (tree.IsMap()) {
    for (auto it = tree.begin(); it != tree.end(); ++it) count += occurrences(it->second, n, depth + 1);
  } else if (tree.IsSequence()) {
    for (auto it = tree.begin(); it != tree.end(); ++it) count += occurrences(*it, n, depth + 1);
  }
  return count;
}

// A new container whose children are new node objects on the same data (a shallow copy).
// yaml-cpp assigns into a node by re-pointing that node object, which an alias shares with its
// anchor; a copy's own node objects can be re-pointed alone.
YAML::Node shallowCopy(const YAML::Node& n) {
  if (n.IsMap()) {
    YAML::Node c(YAML::NodeType::Map);
    for (auto it = n.begin(); it != n.end(); ++it) c[it->first] = it->second;
    return c;
  }
  if (n.IsSequence()) {
    // c[i] = e appends a new node object sharing e's data (push_back would insert e's object).
    YAML::Node c(YAML::NodeType::Sequence);
    std::size_t i = 0;
    for (auto it = n.begin(); it != n.end(); ++it, ++i) {
      const YAML::Node& element = *it;
      c[i] = element;
    }
    return c;
  }
  return YAML::Clone(n);
}

// The schema entry of a dotted path without indices ("vehicle.rotor.inertia"), or nullptr.
const KeySpec* findSpec(const std::string& spec_path) {
  const std::string vehicle_prefix = "vehicle.";
  const bool vehicle = spec_path.rfind(vehicle_prefix, 0) == 0;
  const std::string path = vehicle ? spec_path.substr(vehicle_prefix.size()) : spec_path;
  for (const KeySpec& k : vehicle ? vehicleKeys() : scenarioKeys()) {
    if (k.path == path) return &k;
  }
  return nullptr;
}

// One --set: the path walked through the scenario tree, writing only the nodes it names.
class SetWriter {
 public:
  SetWriter(YAML::Node& root, std::string arg, YamlSource& src, const fs::path& scenario_dir)
      : root_(root), arg_(std::move(arg)), src_(src), dir_(scenario_dir) {}
  void apply();

 private:
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError("command line: --set '" + escapeInvalidUtf8(arg_) + "': " + message);
  }
  void step(const std::string& key, const std::string& next);
  void place(const std::string& key, const YAML::Node& value);
  YAML::Node defaultFor(const std::string& spec_path);
  void assign(const std::string& key, const YAML::Node& value, const std::string& norm);
  void markCreated() {
    if (created_.empty()) created_ = norm_;
  }

  YAML::Node& root_;
  std::string arg_;
  YamlSource& src_;
  fs::path dir_;
  // The walk: the parent of cur_ (to replace cur_ in), cur_ itself, and their paths.
  std::vector<YAML::Node> chain_;
  std::vector<std::string> keys_;
  std::string norm_, spec_path_, created_;
};

void SetWriter::apply() {
  if (firstInvalidUtf8(arg_)) fail("not valid UTF-8; expected UTF-8 text");
  const std::size_t eq = arg_.find('=');
  if (eq == std::string::npos || eq == 0) fail("expected PATH=VALUE, e.g. --set controller.rate=500");
  const std::vector<std::string> parts = splitPath(arg_.substr(0, eq));
  for (const auto& p : parts) {
    if (p.empty()) fail("empty component in the key path");
  }
  YAML::Node value;
  try {
    value = YAML::Load(arg_.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    fail("the value is not valid YAML: " + e.msg);
  }
  if (!value.IsDefined() || value.IsNull()) fail("empty value");
  // The vehicle given as a file path becomes {file: PATH} so that its keys can be overridden.
  if (parts[0] == "vehicle" && (parts.size() > 1 || value.IsMap()) && root_["vehicle"] &&
      root_["vehicle"].IsScalar()) {
    YAML::Node m(YAML::NodeType::Map);
    m["file"] = YAML::Clone(root_["vehicle"]);
    root_.remove("vehicle");
    root_["vehicle"] = m;
  }
  chain_ = {root_};
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) step(parts[i], parts[i + 1]);
  if (!created_.empty()) src_.overrides[created_] = "--set " + arg_;
  assign(parts.back(), value, norm_);
}

// Descend from the current container into `key` (not the last component: assign() writes that).
void SetWriter::step(const std::string& key, const std::string& next) {
  YAML::Node cur = chain_.back();
  const bool index = isIndex(key);
  if (cur.IsSequence()) {
    if (!index) fail("'" + norm_ + "' is a sequence: expected an index in [0, " + std::to_string(cur.size()) + ")");
    if (std::stoul(key) >= cur.size()) {
      fail("index " + key + " is out of range (the sequence " + norm_ + " has " + std::to_string(cur.size()) +
           " entries)");
    }
  } else if (!cur.IsMap()) {
    fail("'" + norm_ + "' is not a map of keys or a sequence");
  }
  norm_ = cur.IsSequence() ? norm_ + "[" + key + "]" : joinPath(norm_, key);
  if (!cur.IsSequence()) spec_path_ = joinPath(spec_path_, key);
  // (Never assign to `child`: assigning to a yaml-cpp handle re-points the node in the tree.)
  const YAML::Node child = cur.IsSequence() ? cur[std::stoul(key)] : cur[key];
  const bool next_index = isIndex(next);
  YAML::Node replacement;
  if (!child || child.IsNull()) {
    // Into a value the scenario does not write: its default (a list), or a new map.
    markCreated();
    replacement.reset(next_index ? defaultFor(spec_path_) : YAML::Node(YAML::NodeType::Map));
  } else if (child.IsScalar() && next_index) {
    // A gain written as one number: the same value on each of its 3 axes.
    const KeySpec* spec = findSpec(spec_path_);
    if (spec == nullptr || spec->kind != KeySpec::Kind::kVector) fail("'" + norm_ + "' is a number, not a sequence");
    markCreated();
    replacement.reset(YAML::Node(YAML::NodeType::Sequence));
    for (int i = 0; i < 3; ++i) replacement.push_back(YAML::Clone(child));
  } else if (occurrences(root_, child) > 1) {
    replacement.reset(shallowCopy(child));  // an alias: write into a copy, not into what it shares
  } else {
    chain_.push_back(child);
    keys_.push_back(key);
    return;
  }
  place(key, replacement);
  chain_.push_back(cur.IsSequence() ? chain_.back()[std::stoul(key)] : chain_.back()[key]);
  keys_.push_back(key);
}

// Put `value` at `key` of the current container, touching no node object that an alias shares.
void SetWriter::place(const std::string& key, const YAML::Node& value) {
  YAML::Node cur = chain_.back();
  if (cur.IsMap()) {
    cur.remove(key);  // a new entry: the old entry's node object may be an alias's too
    cur[key] = value;
    return;
  }
  // A sequence: replace it by a copy with new element handles, in its own parent.
  YAML::Node copy = shallowCopy(cur);
  copy[std::stoul(key)] = value;
  chain_.pop_back();
  const std::string own_key = keys_.back();
  keys_.pop_back();
  place(own_key, copy);
  chain_.push_back(chain_.back().IsSequence() ? chain_.back()[std::stoul(own_key)] : chain_.back()[own_key]);
  keys_.push_back(own_key);
}

// Write the last component: a map value merges key by key into an existing map.
void SetWriter::assign(const std::string& key, const YAML::Node& value, const std::string& norm) {
  YAML::Node cur = chain_.back();
  const bool seq = cur.IsSequence();
  if (seq && (!isIndex(key) || std::stoul(key) >= cur.size())) {
    fail(!isIndex(key) ? "'" + norm + "' is a sequence: expected an index"
                       : "index " + key + " is out of range (the sequence " + norm + " has " +
                             std::to_string(cur.size()) + " entries)");
  }
  if (!seq && !cur.IsMap()) fail("'" + norm + "' is not a map of keys or a sequence");
  const std::string path = seq ? norm + "[" + key + "]" : joinPath(norm, key);
  const YAML::Node existing = seq ? cur[std::stoul(key)] : cur[key];
  // A map of another `type` (an attitude switched from look_at to fixed) replaces the map: the old
  // type's keys (target, surface, ...) belong to it, not to the new one.
  const bool retyped = value.IsMap() && existing && existing.IsMap() && value["type"] && existing["type"] &&
                       value["type"].IsScalar() && existing["type"].IsScalar() &&
                       value["type"].Scalar() != existing["type"].Scalar();
  if (value.IsMap() && existing && existing.IsMap() && !retyped) {
    YAML::Node target = occurrences(root_, existing) > 1 ? shallowCopy(existing) : existing;
    if (!target.is(existing)) place(key, target);
    chain_.push_back(seq ? chain_.back()[std::stoul(key)] : chain_.back()[key]);
    keys_.push_back(key);
    for (auto it = value.begin(); it != value.end(); ++it) assign(it->first.Scalar(), it->second, path);
    chain_.pop_back();
    keys_.pop_back();
    return;
  }
  if (existing && occurrences(root_, existing) > 1) {
    place(key, value);  // an alias: a new node here, the anchor's value unchanged
  } else if (seq) {
    cur[std::stoul(key)] = value;
  } else {
    cur[key] = value;
  }
  src_.overrides[path] = "--set " + arg_;
}

// The default list at spec_path: the vehicle file's value when the vehicle comes from a file,
// else the schema's default.
YAML::Node SetWriter::defaultFor(const std::string& spec_path) {
  const std::string vehicle_prefix = "vehicle.";
  if (spec_path.rfind(vehicle_prefix, 0) == 0) {
    const YAML::Node v = root_["vehicle"];
    if (v && v.IsMap() && v["file"] && v["file"].IsScalar()) {
      try {
        const fs::path rel = v["file"].Scalar();
        YAML::Node node = loadYamlFile((rel.is_absolute() ? rel : dir_ / rel).string());
        for (const std::string& part : splitPath(spec_path.substr(vehicle_prefix.size()))) {
          node.reset(node.IsMap() ? YAML::Node(node[part]) : YAML::Node());  // reset: rebinds, writes nothing
          if (!node) break;
        }
        if (node && node.IsSequence()) return YAML::Clone(node);
      } catch (const InputError&) {
        // readVehicle reports the file's problem; here the built-in default stands in.
      }
    }
  }
  const KeySpec* spec = findSpec(spec_path);
  if (spec == nullptr || spec->default_text.empty() || spec->default_text[0] != '[') {
    fail("'" + norm_ + "' has no default sequence to index into; give its whole value");
  }
  return YAML::Load(spec->default_text);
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
    s.vehicle_file = vsrc.file;
    YAML::Node vroot = loadYamlFile(vsrc.file);
    MapReader vr(vroot, "", vsrc);
    applyVehicleYaml(vr, s.vehicle);
    readVehicleSensors(vr, s);
    vr.finish();
  }
  if (inline_reader) {
    applyVehicleYaml(*inline_reader, s.vehicle);
    readVehicleSensors(*inline_reader, s);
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
  r.ranged("gravity", s.gravity_W, scenarioKey("environment.gravity"));
  readWind(r, s);
  r.finish();
}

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
               "angle " + formatNumber(out[i]) + " rad is outside the servo range [" + formatNumber(lo) + ", " +
                   formatNumber(hi) + "] rad");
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
               "rotor speed " + formatNumber(w[i]) + " rad/s is outside [speed_min, speed_max] = [" +
                   formatNumber(ro.speed_min) + ", " + formatNumber(ro.speed_max) + "] rad/s");
      }
    }
    for (int j = 0; j < 8; ++j) cmd.omega[j] = w.size() == 4 ? w[j / 2] : w[j];
  }
}

Eigen::Vector3d readGain(const YAML::Node& n, const std::string& path, const YamlSource& src, const KeySpec& spec) {
  if (n.IsScalar()) return Eigen::Vector3d::Constant(readInRange(n, path, src, spec));
  return readVectorInRange(n, path, src, 3, spec);
}

void readGeometric(MapReader& r, Scenario& s) {
  const YamlSource& src = r.source();
  s.mode = Scenario::ControlMode::kGeometric;
  if (YAML::Node g = r.get("gains")) {
    MapReader gr(g, r.childPath("gains"), src);
    const std::pair<const char*, Eigen::Vector3d*> gains[] = {
        {"kp", &s.gains.kp}, {"kv", &s.gains.kv}, {"kR", &s.gains.kR}, {"kw", &s.gains.kw}};
    for (const auto& [name, value] : gains) {
      if (YAML::Node n = gr.get(name)) *value = readGain(n, gr.childPath(name), src, scenarioKey(gr.childPath(name)));
    }
    gr.finish();
  }
  r.boolean("contact_moment", s.gains.contact_moment);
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
    gr.ranged("blend_start", s.allocator.blend_start, scenarioKey("allocator.gimbal_lock.blend_start"));
    gr.ranged("blend_full", s.allocator.blend_full, scenarioKey("allocator.gimbal_lock.blend_full"));
    gr.ranged("penalty", s.allocator.lock_penalty, scenarioKey("allocator.gimbal_lock.penalty"));
    gr.finish();
    if (!(s.allocator.blend_start < s.allocator.blend_full)) {  // each is within (0, pi/2] by its range
      failAt(g, gr.path(), src, "expected 0 < blend_start < blend_full <= pi/2 rad");
    }
  }
  if (YAML::Node g = r.get("seam")) {
    MapReader gr(g, r.childPath("seam"), src);
    gr.boolean("guard", s.allocator.seam_guard);
    gr.ranged("margin", s.allocator.seam_margin, scenarioKey("allocator.seam.margin"));
    gr.finish();
  }
  r.finish();
}

void readController(MapReader& top, Scenario& s) {
  const YamlSource& src = top.source();
  YAML::Node n = top.require("controller");
  MapReader r(n, "controller", src);
  const std::string type = readChoice(r.require("type"), r.childPath("type"), src, {"open_loop", "geometric"});
  r.ranged("rate", s.control_rate, scenarioKey("controller.rate"));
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
  r.ranged("rtol", s.integrator.rtol, scenarioKey("integrator.rtol"));
  r.ranged("atol", s.integrator.atol, scenarioKey("integrator.atol"));
  r.ranged("max_step", s.integrator.max_step, scenarioKey("integrator.max_step"));  // CVODE divides by it
  r.boolean("continue_history", s.integrator.continue_history);
  r.boolean("reuse_initial_step", s.integrator.reuse_initial_step);
  r.boolean("exact_actuators", s.integrator.exact_actuators);
  if (YAML::Node m = r.get("max_steps")) {
    s.integrator.max_steps = static_cast<long>(readIntegerInRange(m, r.childPath("max_steps"), src, scenarioKey("integrator.max_steps")));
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
    s.integrator.substeps = static_cast<int>(readIntegerInRange(m, r.childPath("substeps"), src, scenarioKey("integrator.substeps")));
  }
  r.finish();
}

void readOutput(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("output");
  if (!n) return;
  const YamlSource& src = top.source();
  MapReader r(n, "output", src);
  if (YAML::Node d = r.get("dir")) s.output.dir = readString(d, r.childPath("dir"), src);
  r.ranged("log_rate", s.output.log_rate, scenarioKey("output.log_rate"));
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
  readExportKeys(r, s);
  r.finish();
}

void readLimits(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("limits");
  if (!n) return;
  MapReader r(n, "limits", top.source());
  const std::pair<const char*, double*> bounds[] = {{"max_position", &s.limits.max_position},
                                                    {"max_speed", &s.limits.max_speed},
                                                    {"max_rate", &s.limits.max_rate},
                                                    {"max_residual", &s.limits.max_residual}};
  for (const auto& [name, value] : bounds) r.ranged(name, *value, scenarioKey(r.childPath(name)));
  r.finish();
}

// The metrics this scenario computes (what `expect` may name).
std::vector<std::string> metricNames(const Scenario& s) {
  std::vector<std::string> names = openLoopMetricNames();
  auto add = [&](const std::vector<std::string>& more) { names.insert(names.end(), more.begin(), more.end()); };
  if (s.mode == Scenario::ControlMode::kGeometric) add(closedLoopMetricNames());
  if (!s.world.empty()) add(worldMetricNames());
  if (s.vehicle.tool.contact.enabled) add(contactMetricNames());
  if (s.vehicle.camera.enabled) add(cameraMetricNames());
  return names;
}

// Why a known metric is not computed here ("" when it is).
std::string metricNeeds(const std::string& metric) {
  auto in = [&](const std::vector<std::string>& v) { return std::find(v.begin(), v.end(), metric) != v.end(); };
  if (in(closedLoopMetricNames())) return "this metric needs controller.type: geometric";
  if (in(worldMetricNames())) return "this metric needs a non-empty `world`";
  if (in(contactMetricNames())) return "this metric needs the vehicle's tool (`tool.enabled: true`)";
  if (in(cameraMetricNames())) return "this metric needs the vehicle's camera (`camera.enabled: true`)";
  return "";
}

// {from: t0, to: t1}: 0 <= from < to <= duration (either may be left out: 0, duration).
void readWindow(MapReader& er, const Scenario& s, Expectation& e) {
  const YamlSource& src = er.source();
  const YAML::Node fn = er.get("from"), tn = er.get("to");
  if (!fn && !tn) return;
  e.windowed = true;
  e.from = fn ? readNumber(fn, er.childPath("from"), src) : 0.0;
  e.to = tn ? readNumber(tn, er.childPath("to"), src) : s.duration;
  if (e.from < 0.0) failAt(fn, er.childPath("from"), src, "expected from >= 0 s, got " + formatNumber(e.from));
  if (e.to > s.duration) {
    failAt(tn, er.childPath("to"), src,
           "expected to <= duration (" + formatNumber(s.duration) + " s), got " + formatNumber(e.to));
  }
  if (!(e.from < e.to)) {
    failAt(tn ? tn : fn, er.childPath(tn ? "to" : "from"), src,
           "expected from < to, got from = " + formatNumber(e.from) + " s, to = " + formatNumber(e.to) + " s");
  }
}

// expect.status: `ok` (the default) or `collision`, which needs a world that stops the run on one.
void readExpectedStatus(MapReader& r, Scenario& s) {
  const YAML::Node n = r.get("status");
  if (!n) return;
  const YamlSource& src = r.source();
  const std::string status = readChoice(n, r.childPath("status"), src, {"ok", "collision"});
  if (status == "collision" && (s.world.empty() || !s.world.stop_on_collision)) {
    failAt(n, r.childPath("status"), src,
           "expect.status collision needs a non-empty `world` with world.stop_on_collision true (the run stops at "
           "the collision)");
  }
  s.expect_status = status == "collision" ? ExpectedStatus::kCollision : ExpectedStatus::kOk;
}

void readExpect(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("expect");
  if (!n) return;
  const YamlSource& src = top.source();
  MapReader r(n, "expect", src);
  if (!n.IsMap()) failAt(n, "expect", src, "expected a map of metric names to {max, min, from, to}, and `status`");
  readExpectedStatus(r, s);
  const std::vector<std::string> names = metricNames(s);
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string metric = it->first.Scalar();
    if (metric == "status") continue;
    if (std::find(names.begin(), names.end(), metric) == names.end()) {
      const std::string needs = metricNeeds(metric);
      if (!needs.empty()) failAt(it->first, r.childPath(metric), src, needs);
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
    readWindow(er, s, e);
    er.finish();
    if (!e.has_max && !e.has_min) {
      failAt(r.get(metric), er.path(), src, "expected {max: VALUE} and/or {min: VALUE} (and optionally {from, to})");
    }
    s.expect.push_back(e);
  }
  for (const auto& m : names) r.allow(m);
  r.finish();
}

// A vehicle file given where a scenario belongs: its top-level keys are the vehicle table's (mass,
// inertia, ...) and none is a scenario's own. Say what the file is instead of "missing duration".
void rejectVehicleFile(const YAML::Node& root, const YamlSource& src) {
  std::set<std::string> vehicle, scenario;
  for (const KeySpec& k : vehicleKeys()) vehicle.insert(k.path.substr(0, k.path.find_first_of(".[")));
  for (const KeySpec& k : scenarioKeys()) scenario.insert(k.path.substr(0, k.path.find_first_of(".[")));
  std::string found;
  for (const auto& kv : root) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (k == "name" || k == "description") continue;
    if (scenario.count(k) && !vehicle.count(k)) return;  // a scenario without its duration
    if (vehicle.count(k) && found.size() < 40) found += (found.empty() ? "`" : ", `") + k + "`";
  }
  if (found.empty()) return;
  failAt(root, "", src,
         "this is a vehicle file (its keys " + found +
             " are vehicle keys), not a scenario: name it in a scenario (`vehicle: " + fs::path(src.file).filename().string() +
             "`, with duration, controller, ...), or give it to `morpheus-sim envelope`");
}

}  // namespace

std::string Expectation::reportedName() const {
  return windowed ? metric + "[" + formatNumber(from) + "," + formatNumber(to) + "]" : metric;
}

namespace {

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
                                                 "saturated_fraction", "seam_transits"};
  return names;
}

const std::vector<std::string>& worldMetricNames() {
  static const std::vector<std::string> names = {"min_clearance", "collisions"};
  return names;
}

const std::vector<std::string>& contactMetricNames() {
  static const std::vector<std::string> names = {"contact_fraction", "max_normal_force", "min_normal_force",
                                                 "mean_normal_force", "max_penetration"};
  return names;
}

const std::vector<std::string>& cameraMetricNames() {
  static const std::vector<std::string> names = {"max_cam_err", "in_view_fraction"};
  return names;
}

namespace {

std::string gainText(const Eigen::Vector3d& g) {
  return g.minCoeff() == g.maxCoeff() ? formatNumber(g[0]) : schema::vectorText(g.data(), 3);
}

// The table in README order, in sections (each a function of its own).
std::vector<KeySpec> topAndStateKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const Scenario d;
  const double inf = INFINITY;
  return {
      plain(K::kString, "name", "string of `[A-Za-z0-9_.-]`, at most 128", "the file's stem (`scenario` if the stem is not such a name)",
            "names the output directory `out/<name>`"),
      plain(K::kString, "description", "string", "\"\"", "recorded in summary.json"),
      required(number("duration", 1e-6, 1e9, "s", 0.0,
                      "a whole number of control periods, at most 1e11 ticks")),
      integer("seed", 0.0, 18446744073709551615.0, 0.0, "seeds the turbulence (`environment.wind.turbulence`); recorded in the summary"),
      plain(K::kMap, "vehicle", "path, or map", "built-in defaults",
            "a vehicle file, or a map of vehicle-file keys (Vehicle file, below) with an optional `file:` whose "
            "contents it overrides key by key"),
      plain(K::kString, "vehicle.file", "path", "",
            "the vehicle file; a relative path is relative to the scenario file's folder"),
      plain(K::kBool, "actuators.ideal", "bool", "false",
            "true: servos and rotors follow their commands instantly at each tick; the body takes up the "
            "impulse -dh of each jump of the rotors' angular momentum h_B (w_B jumps by -J^-1 dh, the limit of the "
            "lags as their time constants go to 0), so total angular momentum is continuous "
            "(`lib/morpheus/model/dynamics.hpp`); in closed loop both rotors of an arm run at one speed and h_B = 0"),
      plain(K::kMap, "actuators.servo", "map", "the vehicle's",
            "override the vehicle's `servo.response`, `servo.time_constant`, `servo.natural_frequency`, "
            "`servo.damping` (ranges as in the vehicle table)"),
      plain(K::kMap, "actuators.rotor", "map", "the vehicle's", "override the vehicle's `rotor.time_constant`"),
      vector("environment.gravity", "[3] numbers", -1e3, 1e3, "m/s^2", vectorText(d.gravity_W.data(), 3),
             "gravitational acceleration in W"),
      vector("initial_state.position", "[3] numbers", -inf, inf, "m", vectorText(d.initial.p_W.data(), 3), "p_W"),
      vector("initial_state.velocity", "[3] numbers", -inf, inf, "m/s", vectorText(d.initial.v_W.data(), 3), "v_W"),
      vector("initial_state.quaternion", "[w, x, y, z]", -inf, inf, "", "[1, 0, 0, 0]",
             "q_WB, unit norm within 1e-6"),
      plain(K::kVector, "initial_state.rpy", "[3] numbers, rad", "",
            "instead of `quaternion`: R_WB = R_z(yaw) R_y(pitch) R_x(roll). Every `rpy` (here, in trajectories, "
            "in the world) is in radians with each |angle| <= 2 pi: a larger one looks like degrees and is an error"),
      vector("initial_state.angular_velocity", "[3] numbers", -inf, inf, "rad/s",
             vectorText(d.initial.w_B.data(), 3), "w_B, in B"),
  };
}

std::vector<KeySpec> controllerKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const Scenario d;
  return {
      plain(K::kChoice, "controller.type", "`open_loop` or `geometric`", "required",
            "`open_loop`: actuator commands from `schedule`; `geometric`: the closed loop (Closed loop, below)"),
      number("controller.rate", 1e-3, 1e6, "Hz", d.control_rate,
             "control rate; commands are held between ticks (zero-order hold)"),
      openBelow(vector("controller.gains.kp", "number or [3] numbers", 0.0, 1e9, "N/m", gainText(d.gains.kp),
                       "geometric: position gain per world axis (diagonal)")),
      openBelow(vector("controller.gains.kv", "number or [3] numbers", 0.0, 1e9, "N s/m", gainText(d.gains.kv),
                       "geometric: velocity gain per world axis")),
      openBelow(vector("controller.gains.kR", "number or [3] numbers", 0.0, 1e9, "N m", gainText(d.gains.kR),
                       "geometric: attitude gain per body axis")),
      openBelow(vector("controller.gains.kw", "number or [3] numbers", 0.0, 1e9, "N m s", gainText(d.gains.kw),
                       "geometric: angular-rate gain per body axis")),
      plain(K::kBool, "controller.contact_moment", "bool", d.gains.contact_moment ? "true" : "false",
            "geometric: feed forward the expected contact's moment about the centre of mass while pressing "
            "(docs/control.md, Pressing)"),
      plain(K::kChoice, "controller.interpolation", "`step` or `linear`", "step",
            "open_loop: `step`: a point's command holds until the next point; `linear`: interpolated, sampled at "
            "every tick"),
      plain(K::kList, "controller.schedule", "list of points", "required (open_loop)",
            "`{t, alpha, beta, omega}`; `t` in s from 0, strictly increasing; `alpha`, `beta`: [4] rad per arm, "
            "within the servo ranges; `omega`: [4] rad/s (both rotors of each arm) or [8] (arm 1 upper, arm 1 "
            "lower, arm 2 upper, ...), within [speed_min, speed_max]. The first point needs all three; later "
            "points may omit any, which then holds its previous value. The actuators start at the first point's "
            "command"),
  };
}

std::vector<KeySpec> allocatorKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const Scenario d;
  return {
      plain(K::kBool, "allocator.closed_form", "bool", d.allocator.use_closed_form ? "true" : "false",
            "use the paper's closed form where it is exact (symmetric layout, lz = 0); otherwise the pseudo-inverse"),
      plain(K::kChoice, "allocator.saturation", "`keep_torque` or `scale_wrench`", "keep_torque",
            "when an arm would exceed 2 c_t speed_max^2: keep the torque and scale the force (if the torque alone "
            "is infeasible, scale it and drop the force), or scale the whole wrench"),
      plain(K::kBool, "allocator.gimbal_lock.hybrid", "bool", d.allocator.gimbal_lock_hybrid ? "true" : "false",
            "near |beta| = pi/2: yaw by differential thrust along y_B and limit the alpha command step"),
      note(openBelow(number("allocator.gimbal_lock.blend_start", 0.0, M_PI / 2, "rad", d.allocator.blend_start,
                            "|beta| where the hybrid starts to blend in (70 deg); below blend_full")),
           "(0, pi/2] rad"),
      note(openBelow(number("allocator.gimbal_lock.blend_full", 0.0, M_PI / 2, "rad", d.allocator.blend_full,
                            "|beta| where the hybrid is complete (85 deg)")),
           "(0, pi/2] rad"),
      number("allocator.gimbal_lock.penalty", 1.0, 1e8, "", d.allocator.lock_penalty,
             "weight on a locked arm's x thrust component"),
      plain(K::kBool, "allocator.seam.guard", "bool", d.allocator.seam_guard ? "true" : "false",
            "at the ends of the alpha range (upside down with the default ranges): hold arms on their side with "
            "redistribution, preferred ends, one-arm transits with the thrust off (`docs/control.md`, \"The alpha "
            "seam\"); false: the nearest in-range IK solution, which may command a full sweep"),
      note(openBelow(number("allocator.seam.margin", 0.0, 1.0, "rad", d.allocator.seam_margin,
                            "an arm whose alpha command is this close to a range end is held on its side")),
           "(0, 1] rad"),
  };
}

std::vector<KeySpec> integratorKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const Scenario d;
  return {
      plain(K::kChoice, "integrator.method", "`cvode_adams`, `cvode_bdf`, `arkode_erk` or `rk4`", "cvode_adams",
            "CVODE Adams with fixed-point iteration; CVODE BDF with Newton and a dense linear solver; ARKODE "
            "explicit Runge-Kutta (Dormand-Prince 5(4), adaptive, reset at every tick with the step size it had "
            "reached); fixed-step RK4 (a reference)"),
      number("integrator.rtol", 1e-14, 0.1, "", d.integrator.rtol,
             "CVODE and ARKODE relative tolerance; error weight 1 / (rtol |y_i| + atol) per state component (SI "
             "units). With exact actuators the position's is 1 / (rtol x 1 m + atol), so that the allowed error "
             "does not grow with the distance from the world origin"),
      number("integrator.atol", 1e-20, 1.0, "", d.integrator.atol,
             "absolute tolerance; with exact actuators the total angular momentum's is atol times the smallest "
             "principal moment of inertia (the same bound on w_B)"),
      plain(K::kBool, "integrator.exact_actuators", "bool", d.integrator.exact_actuators ? "true" : "false",
            "CVODE and ARKODE: solve the first-order actuator lags in closed form within each tick and integrate "
            "only the 13 body states. Ignored (the full 37-state integration) with `actuators.ideal` or "
            "second-order servos; `rk4` always integrates the full state"),
      orZero(number("integrator.max_step", 1e-9, 1e6, "s", d.integrator.max_step,
                    "CVODE maximum internal step; 0: none beyond the tick")),
      note(integer("integrator.max_order", 0.0, 12.0, d.integrator.max_order,
                   "CVODE's maximum order; 0: automatic, i.e. 3 for Adams with exact actuators (the solution has a "
                   "kink at every tick boundary, where higher orders do not pay), CVODE's own default otherwise "
                   "(12 Adams, 5 BDF). summary.json records the value given (0 for automatic)"),
           "0, or 1-12 (cvode_bdf: 1-5)"),
      integer("integrator.max_steps", 1.0, 1e8, static_cast<double>(d.integrator.max_steps),
              "CVODE internal steps allowed per control tick"),
      plain(K::kBool, "integrator.continue_history", "bool", d.integrator.continue_history ? "true" : "false",
            "keep CVODE's history across a tick boundary where nothing jumps: with exact actuators every tick "
            "whose starting state is the one the last tick left; with the full state, ticks whose held input and "
            "state did not change. ARKODE (exact actuators only) likewise continues instead of a reset. false "
            "restarts at every tick"),
      plain(K::kBool, "integrator.reuse_initial_step", "bool", d.integrator.reuse_initial_step ? "true" : "false",
            "start each CVODE restart with the first step the previous restart took, instead of CVODE's own "
            "estimate (the error test still applies)"),
      integer("integrator.substeps", 1.0, 1e5, d.integrator.substeps, "RK4 steps per control tick"),
  };
}

std::vector<KeySpec> limitsAndOutputKeys() {
  using K = KeySpec::Kind;
  using namespace schema;
  const Scenario d;
  const double inf = INFINITY;
  const std::string metrics =
      "checked after the run; exit 1 if any fails. Metrics: `max_speed` (m/s), `max_rate` (rad/s, |w_B|), "
      "`final_px`, `final_py`, `final_pz`, `min_pz`, `max_pz` (m); geometric only, sampled at the control ticks: "
      "`max_psi`, `final_psi` (Psi, no unit), `max_theta`, `final_theta` (attitude error angle, rad), `max_ep`, "
      "`rms_ep`, `final_ep` (m), `max_residual` (allocation residual, N and N m), `saturated_fraction` (share of "
      "ticks), `seam_transits` (transits begun, see `allocator.seam`); with a `world`, at the log samples: "
      "`min_clearance` (m), `collisions` (collisions begun); with the tool, at the control ticks: "
      "`contact_fraction` (share of ticks in contact), `max_normal_force`, `min_normal_force` (N; 0 at a tick out "
      "of contact, so a `min` bound also requires contact at every tick), `mean_normal_force` (N, the mean over "
      "the ticks in contact), `max_penetration` (m); with the camera, at the control ticks: `max_cam_err` (rad), "
      "`in_view_fraction`. Every metric accepts a window `{from: t0, to: t1}` (s, 0 <= from < to <= duration; "
      "either may be left out): it is then computed over the samples with from <= t <= to (`final_*`: the last "
      "such sample)";
  return {
      openBelow(number("limits.max_position", 0.0, inf, "m", d.limits.max_position,
                       "divergence bound on |p_W| (exit 3)")),
      openBelow(number("limits.max_speed", 0.0, inf, "m/s", d.limits.max_speed, "divergence bound on |v_W|")),
      openBelow(number("limits.max_rate", 0.0, inf, "rad/s", d.limits.max_rate, "divergence bound on |w_B|")),
      [&] {
        KeySpec k = openBelow(number("limits.max_residual", 0.0, inf, "N and N m", 0.0,
                                     "closed loop: stop when the allocation residual exceeds it"));
        k.default_text = "none";
        return k;
      }(),
      number("output.log_rate", 1e-9, 1e6, "Hz", d.output.log_rate,
             "CSV rows per second; must divide `controller.rate` and be at least 1 / `duration`"),
      plain(K::kString, "output.dir", "path", "`out/<name>`",
            "the output directory; a relative path is relative to the working directory (unlike `vehicle`). "
            "`--out` overrides it"),
      plain(K::kBool, "output.csv", "bool", d.output.csv ? "true" : "false", "write `trajectory.csv`"),
      plain(K::kChoice, "output.writer_thread", "`auto`, true or false", "auto",
            "format CSV rows on a second thread (a bounded ring of 256 rows in between) instead of the "
            "simulation's. `auto`: the thread when the run logs at least 2000 rows and the process may run on two "
            "or more CPUs (its affinity mask; a CPU quota such as `docker --cpus=1` is not seen: set false there). "
            "The file is byte for byte the same either way; summary.json's `csv_writer_thread` says which ran"),
      plain(K::kMap, "expect.<metric>", "`{max: v}` and/or `{min: v}`, finite numbers; optional `from`, `to` (s)", "",
            metrics),
      plain(K::kChoice, "expect.status", "`ok` or `collision`", "ok",
            "the outcome the flight is meant to have: `collision` (needs a `world` with `stop_on_collision`) makes a "
            "run that stops at a collision pass (exit 0, summary `status` still `collision`, `expected_status` "
            "`collision`), its metric expectations judged over the flight up to it; a run without one fails "
            "(`status = ok`, exit 1)"),
  };
}

std::vector<KeySpec> buildScenarioKeys() {
  std::vector<KeySpec> keys;
  for (auto&& section : {topAndStateKeys(), windKeys(), controllerKeys(), trajectoryKeys(), allocatorKeys(),
                         integratorKeys(), worldKeys(), faultKeys(), sensorKeys(), limitsAndOutputKeys(), exportKeys(), sweepKeys()}) {
    keys.insert(keys.end(), section.begin(), section.end());
  }
  return keys;
}

}  // namespace

const std::vector<KeySpec>& scenarioKeys() {
  static const std::vector<KeySpec> keys = buildScenarioKeys();
  return keys;
}

const KeySpec& scenarioKey(const std::string& path) { return keySpec(scenarioKeys(), path); }

std::string schemaMarkdown() {
  return "Scenario keys:\n\n" + renderKeyTable(scenarioKeys()) +
         "\nVehicle file keys (also under `vehicle:` in a scenario):\n\n" + renderKeyTable(vehicleKeys());
}

long Scenario::numTicks() const { return exactRatio(duration, 1.0 / control_rate); }
long Scenario::ticksPerLog() const { return exactRatio(control_rate, output.log_rate); }
long Scenario::ticksPerExport() const { return exactRatio(control_rate, output.export_rate); }

namespace {

// A scenario from its parsed tree: `path` names it in messages (and summary.json), `dir` is where
// its relative file names are resolved.
Scenario loadScenarioTree(YAML::Node root, const std::string& path, const fs::path& dir,
                          const std::vector<std::string>& sets);

}  // namespace

Scenario loadScenario(const std::string& path, const std::vector<std::string>& sets) {
  if (firstInvalidUtf8(path)) {  // summary.json records it, and JSON is UTF-8
    throw InputError("command line: the scenario file name '" + escapeInvalidUtf8(path) +
                     "' is not valid UTF-8; rename the file");
  }
  return loadScenarioTree(loadYamlFile(path), path, fs::path(path).parent_path(), sets);
}

Scenario loadScenarioText(const std::string& text, const std::string& name, const std::vector<std::string>& sets) {
  return loadScenarioTree(loadYamlText(text, name), name, fs::path(), sets);
}

namespace {

Scenario loadScenarioTree(YAML::Node root, const std::string& path, const fs::path& dir,
                          const std::vector<std::string>& sets) {
  YamlSource src;
  src.file = path;
  if (!root.IsMap()) failAt(root, "", src, "expected a scenario: a YAML map of sections (name, duration, ...)");
  for (const auto& arg : sets) SetWriter(root, arg, src, dir).apply();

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
  if (!root["duration"]) rejectVehicleFile(root, src);
  s.duration = readInRange(top.require("duration"), "duration", src, scenarioKey("duration"));
  if (YAML::Node n = top.get("seed")) s.seed = readUnsigned(n, "seed", src);
  readVehicle(top, dir, s);
  readActuators(top, s);
  validateVehicle(s.vehicle, locate(root["vehicle"] ? root["vehicle"] : root, "vehicle", src));
  readEnvironment(top, s);
  readInitial(top, s);
  resolveWind(s);
  readController(top, s);
  readAllocator(top, s);
  s.allocator.control_period = 1.0 / s.control_rate;
  readWorld(top, dir, s);  // before the trajectory: a surface_normal may name a world mesh
  readTrajectory(top, s);
  readIntegrator(top, s);
  readOutput(top, s);
  readLimits(top, s);
  readCamera(top, s);
  readFaults(top, s);
  readScenarioSensors(top, s);
  readExpect(top, s);
  readSweep(top, root, dir, s);
  top.finish();

  // Cross-checks of timing.
  if (s.duration * s.control_rate > 1e11) {
    failAt(root["duration"], "duration", src, "the run would take more than 1e11 control ticks");
  }
  if (!isIntegerRatio(s.duration, 1.0 / s.control_rate)) {
    failAt(root["duration"], "duration", src,
           "the duration must be a whole number of control periods (controller.rate = " +
               formatNumber(s.control_rate) + " Hz)");
  }
  if (s.output.log_rate > s.control_rate * (1 + kIntegerTol) || s.output.log_rate * s.duration < 1.0 - kIntegerTol ||
      !isIntegerRatio(s.control_rate, s.output.log_rate)) {
    const YAML::Node out = root["output"];
    const YAML::Node at = out && out.IsMap() && out["log_rate"] ? out["log_rate"] : out ? out : root;
    failAt(at, "output.log_rate", src,
           "the log rate must divide the control rate (" + formatNumber(s.control_rate) +
               " Hz) a whole number of times and give at least one interval within the duration (log_rate >= 1 / "
               "duration)");
  }
  if (s.output.export_gltf && (s.output.export_rate > s.control_rate * (1 + kIntegerTol) ||
                               s.output.export_rate * s.duration < 1.0 - kIntegerTol ||
                               !isIntegerRatio(s.control_rate, s.output.export_rate))) {
    const YAML::Node out = root["output"];
    failAt(out && out.IsMap() && out["export_rate"] ? out["export_rate"] : out ? out : root, "output.export_rate", src,
           "the export rate must divide the control rate (" + formatNumber(s.control_rate) +
               " Hz) a whole number of times and give at least one interval within the duration");
  }
  if (s.output.export_gltf) checkExportTimes(root, src, s);
  resolveSensors(s);
  return s;
}

}  // namespace

VehicleParams loadVehicleFile(const std::string& path, const std::vector<std::string>& sets) {
  // As a scenario that names only its vehicle (`vehicle: PATH`), so that --set vehicle.KEY=VALUE
  // works as it does on a scenario and errors name the vehicle file's lines.
  YamlSource src;
  src.file = path;
  YAML::Node root(YAML::NodeType::Map);
  root["vehicle"] = fs::path(path).filename().string();
  const fs::path dir = fs::path(path).parent_path();
  for (const auto& arg : sets) SetWriter(root, arg, src, dir).apply();
  Scenario s;
  MapReader top(root, "", src);
  readVehicle(top, dir, s);
  top.finish();
  validateVehicle(s.vehicle, path);
  return s.vehicle;
}

}  // namespace morpheus
