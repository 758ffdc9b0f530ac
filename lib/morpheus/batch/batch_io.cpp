#include "morpheus/batch/batch_io.hpp"

#include <map>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "morpheus/io/output.hpp"
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/batch/json_fields.hpp"

namespace morpheus {

std::vector<std::string> metricColumns(const std::vector<BatchRun>& runs) {
  std::set<std::string> names;
  for (const BatchRun& r : runs) {
    for (const auto& [name, v] : r.metrics) names.insert(name);
  }
  return {names.begin(), names.end()};
}

namespace {

std::string csvNumber(double v) {
  char buf[64];
  char* end = formatShortest(v, buf);
  return std::string(buf, end);
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

const SweepValue* paramOf(const BatchRun& r, const std::string& column) {
  for (const SweepValue& v : r.params) {
    if (v.column == column) return &v;
  }
  return nullptr;
}

}  // namespace

std::string batchCsv(const BatchSummary& b) {
  const std::vector<std::string> metrics = metricColumns(b.runs);
  std::vector<std::string> head = {"index", "scenario", "file", "sweep_index"};
  head.insert(head.end(), b.param_columns.begin(), b.param_columns.end());
  head.insert(head.end(), {"status", "exit_code"});
  head.insert(head.end(), metrics.begin(), metrics.end());
  head.insert(head.end(), {"simulated_time", "wall_time", "real_time_factor"});
  std::string out;
  for (std::size_t i = 0; i < head.size(); ++i) out += (i ? "," : "") + csvField(head[i]);
  out += "\n";
  for (const BatchRun& r : b.runs) {
    std::vector<std::string> f = {std::to_string(r.index), csvField(r.scenario), csvField(r.file),
                                  r.sweep_index < 0 ? "" : std::to_string(r.sweep_index)};
    for (const std::string& c : b.param_columns) {
      const SweepValue* v = paramOf(r, c);
      f.push_back(!v ? "" : v->numeric ? csvNumber(v->number) : csvField(v->text));
    }
    f.push_back(r.status);
    f.push_back(r.exit_code < 0 ? "" : std::to_string(r.exit_code));
    for (const std::string& m : metrics) {
      const auto it = r.metrics.find(m);
      f.push_back(it == r.metrics.end() ? "" : csvNumber(it->second));
    }
    const bool ran = r.status != "not_run";
    for (double v : {r.simulated_time, r.wall_time, r.real_time_factor}) f.push_back(ran ? csvNumber(v) : "");
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    out += "\n";
  }
  return out;
}

namespace {

nlohmann::json numberJson(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json runJson(const BatchRun& r) {
  nlohmann::json params = nlohmann::json::array();
  for (const SweepValue& v : r.params) {
    params.push_back({{"column", v.column}, {"set", v.set}, {"text", v.text}, {"numeric", v.numeric},
                      {"value", v.numeric ? numberJson(v.number) : nlohmann::json(nullptr)}});
  }
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& [name, v] : r.metrics) metrics[name] = numberJson(v);
  nlohmann::json failed = nlohmann::json::array();
  for (const FailedExpectation& f : r.failed) {
    failed.push_back({{"metric", f.metric}, {"name", f.reported()}, {"value", numberJson(f.value)}, {"bound", f.bound}});
  }
  return {{"index", r.index},           {"scenario", r.scenario},
          {"file", r.file},             {"sweep_index", r.sweep_index < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.sweep_index)},
          {"sets", r.sets},             {"parameters", params},
          {"dir", r.dir},               {"key_metrics", r.key_metrics},
          {"expected_status", r.expected_status},
          {"status", r.status},         {"exit_code", r.exit_code},
          {"metrics", metrics},         {"failed_expectations", failed},
          {"message", r.message},       {"simulated_time", r.simulated_time},
          {"wall_time", r.wall_time},   {"real_time_factor", r.real_time_factor}};
}

const std::vector<std::string> kRunStatuses = {"ok", "expectation_failed", "collision", "failed", "interrupted",
                                               "crashed", "error", "not_run"};

// A run directory as batch.json records it: relative, within the shard's directory.
std::string runDirFrom(const JsonFields& f, const nlohmann::json& j, const std::string& path) {
  std::string dir = f.string(j, path, "dir");
  const std::filesystem::path p(dir);
  bool up = false;
  for (const auto& part : p) up = up || part == "..";
  if (dir.empty() || p.is_absolute() || up) {
    const nlohmann::json got = dir;
    f.bad(JsonFields::join(path, "dir"), "a relative path inside the batch directory (no '..')", &got);
  }
  return dir;
}

std::vector<SweepValue> paramsFrom(const JsonFields& f, const nlohmann::json& j, const std::string& path) {
  std::vector<SweepValue> out;
  const nlohmann::json& ps = f.array(j, path, "parameters");
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const std::string pp = JsonFields::index(JsonFields::join(path, "parameters"), i);
    SweepValue v;
    v.column = f.string(ps[i], pp, "column");
    v.set = f.string(ps[i], pp, "set");
    v.text = f.string(ps[i], pp, "text");
    v.numeric = f.boolean(ps[i], pp, "numeric");
    v.number = f.numberOrNull(ps[i], pp, "value");
    out.push_back(v);
  }
  return out;
}

void resultFrom(const JsonFields& f, const nlohmann::json& j, const std::string& path, BatchRun& r) {
  // expected_status: absent before expect.status
  r.expected_status = j.contains("expected_status") ? f.choice(j, path, "expected_status", kRunStatuses) : "ok";
  r.status = f.choice(j, path, "status", kRunStatuses);
  r.exit_code = static_cast<int>(f.integer(j, path, "exit_code", -1, 255));
  const nlohmann::json& metrics = f.object(j, path, "metrics");
  for (const auto& [name, v] : metrics.items()) r.metrics[name] = f.numberOrNull(metrics, JsonFields::join(path, "metrics"), name.c_str());
  const nlohmann::json& failed = f.array(j, path, "failed_expectations");
  for (std::size_t i = 0; i < failed.size(); ++i) {
    const std::string fp = JsonFields::index(JsonFields::join(path, "failed_expectations"), i);
    const std::string metric = f.string(failed[i], fp, "metric");
    const std::string name = failed[i].is_object() && failed[i].contains("name") ? f.string(failed[i], fp, "name") : metric;
    r.failed.push_back({metric, f.numberOrNull(failed[i], fp, "value"), f.string(failed[i], fp, "bound"), name});
  }
  r.message = f.string(j, path, "message");
  r.simulated_time = f.numberOrNull(j, path, "simulated_time");
  r.wall_time = f.numberOrNull(j, path, "wall_time");
  r.real_time_factor = f.numberOrNull(j, path, "real_time_factor");
}

// One run of a shard k of n in a batch of `total` runs: its index must be one of the shard's.
BatchRun runFrom(const JsonFields& f, const nlohmann::json& j, const std::string& path, long total, long k, long n) {
  BatchRun r;
  r.index = f.integer(j, path, "index", 0, std::max(0L, total - 1));
  if (total == 0 || r.index % n != k) {
    f.bad(JsonFields::join(path, "index"), fmt::format("the index of a run of shard {}/{} (i mod {} = {}, i < {})", k, n, n, k, total),
          &j.at("index"));
  }
  r.scenario = f.string(j, path, "scenario");
  r.file = f.string(j, path, "file");
  r.sweep_index = f.member(j, path, "sweep_index").is_null() ? -1 : f.integer(j, path, "sweep_index", 0, kMaxBatchRuns);
  r.sets = f.strings(j, path, "sets");
  r.params = paramsFrom(f, j, path);
  r.dir = runDirFrom(f, j, path);
  r.key_metrics = f.strings(j, path, "key_metrics");
  resultFrom(f, j, path, r);
  return r;
}

}  // namespace

