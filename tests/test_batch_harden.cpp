// Batch, merge, baselines and JUnit under hostile input and hostile process events: every field
// of batch.json and of a baseline validated (exit 2 naming the file and the field), a merge that
// would overwrite one of its inputs refused, a run's stale summary.json never reported as its
// result, runs dying with a SIGKILLed batch and stopping with a Ctrl-Z'd one, unwritable report
// paths found before the first run, JUnit XML well-formed whatever the text, interrupted runs
// kept out of the pass rate.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "cli_util.hpp"
#include "morpheus/batch/batch.hpp"
#include "morpheus/batch/batch_io.hpp"
#include "morpheus/batch/batch_report.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/io/yaml_reader.hpp"
extern char** environ;  // the process's environment (POSIX), at global scope

namespace test_batch_harden {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using namespace morpheus::test;

namespace {

const std::string kExe = MORPHEUS_SIM_EXE;
const fs::path kSourceDir = MORPHEUS_SOURCE_DIR;
const std::string kVehicle = (kSourceDir / "scenarios" / "vehicles" / "morpheus.yaml").string();

CliResult sim(const std::vector<std::string>& args, const TempDir& tmp) { return runCommand(kExe, args, tmp); }

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A closed-loop hover of `duration` s (logged at 10 Hz).
std::string hover(const std::string& name, double duration) {
  return "name: " + name + "\nduration: " + std::to_string(duration) + "\nvehicle: " + kVehicle +
         "\ninitial_state: {position: [0, 0, 1]}\n"
         "controller: {type: geometric, rate: 500, gains: {kp: 12, kv: 8.0, kR: 1.5, kw: 0.5}}\n"
         "trajectory:\n  type: setpoints\n  points:\n    - {t: 0.0, position: [0, 0, 1], rpy: [0, 0, 0]}\n"
         "output: {log_rate: 10}\n";
}

BatchRun makeRun(long index, const std::string& name, const std::string& status) {
  BatchRun r;
  r.index = index;
  r.scenario = name;
  r.file = name + ".yaml";
  r.dir = name;
  r.status = status;
  r.exit_code = status == "ok" ? 0 : status == "interrupted" ? 130 : 1;
  r.metrics = {{"max_ep", 0.01}, {"max_psi", 1e-3}};
  r.wall_time = 0.5;
  return r;
}

// Shard k of 2 of a batch of four runs, as batch.json text.
nlohmann::json shardJson(long k) {
  BatchSummary b;
  b.batch_id = "00000000000000aa";
  b.shard_k = k;
  b.shard_n = 2;
  b.total_runs = 4;
  for (long i = k; i < 4; i += 2) b.runs.push_back(makeRun(i, "r" + std::to_string(i), "ok"));
  return nlohmann::json::parse(batchJson(b));
}

std::string readError(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// ---- processes -------------------------------------------------------------------------------

pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> a = args;
  std::vector<char*> argv;
  for (std::string& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// /proc/PID/stat: the state letter and the parent pid ('?' when the process is gone).
char procState(pid_t pid, pid_t* ppid = nullptr) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t close = text.rfind(')');
  if (close == std::string::npos || close + 4 > text.size()) return '?';
  if (ppid) *ppid = std::atoi(text.c_str() + close + 4);
  return text[close + 2];
}

std::vector<pid_t> childrenOf(pid_t parent) {
  std::vector<pid_t> out;
  for (const fs::directory_entry& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    pid_t ppid = 0;
    const pid_t pid = std::atoi(name.c_str());
    if (procState(pid, &ppid) != '?' && ppid == parent) out.push_back(pid);
  }
  return out;
}

bool waitFor(const std::function<bool()>& cond, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (cond()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return cond();
}

// A batch of one long run started in the background; the run's pid once it has started.
struct LongBatch {
  TempDir tmp{"morpheus_batch_proc"};
  pid_t batch = -1, run = -1;
  LongBatch() {
    write(tmp.path() / "long.yaml", hover("long", 3000.0));
    batch = spawn({kExe, "batch", (tmp.path() / "long.yaml").string(), "--out", (tmp.path() / "out").string()},
                  (tmp.path() / "batch.log").string());
    waitFor([&] {
      const std::vector<pid_t> c = childrenOf(batch);
      if (!c.empty()) run = c[0];
      return run > 0 && procState(run) != '?' && fs::exists(tmp.path() / "out" / "long" / "run.log");
    }, 30.0);
  }
  ~LongBatch() {  // nothing left behind, whatever the test found
    if (run > 0 && procState(run) != '?') ::kill(run, SIGKILL);
    if (batch > 0) {
      ::kill(batch, SIGKILL);
      ::waitpid(batch, nullptr, 0);
    }
    if (run > 0) waitFor([&] { char s = procState(run); return s == '?' || s == 'Z'; }, 10.0);
  }
};

}  // namespace

// ---- A: batch.json validated; merge never overwrites an input --------------------------------

TEST(BatchJsonRead, EveryFieldIsCheckedNamingTheFileAndTheField) {
  TempDir tmp("morpheus_bj");
  const fs::path f = tmp.path() / "batch.json";
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](nlohmann::json& j) { j["shard"]["k"] = 2; }, "'shard.k': expected an integer in [0, 1], got 2"},
      {[](nlohmann::json& j) { j["shard"]["k"] = 1e12; }, "'shard.k'"},
      {[](nlohmann::json& j) { j["shard"]["k"] = 1000000000000LL; }, "'shard.k'"},
      {[](nlohmann::json& j) { j["shard"]["k"] = -1; }, "'shard.k'"},
      {[](nlohmann::json& j) { j["shard"]["k"] = "0"; }, "'shard.k'"},
      {[](nlohmann::json& j) { j["shard"]["n"] = 0; }, "'shard.n'"},
      {[](nlohmann::json& j) { j["shard"]["n"] = 1e12; }, "'shard.n'"},
      {[](nlohmann::json& j) { j["shard"].erase("n"); }, "'shard.n': expected a value, got nothing"},
      {[](nlohmann::json& j) { j["stopped_by_signal"] = 1000; }, "'stopped_by_signal': expected an integer in [0, 64]"},
      {[](nlohmann::json& j) { j["stopped_by_signal"] = -128; }, "'stopped_by_signal'"},
      {[](nlohmann::json& j) { j["total_runs"] = -1; }, "'total_runs'"},
      {[](nlohmann::json& j) { j["runs"][0]["index"] = 1; }, "'runs[0].index': expected the index of a run of shard 0/2"},
      {[](nlohmann::json& j) { j["runs"][0]["index"] = 40; }, "'runs[0].index'"},
      {[](nlohmann::json& j) { j["runs"][1]["status"] = "great"; }, "'runs[1].status': expected one of ok,"},
      {[](nlohmann::json& j) { j["runs"][1]["exit_code"] = 1.5; }, "'runs[1].exit_code'"},
      {[](nlohmann::json& j) { j["runs"][1]["dir"] = "../elsewhere"; }, "'runs[1].dir'"},
      {[](nlohmann::json& j) { j["runs"][1]["dir"] = "/etc"; }, "'runs[1].dir'"},
      {[](nlohmann::json& j) { j["runs"][0]["metrics"]["max_ep"] = "small"; }, "'runs[0].metrics.max_ep': expected a number or null"},
      {[](nlohmann::json& j) { j["runs"][0]["sets"] = {1}; }, "'runs[0].sets[0]': expected a string"},
      {[](nlohmann::json& j) { j["runs"][0]["failed_expectations"] = {{{"metric", "x"}}}; }, "'runs[0].failed_expectations[0].value'"},
      {[](nlohmann::json& j) { j["runs"] = nlohmann::json::object(); }, "'runs': expected an array"},
      {[](nlohmann::json& j) { j["runs"].push_back(j["runs"][0]); }, "'runs[2].index': expected an index not already given by runs[0]"},
      {[](nlohmann::json& j) { j["runs"][1]["index"] = 0; }, "'runs[1].index': expected an index not already given by runs[0]"},
      {[](nlohmann::json& j) { for (int r = 0; r < 3; ++r) j["runs"].push_back(j["runs"][0]); }, "'runs': expected at most total_runs"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = shardJson(0);
    c.edit(j);
    std::ofstream(f) << j.dump();
    const std::string msg = readError([&] { readBatchJson(f.string()); });
    EXPECT_TRUE(contains(msg, f.string() + ": field " + c.field)) << "expected field " << c.field << ", got: " << msg;
  }
  // A FIFO is refused, not opened (reading it would block).
  const fs::path fifo = tmp.path() / "fifo.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_TRUE(contains(readError([&] { readBatchJson(fifo.string()); }), "not a regular file"));
  // The unedited shard reads back.
  std::ofstream(f) << shardJson(0).dump();
  EXPECT_EQ(readBatchJson(f.string()).runs.size(), 2u);
}

TEST(BatchMergeCli, BadShardFieldsAreExit2NamingTheFileAndField) {
  TempDir tmp("morpheus_merge");
  auto shards = [&](const std::function<void(nlohmann::json&)>& edit0) {
    nlohmann::json s0 = shardJson(0), s1 = shardJson(1);
    edit0(s0);
    write(tmp.path() / "s0" / "batch.json", s0.dump());
    write(tmp.path() / "s1" / "batch.json", s1.dump());
    return sim({"merge", (tmp.path() / "s0").string(), (tmp.path() / "s1").string(), "--out", (tmp.path() / "m").string()}, tmp);
  };
  const CliResult ok = shards([](nlohmann::json&) {});
  EXPECT_EQ(ok.code, 0) << ok.output;
  for (const auto& [edit, field] : std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>>{
           {[](nlohmann::json& j) { j["shard"]["k"] = -1; }, "shard.k"},
           {[](nlohmann::json& j) { j["shard"]["k"] = 1e12; }, "shard.k"},
           {[](nlohmann::json& j) { j["shard"]["k"] = 5; }, "shard.k"},
           {[](nlohmann::json& j) { j["stopped_by_signal"] = 1000; }, "stopped_by_signal"},
           {[](nlohmann::json& j) { j["stopped_by_signal"] = -128; }, "stopped_by_signal"}}) {
    const CliResult r = shards(edit);
    EXPECT_EQ(r.code, 2) << field << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "s0/batch.json: field '" + field + "'")) << r.output;
  }
}

