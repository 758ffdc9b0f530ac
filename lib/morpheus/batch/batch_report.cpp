#include "morpheus/batch/batch_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "morpheus/batch/json_fields.hpp"
#include "morpheus/io/yaml_reader.hpp"

namespace morpheus {

namespace {

const char* outcomeWord(const BatchRun& r) {
  if (r.status == "ok") return "pass";
  if (r.passed()) return "pass";  // the collision the scenario expects (the line says so)
  if (r.status == "expectation_failed") return "FAIL";
  if (r.status == "collision") return "COLLISION";
  if (r.status == "not_run") return "not run";
  if (r.status == "interrupted") return "STOPPED";
  return "ERROR";
}

// `name=value`, 6 significant digits; a value an expectation failed on in full (shortest round
// trip: 3.99982, never a rounded 4) and marked with its bound.
std::string metricText(const BatchRun& r, const std::string& name) {
  const auto it = r.metrics.find(name);
  if (it == r.metrics.end()) return "";
  for (const FailedExpectation& f : r.failed) {
    if (f.reported() == name) return fmt::format("{}={} (FAILED: {})", name, formatNumber(it->second), f.bound);
  }
  return fmt::format("{}={:.6g}", name, it->second);
}

// The runs' own time (their run loops, summary.json wall_time) against what each process took
// beyond it: spawning, loading the scenario and meshes, writing the outputs, exiting.
std::string overheadText(const std::vector<BatchRun>& runs) {
  double own = 0.0, over = 0.0;
  std::vector<double> per;
  for (const BatchRun& r : runs) {
    if (r.process_time <= 0.0) continue;
    own += r.wall_time;
    per.push_back(std::max(0.0, r.process_time - r.wall_time));
    over += per.back();
  }
  if (per.empty()) return "";
  std::sort(per.begin(), per.end());
  return fmt::format("\nrun loops {:.2f} s; per-run overhead (spawn, load, write) {:.3f} s median, {:.3f} s max, "
                     "{:.2f} s in all ({:.1f} % of the run loops)",
                     own, per[per.size() / 2], per.back(), over, own > 0 ? 100.0 * over / own : 0.0);
}

}  // namespace

std::string runLine(const BatchRun& r) {
  std::string metrics;
  for (const std::string& m : r.key_metrics) {
    const std::string t = metricText(r, m);
    if (!t.empty()) metrics += (metrics.empty() ? "" : " ") + t;
  }
  if (r.passed() && r.status == "collision") metrics += (metrics.empty() ? "" : " ") + std::string("(collision, as expected)");
  if (r.key_metrics.empty()) {
    for (const char* m : {"max_ep", "max_psi", "max_speed"}) {
      const std::string t = metricText(r, m);
      if (!t.empty()) metrics += (metrics.empty() ? "" : " ") + t;
    }
  }
  std::string line = fmt::format("{:<28} {:<9} {:>8.2f} s  {}", r.label(), outcomeWord(r), r.wall_time, metrics);
  for (const FailedExpectation& f : r.failed) {
    line += f.metric == "status" ? fmt::format("\n    expectation failed: status ({})", f.bound)
                                 : fmt::format("\n    expectation failed: {} = {} ({})", f.reported(), formatNumber(f.value), f.bound);
  }
  if (!r.passed() && !r.message.empty() && r.status != "expectation_failed") line += "\n    " + r.message;
  return line;
}

std::string totalsText(const BatchSummary& b, double wall_time) {
  const BatchTotals t = batchTotals(b.runs);
  const long ran = t.runs - t.not_run - t.interrupted;  // the runs that completed
  const Interval ci = wilsonInterval(t.passed, ran);
  std::string text = fmt::format("batch {}{}: {} runs, {} passed, {} expectation failed, {} collision, {} failed", b.batch_id,
                                 b.shard_n > 1 ? fmt::format(" shard {}/{}", b.shard_k, b.shard_n) : "", t.runs, t.passed,
                                 t.failed_expectation, t.collided, t.failed);
  if (t.interrupted) text += fmt::format(", {} interrupted", t.interrupted);
  if (t.not_run) text += fmt::format(", {} not run", t.not_run);
  if (wall_time > 0) text += fmt::format(" in {:.2f} s wall", wall_time);
  text += overheadText(b.runs);
  if (ran > 0) {
    text += fmt::format("\npass rate {:.1f} % ({} of {} completed runs), 95 % Wilson interval [{:.1f} %, {:.1f} %]",
                        100.0 * static_cast<double>(t.passed) / static_cast<double>(ran), t.passed, ran, 100.0 * ci.lo,
                        100.0 * ci.hi);
  }
  return text + "\n";
}

namespace {

// The code point of the valid UTF-8 sequence at s[i] (advancing i).
char32_t nextCodePoint(const std::string& s, std::size_t& i) {
  const auto b = [&](std::size_t k) { return static_cast<char32_t>(static_cast<unsigned char>(s[k])); };
  const char32_t c = b(i);
  const std::size_t len = c < 0x80 ? 1 : c < 0xE0 ? 2 : c < 0xF0 ? 3 : 4;
  if (i + len > s.size()) return i = s.size(), 0xFFFD;
  if (c < 0x80) return i += 1, c;
  if (c < 0xE0) return i += 2, (c & 0x1F) << 6 | (b(i - 1) & 0x3F);
  if (c < 0xF0) return i += 3, (c & 0x0F) << 12 | (b(i - 2) & 0x3F) << 6 | (b(i - 1) & 0x3F);
  return i += 4, (c & 0x07) << 18 | (b(i - 3) & 0x3F) << 12 | (b(i - 2) & 0x3F) << 6 | (b(i - 1) & 0x3F);
}

// XML 1.0's Char production.
bool xmlChar(char32_t c) {
  return c == 0x9 || c == 0xA || c == 0xD || (c >= 0x20 && c <= 0xD7FF) || (c >= 0xE000 && c <= 0xFFFD) ||
         (c >= 0x10000 && c <= 0x10FFFF);
}

}  // namespace

std::string xmlEscape(const std::string& s) {
  // Bytes that are not UTF-8 become U+FFFD first (XML must be well-formed text).
  std::string text = s;
  if (firstInvalidUtf8(text)) {
    const nlohmann::json j = text;
    text = nlohmann::json::parse(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)).get<std::string>();
  }
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t start = i;
    const char32_t c = nextCodePoint(text, i);
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        if (xmlChar(c)) {
          out.append(text, start, i - start);
        } else {
          out += "\xEF\xBF\xBD";  // U+FFFD: controls, U+FFFE, U+FFFF, surrogates
        }
    }
  }
  return out;
}