std::string batchJson(const BatchSummary& b) {
  nlohmann::json runs = nlohmann::json::array();
  for (const BatchRun& r : b.runs) runs.push_back(runJson(r));
  const BatchTotals t = batchTotals(b.runs);
  nlohmann::json j = {{"format", "morpheus-batch"},
                      {"format_version", 1},
                      {"batch_id", b.batch_id},
                      {"version", b.version},
                      {"shard", {{"k", b.shard_k}, {"n", b.shard_n}}},
                      {"total_runs", b.total_runs},
                      {"parameter_columns", b.param_columns},
                      {"metric_columns", metricColumns(b.runs)},
                      {"totals", {{"runs", t.runs}, {"passed", t.passed}, {"expectation_failed", t.failed_expectation},
                                  {"collision", t.collided}, {"failed", t.failed}, {"interrupted", t.interrupted},
                                  {"not_run", t.not_run}}},
                      {"stopped_by_signal", b.stopped_by_signal},
                      {"runs", runs}};
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

BatchSummary readBatchJson(const std::string& path) {
  const nlohmann::json j = readJsonFile(path, "the batch summary (a batch.json written by `morpheus-sim batch`)");
  const JsonFields f(path);
  if (!j.is_object() || !(j.contains("format") && j.at("format") == "morpheus-batch")) {
    throw InputError(path + ": not a batch summary (format is not morpheus-batch)");
  }
  if (f.integer(j, "", "format_version", 0, 1000) != 1) throw InputError(path + ": unsupported batch summary format_version (expected 1)");
  BatchSummary b;
  b.batch_id = f.string(j, "", "batch_id");
  b.version = f.string(j, "", "version");
  const nlohmann::json& shard = f.object(j, "", "shard");
  b.shard_n = f.integer(shard, "shard", "n", 1, kMaxShards);
  b.shard_k = f.integer(shard, "shard", "k", 0, b.shard_n - 1);
  b.total_runs = f.integer(j, "", "total_runs", 0, kMaxBatchRuns);
  b.param_columns = f.strings(j, "", "parameter_columns");
  b.stopped_by_signal = static_cast<int>(f.integer(j, "", "stopped_by_signal", 0, kMaxSignal));
  const nlohmann::json& runs = f.array(j, "", "runs");
  if (static_cast<long>(runs.size()) > b.total_runs) {
    f.bad("runs", fmt::format("at most total_runs = {} runs", b.total_runs), nullptr);
  }
  // Shard k of n holds the runs i < total with i mod n = k, each at most once.
  std::map<long, std::size_t> seen_at;  // run index -> position in runs (total_runs can be 1e8)
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string run_path = JsonFields::index("runs", i);
    b.runs.push_back(runFrom(f, runs[i], run_path, b.total_runs, b.shard_k, b.shard_n));
    const auto [at, fresh] = seen_at.emplace(b.runs.back().index, i);
    if (!fresh) {
      f.bad(JsonFields::join(run_path, "index"), fmt::format("an index not already given by runs[{}]", at->second),
            &runs[i].at("index"));
    }
  }
  return b;
}