TEST(BatchMergeCli, AnOutputThatIsAnInputIsRefused) {
  TempDir tmp("morpheus_merge");
  const fs::path s0 = tmp.path() / "s0", s1 = tmp.path() / "s1";
  write(s0 / "batch.json", shardJson(0).dump());
  write(s1 / "batch.json", shardJson(1).dump());
  fs::create_directory_symlink(s0, tmp.path() / "link");
  const std::string before = readFile(s0 / "batch.json");
  for (const std::string& out : {s0.string(), (tmp.path() / "link").string(), (s1 / ".." / "s0").string(), s0.string() + "/"}) {
    const CliResult r = sim({"merge", s0.string(), s1.string(), "--out", out}, tmp);
    EXPECT_EQ(r.code, 2) << out << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "is the input")) << r.output;
    EXPECT_EQ(readFile(s0 / "batch.json"), before) << out;
  }
  EXPECT_EQ(outputIsAnInput((tmp.path() / "m").string(), {s0.string(), s1.string()}), "");
}

// ---- C: baselines validated; new and missing metrics always listed ---------------------------

TEST(BaselineRead, ToleranceAndFieldErrorsNameTheFileAndTheField) {
  TempDir tmp("morpheus_base");
  BatchSummary b;
  b.batch_id = "00000000000000aa";
  b.runs = {makeRun(0, "a", "ok")};
  b.total_runs = 1;
  const nlohmann::json good = nlohmann::json::parse(baselineJson(b, Baseline{}));
  const fs::path f = tmp.path() / "base.json";
  const std::vector<std::pair<std::function<void(nlohmann::json&)>, std::string>> cases = {
      {[](nlohmann::json& j) { j["tolerances"]["default"]["abs"] = -1e-9; }, "'tolerances.default.abs': expected a finite number >= 0"},
      {[](nlohmann::json& j) { j["tolerances"]["default"]["rel"] = nullptr; }, "'tolerances.default.rel'"},
      {[](nlohmann::json& j) { j["tolerances"]["default"]["rel"] = "1e-4"; }, "'tolerances.default.rel'"},
      {[](nlohmann::json& j) { j["tolerances"]["metrics"]["max_ep"] = {{"abs", 0}, {"rel", -0.5}}; }, "'tolerances.metrics.max_ep.rel'"},
      {[](nlohmann::json& j) { j["tolerances"]["metrics"]["max_ep"] = {{"abs", std::numeric_limits<double>::infinity()}, {"rel", 0}}; }, "'tolerances.metrics.max_ep.abs'"},
      {[](nlohmann::json& j) { j["runs"][0]["metrics"]["max_ep"] = true; }, "'runs[0].metrics.max_ep'"},
      {[](nlohmann::json& j) { j["runs"][0]["status"] = 3; }, "'runs[0].status': expected a string"},
      {[](nlohmann::json& j) { j["runs"][0]["exit_code"] = "0"; }, "'runs[0].exit_code'"},
      {[](nlohmann::json& j) { j["runs"].push_back(j["runs"][0]); }, "'runs[1].run': expected a run label not already"},
  };
  for (const auto& [edit, field] : cases) {
    nlohmann::json j = good;
    edit(j);
    std::ofstream(f) << j.dump();
    const std::string msg = readError([&] { readBaseline(f.string()); });
    EXPECT_TRUE(contains(msg, f.string() + ": field " + field)) << field << " got: " << msg;
  }
  std::ofstream(f) << good.dump();
  EXPECT_EQ(readBaseline(f.string()).runs.size(), 1u);
}