namespace {

std::string testcaseXml(const BatchRun& r) {
  std::string x = fmt::format("    <testcase name=\"{}\" classname=\"{}\" time=\"{:.3f}\"", xmlEscape(r.label()),
                              xmlEscape("morpheus." + r.scenario), r.wall_time);
  std::string body;
  if (r.status == "expectation_failed") {
    for (const FailedExpectation& f : r.failed) {
      body += fmt::format("      <failure message=\"{}\" type=\"expectation\">{} = {} ({})</failure>\n",
                          xmlEscape("expectation failed: " + f.metric + " = " + formatNumber(f.value) + " (" + f.bound + ")"),
                          xmlEscape(f.metric), formatNumber(f.value), xmlEscape(f.bound));
    }
  } else if (r.status == "collision" && !r.passed()) {
    body += fmt::format("      <failure message=\"{}\" type=\"collision\">{}</failure>\n", xmlEscape("collision: " + r.message),
                        xmlEscape(r.message));
  } else if (r.status == "not_run") {
    body += "      <skipped message=\"not run: the batch was stopped before this run started\"/>\n";
  } else if (r.status == "interrupted") {
    body += fmt::format("      <skipped message=\"{}\"/>\n", xmlEscape("interrupted: " + r.message));
  } else if (!r.passed() && r.status != "collision") {
    body += fmt::format("      <error message=\"{}\" type=\"{}\">exit code {}: {}</error>\n", xmlEscape(r.status + ": " + r.message),
                        xmlEscape(r.status), r.exit_code, xmlEscape(r.message));
  }
  std::string out;
  for (const SweepValue& v : r.params) out += v.set + "\n";
  if (!out.empty()) body += "      <system-out>" + xmlEscape("--set " + out) + "</system-out>\n";
  return body.empty() ? x + "/>\n" : x + ">\n" + body + "    </testcase>\n";
}

}  // namespace