std::string reportPathProblem(const std::string& path, const std::string& out_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty()) return "an empty path";
  if (fs::is_directory(path, ec)) return "is a directory";
  fs::path parent = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::is_directory(parent, ec)) {
    // Inside the output directory, which the command creates: its nearest existing ancestor
    // must let it be created.
    std::error_code e1, e2;
    const bool in_out = !out_dir.empty() && fs::weakly_canonical(fs::absolute(parent, e1), e1) ==
                                                fs::weakly_canonical(fs::absolute(out_dir, e2), e2);
    if (!in_out) return fmt::format("its directory {} does not exist", parent.string());
    parent = fs::absolute(parent, ec);
    while (!parent.empty() && !fs::exists(parent, ec) && parent != parent.parent_path()) parent = parent.parent_path();
    if (!fs::is_directory(parent, ec)) return fmt::format("{} is not a directory", parent.string());
  }
  if (::access(parent.c_str(), W_OK | X_OK) != 0) return fmt::format("its directory {} is not writable", parent.string());
  if (fs::exists(path, ec) && ::access(path.c_str(), W_OK) != 0) return "exists and is not writable";
  return "";
}

std::string outputIsAnInput(const std::string& out, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path o = fs::weakly_canonical(fs::absolute(out, ec), ec);
  for (const std::string& in : inputs) {
    std::error_code e1, e2;
    const fs::path i = fs::weakly_canonical(fs::absolute(in, e1), e1);
    if ((!o.empty() && o == i) || fs::equivalent(out, in, e2)) return in;
  }
  return "";
}