// A `format` of another type, or a document that is not an object, is "not a baseline" / "not a
// batch summary" (bad input), never a JSON library exception (fuzz_baseline found `"format": 0`).
TEST(BaselineRead, AFormatOfAnotherTypeIsNotABaseline) {
  TempDir tmp("morpheus_fmt");
  const fs::path f = tmp.path() / "x.json";
  for (const std::string doc : {R"({"format": 0})", R"({"format": null, "format_version": 1})", "[1, 2]", "7",
                                R"({"format": ["morpheus-baseline"]})"}) {
    std::ofstream(f) << doc;
    EXPECT_TRUE(contains(readError([&] { readBaseline(f.string()); }), "not a baseline")) << doc;
    EXPECT_TRUE(contains(readError([&] { readBatchJson(f.string()); }), "not a batch summary")) << doc;
  }
}

// A run's summary.json is read back as input: members of other types than ours give the defaults
// (status "error", no metrics, no failed expectations), never an exception.
TEST(BatchRunResult, ASummaryWithMembersOfOtherTypesIsReadWithoutThrowing) {
  TempDir tmp("morpheus_rr");
  const std::vector<std::string> docs = {
      R"({"status": 3, "metrics": [1, 2], "expectations": 5, "failure": "x", "collision": 1})",
      R"({"status": "expectation_failed", "expectations": [7, {"pass": "no", "value": 1, "max": "big", "min": []}, {"pass": false, "value": "a", "metric": 3}]})",
      R"({"status": "expectation_failed", "expectations": {"pass": false}, "run_id": 12, "expected_status": 0})"};
  for (const std::string& doc : docs) {
    std::ofstream(tmp.path() / "summary.json") << doc;
    BatchRun run;
    EXPECT_NO_THROW(readRunResult(run, tmp.path().string(), 0)) << doc;
    EXPECT_FALSE(run.status.empty()) << doc;
  }
  std::ofstream(tmp.path() / "summary.json") << docs[0];
  BatchRun run;
  readRunResult(run, tmp.path().string(), 0);
  EXPECT_EQ(run.status, "error");
  EXPECT_TRUE(run.metrics.empty());
}