std::string junitXml(const BatchSummary& b) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const BatchRun*>> by;
  for (const BatchRun& r : b.runs) {
    if (!by.count(r.scenario)) order.push_back(r.scenario);
    by[r.scenario].push_back(&r);
  }
  const BatchTotals all = batchTotals(b.runs);
  double total_time = 0.0;
  for (const BatchRun& r : b.runs) total_time += r.wall_time;
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += fmt::format("<testsuites name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"{}\" time=\"{:.3f}\">\n",
                   xmlEscape("morpheus-sim batch " + b.batch_id), all.runs, all.failed_expectation + all.collided,
                   all.failed, all.not_run + all.interrupted, total_time);
  for (const std::string& name : order) {
    std::vector<BatchRun> runs;
    double time = 0.0;
    for (const BatchRun* r : by[name]) {
      runs.push_back(*r);
      time += r->wall_time;
    }
    const BatchTotals t = batchTotals(runs);
    x += fmt::format("  <testsuite name=\"{}\" tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"{}\" time=\"{:.3f}\">\n",
                     xmlEscape(name), t.runs, t.failed_expectation + t.collided, t.failed, t.not_run + t.interrupted, time);
    x += fmt::format("    <properties>\n      <property name=\"file\" value=\"{}\"/>\n      <property name=\"batch_id\" value=\"{}\"/>\n    </properties>\n",
                     xmlEscape(runs[0].file), xmlEscape(b.batch_id));
    for (const BatchRun& r : runs) x += testcaseXml(r);
    x += "  </testsuite>\n";
  }
  return x + "</testsuites>\n";
}

// ---- Baselines --------------------------------------------------------------------------

namespace {
nlohmann::json toleranceJson(const Tolerance& t) { return {{"abs", t.abs}, {"rel", t.rel}}; }
// A tolerance: abs and rel finite numbers >= 0 (a negative one would make every metric drift).
Tolerance toleranceFrom(const JsonFields& f, const nlohmann::json& obj, const std::string& path, const char* key) {
  const nlohmann::json& t = f.object(obj, path, key);
  const std::string tp = JsonFields::join(path, key);
  Tolerance out;
  for (const char* part : {"abs", "rel"}) {
    const nlohmann::json& v = f.member(t, tp, part);
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0.0) {
      f.bad(JsonFields::join(tp, part), "a finite number >= 0", &v);
    }
    (part[0] == 'a' ? out.abs : out.rel) = v.get<double>();
  }
  return out;
}
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

std::string baselineJson(const BatchSummary& b, const Baseline& tol) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [m, t] : tol.metric_tolerance) per[m] = toleranceJson(t);
  nlohmann::json runs = nlohmann::json::array();
  for (const BatchRun& r : b.runs) {
    if (r.status == "not_run") continue;
    nlohmann::json metrics = nlohmann::json::object();
    for (const auto& [name, v] : r.metrics) metrics[name] = num(v);
    runs.push_back({{"run", r.label()}, {"status", r.status}, {"exit_code", r.exit_code}, {"sets", r.sets}, {"metrics", metrics}});
  }
  const nlohmann::json j = {{"format", "morpheus-baseline"},
                            {"format_version", 1},
                            {"batch_id", b.batch_id},
                            {"version", b.version},
                            {"tolerances", {{"default", toleranceJson(tol.default_tolerance)}, {"metrics", per}}},
                            {"runs", runs}};
  return j.dump(2) + "\n";
}

namespace {

const std::vector<std::string> kBaselineStatuses = {"ok", "expectation_failed", "collision", "failed", "interrupted",
                                                    "crashed", "error"};

Baseline::Run baselineRunFrom(const JsonFields& f, const nlohmann::json& r, const std::string& path) {
  Baseline::Run run;
  run.label = f.string(r, path, "run");
  run.status = f.choice(r, path, "status", kBaselineStatuses);
  run.exit_code = static_cast<int>(f.integer(r, path, "exit_code", -1, 255));
  run.sets = f.strings(r, path, "sets");
  const nlohmann::json& metrics = f.object(r, path, "metrics");
  for (const auto& [name, v] : metrics.items()) {
    run.metrics[name] = f.numberOrNull(metrics, JsonFields::join(path, "metrics"), name.c_str());
  }
  return run;
}

}  // namespace

Baseline readBaseline(const std::string& path) {
  const nlohmann::json j = readJsonFile(path, "the baseline (write one with --write-baseline FILE)");
  const JsonFields f(path);
  if (!j.is_object() || !(j.contains("format") && j.at("format") == "morpheus-baseline") || !j.contains("format_version") ||
      j["format_version"] != 1) {
    throw InputError(path + ": not a baseline (expected format morpheus-baseline, format_version 1)");
  }
  Baseline b;
  const nlohmann::json& tol = f.object(j, "", "tolerances");
  b.default_tolerance = toleranceFrom(f, tol, "tolerances", "default");
  const nlohmann::json& per = f.object(tol, "tolerances", "metrics");
  for (const auto& [m, t] : per.items()) b.metric_tolerance[m] = toleranceFrom(f, per, "tolerances.metrics", m.c_str());
  const nlohmann::json& runs = f.array(j, "", "runs");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    Baseline::Run run = baselineRunFrom(f, runs[i], JsonFields::index("runs", i));
    if (b.runs.count(run.label)) {
      const nlohmann::json got = run.label;
      f.bad(JsonFields::index("runs", i) + ".run", "a run label not already in the baseline", &got);
    }
    b.runs[run.label] = std::move(run);
  }
  return b;
}

