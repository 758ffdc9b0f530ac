#include "morpheus/scenario/sweep_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "morpheus/model/vehicle.hpp"

namespace fs = std::filesystem;

namespace morpheus {
namespace {

using K = KeySpec::Kind;

std::vector<std::string> splitDots(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    parts.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

bool isIndexText(const std::string& s) {
  return !s.empty() && s.size() < 6 && s.find_first_not_of("0123456789") == std::string::npos;
}

// Walk `parts` from `node` (maps by key, sequences by index); an undefined node when absent.
YAML::Node walk(YAML::Node node, const std::vector<std::string>& parts, std::size_t from) {
  for (std::size_t i = from; i < parts.size() && node; ++i) {
    if (node.IsMap()) {
      node.reset(YAML::Node(node[parts[i]]));
    } else if (node.IsSequence() && isIndexText(parts[i]) && std::stoul(parts[i]) < node.size()) {
      node.reset(YAML::Node(node[std::stoul(parts[i])]));
    } else {
      return YAML::Node(YAML::NodeType::Undefined);
    }
  }
  return node;
}

// The schema default of a path (indices dropped), as YAML, or an undefined node.
YAML::Node schemaDefault(const std::vector<std::string>& parts) {
  const bool vehicle = parts[0] == "vehicle";
  std::string key;
  std::vector<std::string> indices;
  for (std::size_t i = vehicle ? 1 : 0; i < parts.size(); ++i) {
    if (isIndexText(parts[i])) {
      indices.push_back(parts[i]);
    } else {
      key = key.empty() ? parts[i] : key + "." + parts[i];
    }
  }
  for (const KeySpec& k : vehicle ? vehicleKeys() : scenarioKeys()) {
    if (k.path != key || k.default_text.empty()) continue;
    try {
      return walk(YAML::Load(k.default_text), indices, 0);
    } catch (const YAML::Exception&) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

// The value at `path` in the scenario as it would be read: the scenario's own, the vehicle
// file's (vehicle.* paths), or the schema default.
YAML::Node nominalNode(const YAML::Node& root, const std::string& path, const fs::path& dir) {
  const std::vector<std::string> parts = splitDots(path);
  if (YAML::Node n = walk(root, parts, 0)) return n;
  const YAML::Node v = root["vehicle"];
  if (parts[0] == "vehicle" && v) {
    const YAML::Node file = v.IsScalar() ? v : v.IsMap() ? v["file"] : YAML::Node();
    if (file && file.IsScalar()) {
      const fs::path rel = file.Scalar();
      try {
        if (YAML::Node n = walk(loadYamlFile((rel.is_absolute() ? rel : dir / rel).string()), parts, 1)) return n;
      } catch (const InputError&) {
        // readVehicle reports the vehicle file's problem
      }
    }
  }
  return schemaDefault(parts);
}

bool toNumber(const YAML::Node& n, double& out) {
  if (!n.IsScalar()) return false;
  try {
    out = n.as<double>();
  } catch (const YAML::Exception&) {
    return false;
  }
  return std::isfinite(out);
}

// The nominal value's numbers and shape; false when it is not a number or a numeric sequence.
bool readNominal(const YAML::Node& n, SweepParameter& p) {
  double x = 0.0;
  if (toNumber(n, x)) {
    p.nominal = {x};
    p.rank = 0;
    return true;
  }
  if (!n.IsSequence() || n.size() == 0) return false;
  p.rank = n[0].IsSequence() ? 2 : 1;
  p.rows = p.rank == 2 ? static_cast<int>(n.size()) : 1;
  p.cols = p.rank == 2 ? static_cast<int>(n[0].size()) : static_cast<int>(n.size());
  for (std::size_t r = 0; r < static_cast<std::size_t>(p.rows); ++r) {
    const YAML::Node row = p.rank == 2 ? n[r] : n;
    if (p.rank == 2 && (!row.IsSequence() || row.size() != static_cast<std::size_t>(p.cols))) return false;
    for (std::size_t c = 0; c < static_cast<std::size_t>(p.cols); ++c) {
      if (!toNumber(row[c], x)) return false;
      p.nominal.push_back(x);
    }
  }
  return true;
}

std::string flowText(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

// [lo, hi] with lo < hi (and lo > 0 for log_uniform).
void readRange(const YAML::Node& n, const std::string& path, const YamlSource& src, bool positive, SweepParameter& p) {
  const Eigen::VectorXd v = readVector(n, path, src, 2);
  if (!(v[0] < v[1]) || (positive && !(v[0] > 0.0))) {
    failAt(n, path, src,
           std::string("expected [low, high] with ") + (positive ? "0 < low < high" : "low < high") + ", got [" +
               formatNumber(v[0]) + ", " + formatNumber(v[1]) + "]");
  }
  p.lo = v[0];
  p.hi = v[1];
}

void readNormal(const YAML::Node& n, const std::string& path, const YamlSource& src, SweepParameter& p) {
  MapReader r(n, path, src);
  p.mean = readNumber(r.require("mean"), r.childPath("mean"), src);
  p.stddev = readNumber(r.require("std"), r.childPath("std"), src);
  if (!(p.stddev > 0.0)) failAt(r.get("std"), r.childPath("std"), src, "expected std > 0, got " + formatNumber(p.stddev));
  if (YAML::Node m = r.get("min")) p.lo = readNumber(m, r.childPath("min"), src);
  if (YAML::Node m = r.get("max")) p.hi = readNumber(m, r.childPath("max"), src);
  r.finish();
  if (!(p.lo < p.hi)) failAt(n, path, src, "expected min < max, got " + formatNumber(p.lo) + ", " + formatNumber(p.hi));
}

void readValues(const YAML::Node& n, const std::string& path, const YamlSource& src, SweepParameter& p) {
  if (!n.IsSequence() || n.size() == 0) failAt(n, path, src, "expected a non-empty sequence of values");
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string ipath = path + "[" + std::to_string(i) + "]";
    if (p.scale) {
      p.factors.push_back(readNumber(n[i], ipath, src));
    } else {
      if (n[i].IsNull()) failAt(n[i], ipath, src, "expected a value, got an empty one");
      p.values.push_back(flowText(n[i]));
    }
  }
}

SweepParameter readParameter(const YAML::Node& key, const YAML::Node& value, const std::string& spath,
                             const YamlSource& src) {
  SweepParameter p;
  p.path = key.Scalar();
  p.where = locate(key, spath, src);
  const std::string ppath = joinPath(spath, p.path);
  MapReader r(value, ppath, src);
  r.boolean("scale", p.scale);
  int forms = 0;
  if (YAML::Node n = r.get("values")) {
    ++forms;
    p.kind = SweepParameter::Kind::kValues;
    readValues(n, r.childPath("values"), src, p);
  }
  if (YAML::Node n = r.get("uniform")) {
    ++forms;
    p.kind = SweepParameter::Kind::kUniform;
    readRange(n, r.childPath("uniform"), src, false, p);
  }
  if (YAML::Node n = r.get("log_uniform")) {
    ++forms;
    p.kind = SweepParameter::Kind::kLogUniform;
    readRange(n, r.childPath("log_uniform"), src, true, p);
  }
  if (YAML::Node n = r.get("normal")) {
    ++forms;
    p.kind = SweepParameter::Kind::kNormal;
    readNormal(n, r.childPath("normal"), src, p);
  }
  r.finish();
  if (forms != 1) {
    failAt(value, ppath, src,
           std::string(forms == 0 ? "no" : "more than one") +
               " distribution; expected exactly one of values: [..], uniform: [low, high], log_uniform: [low, high], "
               "normal: {mean, std, min, max} (and optionally scale: true)");
  }
  return p;
}

}  // namespace

void readSweep(MapReader& top, const YAML::Node& root, const fs::path& scenario_dir, Scenario& s) {
  YAML::Node n = top.get("sweep");
  s.sweep = SweepSpec{};
  s.sweep.seed = s.seed;
  if (!n) return;
  const YamlSource& src = top.source();
  MapReader r(n, "sweep", src);
  if (YAML::Node m = r.get("seed")) s.sweep.seed = readUnsigned(m, "sweep.seed", src);
  const YAML::Node count = r.get("count");
  if (count) s.sweep.count = static_cast<long>(readIntegerInRange(count, "sweep.count", src, keySpec(scenarioKeys(), "sweep.count")));
  const YAML::Node params = r.require("parameters");
  r.finish();
  if (!params.IsMap() || params.size() == 0) {
    failAt(params, "sweep.parameters", src, "expected a map of PATH: {values | uniform | log_uniform | normal, scale}");
  }
  MapReader pr(params, "sweep.parameters", src);  // duplicate keys
  for (auto it = params.begin(); it != params.end(); ++it) {
    pr.allow(it->first.Scalar());
    SweepParameter p = readParameter(it->first, it->second, "sweep.parameters", src);
    if (p.scale && !readNominal(nominalNode(root, p.path, scenario_dir), p)) {
      failAt(it->first, joinPath("sweep.parameters", p.path), src,
             "scale: true needs a numeric nominal value at '" + p.path +
                 "' (a number or a sequence of numbers in the scenario, its vehicle file or the defaults); none found");
    }
    s.sweep.parameters.push_back(std::move(p));
  }
  pr.finish();
  long runs = s.sweep.hasRandom() ? s.sweep.count : 1;
  for (const SweepParameter& p : s.sweep.parameters) {
    if (p.grid()) runs = runs > kMaxSweepRuns ? runs : runs * static_cast<long>(p.gridSize());
  }
  if (!s.sweep.hasRandom() && count) {
    failAt(count, "sweep.count", src, "count is the number of random draws; this sweep has no random parameter (uniform, log_uniform, normal)");
  }
  if (runs > kMaxSweepRuns) failAt(n, "sweep", src, "the sweep has more than " + std::to_string(kMaxSweepRuns) + " runs");
}

std::vector<KeySpec> sweepKeys() {
  using schema::integer;
  using schema::plain;
  return {
      plain(K::kMap, "sweep", "map", "",
            "a parameter sweep: `batch` runs the scenario once per sweep point (README \"Batch runs and sweeps\"); "
            "a single run ignores it"),
      schema::note(integer("sweep.seed", 0.0, 18446744073709551615.0, 0.0,
                           "seed of the random draws (default: the scenario's `seed`); run i's parameters depend only "
                           "on (seed, i)"),
                   "[0, 2^64 - 1]"),
      integer("sweep.count", 1, static_cast<double>(kMaxSweepRuns), 1,
              "random draws per grid point (only with a random parameter)"),
      plain(K::kMap, "sweep.parameters.<path>", "map", "",
            "a path that `--set` accepts, with exactly one of `values: [..]` (a grid; several grids give their "
            "Cartesian product), `uniform: [lo, hi]`, `log_uniform: [lo, hi]` (0 < lo), `normal: {mean, std, min, max}` "
            "(min, max optional: a truncated normal); `scale: true` makes the values or draws factors on the "
            "scenario's value (a number, or each element of a vector or matrix)"),
  };
}

}  // namespace morpheus