TEST(BaselineCli, BadBaselineIsExit2AndMetricsNewOrMissingAreListedWithQuiet) {
  TempDir tmp("morpheus_base");
  const fs::path scen = tmp.path() / "h.yaml", base = tmp.path() / "base.json";
  write(scen, hover("h", 0.2));
  const std::string out = (tmp.path() / "out").string();
  ASSERT_EQ(sim({"batch", scen.string(), "--out", out, "--quiet", "--write-baseline", base.string()}, tmp).code, 0);
  nlohmann::json j = nlohmann::json::parse(readFile(base));
  // A metric the baseline does not have (it is new since), one only the baseline has.
  ASSERT_TRUE(j["runs"][0]["metrics"].contains("max_ep"));
  j["runs"][0]["metrics"].erase("max_ep");
  j["runs"][0]["metrics"]["retired_metric"] = 1.0;
  std::ofstream(base) << j.dump();
  const CliResult r = sim({"batch", scen.string(), "--out", out, "--quiet", "--baseline", base.string()}, tmp);
  EXPECT_EQ(r.code, 1) << r.output;  // the missing metric is a drift
  EXPECT_TRUE(contains(r.output, "metric max_ep is new since the baseline")) << r.output;
  EXPECT_TRUE(contains(r.output, "retired_metric was 1, now absent")) << r.output;
  // A negative tolerance: exit 2 before any run, naming the file and field.
  j["tolerances"]["default"]["abs"] = -1.0;
  std::ofstream(base) << j.dump();
  fs::remove_all(out);
  const CliResult bad = sim({"batch", scen.string(), "--out", out, "--baseline", base.string()}, tmp);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, base.string() + ": field 'tolerances.default.abs'")) << bad.output;
  EXPECT_FALSE(fs::exists(fs::path(out) / "h"));
}