std::pair<std::string, Tolerance> parseTolerance(const std::string& arg) {
  const std::size_t eq = arg.find('='), comma = arg.find(',', eq == std::string::npos ? 0 : eq);
  auto bad = [&]() {
    return InputError("command line: --tolerance '" + arg + "': expected METRIC=ABS,REL with ABS, REL >= 0 (e.g. max_ep=1e-6,1e-3)");
  };
  if (eq == std::string::npos || eq == 0 || comma == std::string::npos) throw bad();
  Tolerance t;
  try {
    std::size_t n1 = 0, n2 = 0;
    const std::string a = arg.substr(eq + 1, comma - eq - 1), r = arg.substr(comma + 1);
    t.abs = std::stod(a, &n1);
    t.rel = std::stod(r, &n2);
    if (n1 != a.size() || n2 != r.size()) throw bad();
  } catch (const std::logic_error&) {
    throw bad();
  }
  if (!(t.abs >= 0.0) || !(t.rel >= 0.0) || !std::isfinite(t.abs) || !std::isfinite(t.rel)) throw bad();
  return {arg.substr(0, eq), t};
}

std::string Drift::text() const {
  if (metric == "run") return fmt::format("{}: {}", run, new_value);
  return fmt::format("{}: {} was {}, now {}{}", run, metric, old_value, new_value,
                     tolerance.empty() ? "" : " (tolerance " + tolerance + ")");
}

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : " ") + x;
  return s.empty() ? "(none)" : s;
}

void compareMetrics(const Baseline::Run& old, const BatchRun& r, const Baseline& base,
                    const std::map<std::string, Tolerance>& overrides, BaselineComparison& out) {
  for (const auto& [name, was] : old.metrics) {
    const auto it = r.metrics.find(name);
    if (it == r.metrics.end()) {
      out.drifts.push_back({r.label(), name, formatNumber(was), "absent", ""});
      continue;
    }
    Tolerance t = base.default_tolerance;
    if (base.metric_tolerance.count(name)) t = base.metric_tolerance.at(name);
    if (overrides.count(name)) t = overrides.at(name);
    const double now = it->second;
    const bool same_nan = std::isnan(was) && std::isnan(now);
    const bool within = std::abs(now - was) <= t.abs + t.rel * std::abs(was);
    if (!same_nan && !within) {
      out.drifts.push_back({r.label(), name, formatNumber(was), formatNumber(now),
                            fmt::format("abs {} + rel {}", formatNumber(t.abs), formatNumber(t.rel))});
    }
  }
  for (const auto& [name, v] : r.metrics) {
    if (!old.metrics.count(name)) out.notes.push_back(fmt::format("{}: metric {} is new since the baseline", r.label(), name));
  }
}

}  // namespace

BaselineComparison compareBaseline(const Baseline& base, const std::vector<BatchRun>& runs,
                                   const std::vector<std::string>& all_labels,
                                   const std::map<std::string, Tolerance>& overrides) {
  BaselineComparison out;
  for (const BatchRun& r : runs) {
    if (r.status == "not_run") continue;
    const auto it = base.runs.find(r.label());
    if (it == base.runs.end()) {
      out.drifts.push_back({r.label(), "run", "", "a new run, not in the baseline", ""});
      continue;
    }
    const Baseline::Run& old = it->second;
    if (old.sets != r.sets) out.drifts.push_back({r.label(), "parameters", joined(old.sets), joined(r.sets), ""});
    if (old.status != r.status || old.exit_code != r.exit_code) {
      out.drifts.push_back({r.label(), "status", fmt::format("{} (exit {})", old.status, old.exit_code),
                            fmt::format("{} (exit {})", r.status, r.exit_code), ""});
    } else if (!r.passed()) {
      out.as_baseline.insert(r.index);
    }
    compareMetrics(old, r, base, overrides, out);
  }
  const std::set<std::string> labels(all_labels.begin(), all_labels.end());
  for (const auto& [label, run] : base.runs) {
    if (!labels.count(label)) out.drifts.push_back({label, "run", "", "in the baseline, missing from this batch", ""});
  }
  return out;
}

}  // namespace morpheus