BatchSummary mergeShards(const std::vector<BatchSummary>& shards, const std::vector<std::string>& names) {
  if (shards.empty()) throw InputError("merge: no shards given");
  const BatchSummary& first = shards[0];
  // Every shard was read by readBatchJson (1 <= n <= kMaxShards, 0 <= k < n); checked again here
  // for summaries built otherwise.
  for (std::size_t i = 0; i < shards.size(); ++i) {
    if (shards[i].shard_n < 1 || shards[i].shard_n > kMaxShards || shards[i].shard_k < 0 || shards[i].shard_k >= shards[i].shard_n) {
      throw InputError(fmt::format("merge: {}: shard {}/{} is not a shard K/N with 0 <= K < N <= {}", names[i],
                                   shards[i].shard_k, shards[i].shard_n, kMaxShards));
    }
  }
  std::vector<std::string> seen(static_cast<std::size_t>(first.shard_n));
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const BatchSummary& s = shards[i];
    if (s.batch_id != first.batch_id) {
      throw InputError(fmt::format("merge: {} is batch {}, {} is batch {}: shards of different batches (inputs, --set "
                                   "values or software version differ)",
                                   names[0], first.batch_id, names[i], s.batch_id));
    }
    if (s.shard_n != first.shard_n || s.total_runs != first.total_runs) {
      throw InputError(fmt::format("merge: {} is shard {}/{} of {} runs, {} is shard {}/{} of {} runs: different shard "
                                   "counts or batch sizes", names[0], first.shard_k, first.shard_n, first.total_runs,
                                   names[i], s.shard_k, s.shard_n, s.total_runs));
    }
    std::string& slot = seen[static_cast<std::size_t>(s.shard_k)];
    if (!slot.empty()) throw InputError(fmt::format("merge: shard {}/{} given twice: {} and {}", s.shard_k, s.shard_n, slot, names[i]));
    slot = names[i];
  }
  std::string missing;
  for (std::size_t k = 0; k < seen.size(); ++k) {
    if (seen[k].empty()) missing += fmt::format("{}{}/{}", missing.empty() ? "" : ", ", k, first.shard_n);
  }
  if (!missing.empty()) throw InputError("merge: missing shard(s) " + missing + " of batch " + first.batch_id);
  BatchSummary m = first;
  m.shard_k = 0;
  m.shard_n = 1;
  m.runs.clear();
  for (std::size_t i = 0; i < shards.size(); ++i) {
    for (BatchRun r : shards[i].runs) {
      r.dir = (std::filesystem::path(names[i]) / r.dir).string();
      m.runs.push_back(std::move(r));
    }
    m.stopped_by_signal = std::max(m.stopped_by_signal, shards[i].stopped_by_signal);
  }
  std::sort(m.runs.begin(), m.runs.end(), [](const BatchRun& a, const BatchRun& b) { return a.index < b.index; });
  for (std::size_t i = 0; i < m.runs.size(); ++i) {
    if (m.runs[i].index != static_cast<long>(i)) {
      throw InputError(fmt::format("merge: run {} is {} in the shards of batch {}", i,
                                   m.runs[i].index < static_cast<long>(i) ? "duplicated" : "missing", first.batch_id));
    }
  }
  if (static_cast<long>(m.runs.size()) != first.total_runs) {
    throw InputError(fmt::format("merge: the shards hold {} runs, batch {} has {}", m.runs.size(), first.batch_id, first.total_runs));
  }
  return m;
}

BatchTotals batchTotals(const std::vector<BatchRun>& runs) {
  BatchTotals t;
  bool any1 = false, any3 = false;
  for (const BatchRun& r : runs) {
    ++t.runs;
    if (r.passed()) {  // ok, or the collision the scenario expects
      ++t.passed;
    } else if (r.status == "expectation_failed") {
      ++t.failed_expectation;
      any1 = true;
    } else if (r.status == "collision") {
      ++t.collided;
      any1 = true;
    } else if (r.status == "not_run") {
      ++t.not_run;
    } else if (r.status == "interrupted") {
      ++t.interrupted;
      any3 = true;  // it did not complete (the batch itself exits 128 + N when it was stopped)
    } else {
      ++t.failed;
      any3 = true;
    }
  }
  t.exit_code = any3 ? 3 : any1 ? 1 : 0;
  return t;
}

}  // namespace morpheus