// ---- C: JUnit well-formed for any text; interrupted runs out of the pass rate ---------------

namespace {
bool xmllintOk(const std::string& xml, const TempDir& tmp) {
  const fs::path f = tmp.path() / "j.xml";
  std::ofstream(f, std::ios::binary) << xml;
  const CliResult r = runCommand("xmllint", {"--noout", "--schema", (kSourceDir / "tests" / "junit.xsd").string(), f.string()}, tmp);
  if (r.code != 0) ADD_FAILURE() << r.output;
  return r.code == 0;
}
}  // namespace

TEST(BatchJunitXml, WellFormedWhateverTheNamesAndMessagesHold) {
  TempDir tmp("morpheus_junit");
  BatchSummary b;
  b.batch_id = "00000000000000aa";
  b.runs = {makeRun(0, "nonchar\xEF\xBF\xBE", "expectation_failed"), makeRun(1, "b", "collision"), makeRun(2, "c", "failed")};
  b.runs[0].failed = {{"max_ep\xEF\xBF\xBF", 0.2, "max 0.1", ""}};
  b.runs[1].message = "collision \xEF\xBF\xBF at \xED\xA0\x80 (a surrogate) \x01 \xC0\xAF (overlong)";
  const char nul_del[] = "nul \0 and \x7F del";  // a NUL inside: the length from the array
  b.runs[2].message = std::string(nul_del, sizeof nul_del - 1);
  b.total_runs = 3;
  const std::string x = junitXml(b);
  EXPECT_FALSE(contains(x, "\xEF\xBF\xBE")) << x;
  EXPECT_FALSE(contains(x, "\xEF\xBF\xBF")) << x;
  EXPECT_TRUE(xmllintOk(x, tmp));
  // Random bytes (seeded) in every text field: always well-formed and valid against the schema.
  std::mt19937 rng(20261220);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 40);
  for (int trial = 0; trial < 40; ++trial) {
    auto text = [&] {
      std::string s;
      for (int i = len(rng); i > 0; --i) s += static_cast<char>(byte(rng));
      return s;
    };
    BatchSummary r = b;
    for (BatchRun& run : r.runs) {
      run.scenario = text();
      run.message = text();
      run.file = text();
      for (FailedExpectation& f : run.failed) f.bound = text();
    }
    r.batch_id = text();
    ASSERT_TRUE(xmllintOk(junitXml(r), tmp)) << "trial " << trial;
  }
}

TEST(BatchTotals, InterruptedRunsAreReportedApartFromFailures) {
  BatchSummary b;
  b.batch_id = "00000000000000aa";
  b.runs = {makeRun(0, "a", "ok"), makeRun(1, "b", "interrupted"), makeRun(2, "c", "interrupted")};
  b.total_runs = 3;
  const BatchTotals t = batchTotals(b.runs);
  EXPECT_EQ(t.failed, 0);
  EXPECT_EQ(t.interrupted, 2);
  const std::string text = totalsText(b, 0.0);
  EXPECT_TRUE(contains(text, "3 runs, 1 passed, 0 expectation failed, 0 collision, 0 failed, 2 interrupted")) << text;
  EXPECT_TRUE(contains(text, "pass rate 100.0 % (1 of 1 completed runs)")) << text;
  EXPECT_TRUE(contains(junitXml(b), "errors=\"0\" skipped=\"2\"")) << junitXml(b);
}

// ---- B: stale summaries, run start failures, unwritable report paths ------------------------

TEST(BatchRunsCli, AStaleSummaryIsNeverReportedAsTheRunsResult) {
  TempDir tmp("morpheus_stale");
  const fs::path scen = tmp.path() / "h.yaml";
  write(scen, hover("h", 0.2));
  const std::string out = (tmp.path() / "out").string();
  ASSERT_EQ(sim({"batch", scen.string(), "--out", out, "--quiet"}, tmp).code, 0);
  ASSERT_TRUE(fs::exists(fs::path(out) / "h" / "summary.json"));  // an ok summary from the first batch
  // The run's directory held by another process: the run cannot start (exit 2).
  const DirectoryLock held((fs::path(out) / "h").string());
  const CliResult r = sim({"batch", scen.string(), "--out", out}, tmp);
  EXPECT_NE(r.code, 0) << r.output;
  const nlohmann::json b = nlohmann::json::parse(readFile(fs::path(out) / "batch.json"));
  EXPECT_EQ(b["runs"][0]["status"], "error") << b.dump(1);
  EXPECT_EQ(b["runs"][0]["exit_code"], 2);
  EXPECT_TRUE(contains(b["runs"][0]["message"].get<std::string>(), "in use")) << b.dump(1);
}

TEST(BatchRunsCli, UnwritableReportPathsAreFoundBeforeTheFirstRun) {
  TempDir tmp("morpheus_unwritable");
  const fs::path scen = tmp.path() / "h.yaml";
  write(scen, hover("h", 0.2));
  for (const char* opt : {"--junit", "--write-baseline"}) {
    for (const std::string& path : {(tmp.path() / "no_such_dir" / "r.xml").string(), tmp.path().string()}) {
      const fs::path out = tmp.path() / "out";
      fs::remove_all(out);
      const CliResult r = sim({"batch", scen.string(), "--out", out.string(), opt, path}, tmp);
      EXPECT_EQ(r.code, 2) << opt << " " << path << ": " << r.output;
      EXPECT_TRUE(contains(r.output, path)) << r.output;
      EXPECT_FALSE(fs::exists(out / "h")) << opt << " " << path << ": a run started";
    }
  }
  // A report inside the output directory, which the batch creates, is fine.
  const fs::path out = tmp.path() / "fresh" / "out";
  const CliResult ok = sim({"batch", scen.string(), "--out", out.string(), "--quiet", "--junit", (out / "j.xml").string()}, tmp);
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(out / "j.xml"));
  const fs::path s0 = tmp.path() / "s0";
  write(s0 / "batch.json", shardJson(0).dump());
  const CliResult m = sim({"merge", s0.string(), "--out", (tmp.path() / "m").string(), "--junit", tmp.path().string()}, tmp);
  EXPECT_EQ(m.code, 2) << m.output;
}

// ---- B: runs die with their batch and stop with it -------------------------------------------

TEST(BatchProcessesCli, RunsDieWhenTheBatchIsKilled) {
  LongBatch lb;
  ASSERT_GT(lb.run, 0) << readFile(lb.tmp.path() / "batch.log");
  ASSERT_EQ(::kill(lb.batch, SIGKILL), 0);
  ::waitpid(lb.batch, nullptr, 0);
  lb.batch = -1;
  // Reparented and then ended by SIGTERM (PR_SET_PDEATHSIG): gone, or a zombie of its new parent.
  EXPECT_TRUE(waitFor([&] { const char s = procState(lb.run); return s == '?' || s == 'Z'; }, 15.0))
      << "the run " << lb.run << " outlived its SIGKILLed batch (state " << procState(lb.run) << ")";
}

TEST(BatchProcessesCli, CtrlZStopsTheRunsAndContinueResumesThem) {
  LongBatch lb;
  ASSERT_GT(lb.run, 0) << readFile(lb.tmp.path() / "batch.log");
  ASSERT_EQ(::kill(lb.batch, SIGTSTP), 0);
  EXPECT_TRUE(waitFor([&] { return procState(lb.run) == 'T' && procState(lb.batch) == 'T'; }, 10.0))
      << "run state " << procState(lb.run) << ", batch state " << procState(lb.batch);
  ASSERT_EQ(::kill(lb.batch, SIGCONT), 0);
  EXPECT_TRUE(waitFor([&] { return procState(lb.run) != 'T' && procState(lb.batch) != 'T'; }, 10.0))
      << "run state " << procState(lb.run) << ", batch state " << procState(lb.batch);
  // Then a clean stop: the run interrupted, the batch exits 128 + SIGINT.
  ASSERT_EQ(::kill(lb.batch, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(lb.batch, &status, 0), lb.batch);
  lb.batch = -1;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130) << readFile(lb.tmp.path() / "batch.log");
  const nlohmann::json b = nlohmann::json::parse(readFile(lb.tmp.path() / "out" / "batch.json"));
  EXPECT_EQ(b["totals"]["interrupted"], 1) << b.dump(1);
  EXPECT_EQ(b["totals"]["failed"], 0) << b.dump(1);
}
}  // namespace test_batch_harden
