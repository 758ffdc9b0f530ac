// End-to-end tests of `morpheus-sim batch` and `merge`: validation before any run (every error
// reported, exit 2, nothing written), exit-code aggregation, sharding and merging equal to the
// unsharded batch, --jobs not changing results, and baseline drift.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"
namespace test_batch_cli {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

const std::string kExe = MORPHEUS_SIM_EXE;
const fs::path kSourceDir = MORPHEUS_SOURCE_DIR;
const std::string kVehicle = (kSourceDir / "scenarios" / "vehicles" / "morpheus.yaml").string();

CliResult sim(const std::vector<std::string>& args, const TempDir& tmp) { return runCommand(kExe, args, tmp); }

// A short closed-loop scenario: a 0.1 m step, its error within `max_ep` at the end.
std::string stepScenario(const std::string& name, double kp, const std::string& extra = "") {
  return "name: " + name + "\nduration: 1.0\nvehicle: " + kVehicle +
         "\ninitial_state: {position: [0, 0, 1]}\n"
         "controller: {type: geometric, rate: 500, gains: {kp: " +
         std::to_string(kp) +
         ", kv: 8.0, kR: 1.5, kw: 0.5}}\n"
         "trajectory:\n  type: setpoints\n  points:\n    - {t: 0.0, position: [0.1, 0, 1], rpy: [0, 0, 0]}\n"
         "output: {log_rate: 50}\n" +
         extra;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// batch.csv without the wall-time and real-time-factor columns (the only ones that may differ).
std::vector<std::vector<std::string>> csvWithoutTimes(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::size_t> drop;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (line.back() == ',') f.push_back("");
    if (rows.empty()) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == "wall_time" || f[i] == "real_time_factor") drop.push_back(i);
      }
      EXPECT_EQ(drop.size(), 2u);
    }
    for (std::size_t k = drop.size(); k-- > 0;) f.erase(f.begin() + static_cast<long>(drop[k]));
    rows.push_back(f);
  }
  return rows;
}

}  // namespace

// Every input error is reported (a bad key, an invalid sweep point, a missing path), exit 2,
// nothing written; a vehicles/ subdirectory is not taken for scenarios.
TEST(BatchCli, ValidatesEveryRunFirstAndReportsAllErrors) {
  TempDir tmp("morpheus_batch");
  const fs::path in = tmp.path() / "in";
  write(in / "good.yaml", stepScenario("good", 12.0));
  write(in / "bad_key.yaml", stepScenario("bad_key", 12.0, "outptu: {}\n"));
  write(in / "bad_sweep.yaml",
        stepScenario("bad_sweep", 12.0, "sweep:\n  parameters:\n    vehicle.mass: {values: [3.0, -1.0, -2.0]}\n"));
  write(in / "vehicles" / "v.yaml", "mass: 3.0\n");
  write(in / "notes.txt", "not a scenario\n");
  const fs::path out = tmp.path() / "out";
  const CliResult r = sim({"batch", in.string(), (tmp.path() / "missing.yaml").string(), "--out", out.string()}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "bad_key.yaml:11:1: 'outptu'")) << r.output;
  EXPECT_TRUE(contains(r.output, "bad_sweep.yaml: sweep run 1 (vehicle.mass=-1.0)")) << r.output;
  EXPECT_TRUE(contains(r.output, "bad_sweep.yaml: sweep run 2 (vehicle.mass=-2.0)")) << r.output;
  EXPECT_FALSE(contains(r.output, "sweep run 0")) << r.output;
  EXPECT_TRUE(contains(r.output, "missing.yaml: no such scenario file or directory")) << r.output;
  EXPECT_TRUE(contains(r.output, "4 input error(s); no run started, nothing written")) << r.output;
  EXPECT_FALSE(contains(r.output, "v.yaml")) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // Bad options: exit 2 too, nothing written.
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"batch", (in / "good.yaml").string(), "--shard", "3/3", "--out", out.string()},
           {"batch", (in / "good.yaml").string(), "--shard", "1", "--out", out.string()},
           {"batch", (in / "good.yaml").string(), "--jobs", "0", "--out", out.string()},
           {"batch", (in / "good.yaml").string(), "--tolerance", "max_ep", "--out", out.string()},
           {"batch", (in / "good.yaml").string(), "--baseline", (tmp.path() / "none.json").string(), "--out", out.string()}}) {
    const CliResult b = sim(args, tmp);
    EXPECT_EQ(b.code, 2) << args[2] << " " << args[3] << "\n" << b.output;
  }
  EXPECT_FALSE(fs::exists(out));
}

// 0 when every run passes; 1 with an expectation failed; 3 with a run that failed numerically
// (which wins over 1). Each run's status is in batch.csv.
TEST(BatchCli, ExitCodeAggregatesTheRuns) {
  TempDir tmp("morpheus_batch");
  const fs::path pass = tmp.path() / "pass.yaml", fail = tmp.path() / "fail.yaml", num = tmp.path() / "num.yaml";
  write(pass, stepScenario("pass", 12.0, "expect: {max_ep: {max: 0.11}}\n"));
  write(fail, stepScenario("fail", 12.0, "expect: {final_ep: {max: 1.0e-9}}\n"));
  write(num, stepScenario("num", 12.0, "limits: {max_speed: 0.01}\n"));
  const std::string out = (tmp.path() / "out").string();
  EXPECT_EQ(sim({"batch", pass.string(), "--out", out, "--quiet"}, tmp).code, 0);
  const CliResult one = sim({"batch", pass.string(), fail.string(), "--out", out}, tmp);
  EXPECT_EQ(one.code, 1) << one.output;
  EXPECT_TRUE(contains(one.output, "expectation failed: final_ep = ")) << one.output;
  const CliResult three = sim({"batch", fail.string(), pass.string(), num.string(), "--out", out, "--junit",
                               (tmp.path() / "j.xml").string()},
                              tmp);
  EXPECT_EQ(three.code, 3) << three.output;
  EXPECT_TRUE(contains(three.output, "3 runs, 1 passed, 1 expectation failed, 0 collision, 1 failed")) << three.output;
  const auto rows = csvWithoutTimes(fs::path(out) / "batch.csv");
  ASSERT_EQ(rows.size(), 4u);
  const std::vector<std::string>& head = rows[0];
  const auto col = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(head.begin(), head.end(), name) - head.begin());
  };
  EXPECT_EQ(rows[1][col("scenario")], "fail");
  EXPECT_EQ(rows[1][col("status")], "expectation_failed");
  EXPECT_EQ(rows[2][col("status")], "ok");
  EXPECT_EQ(rows[3][col("status")], "failed");
  EXPECT_EQ(rows[3][col("exit_code")], "3");
  const std::string junit = readFile(tmp.path() / "j.xml");
  EXPECT_TRUE(contains(junit, "<failure message=\"expectation failed: final_ep = ")) << junit;
  EXPECT_TRUE(contains(junit, "<error message=\"failed: ")) << junit;
}

// A sweep of 8 runs in three shards (separate processes, --jobs 1), merged, equals the unsharded
// batch run with --jobs 2 and with --jobs 1: runs, parameters, metrics, statuses.
TEST(BatchCli, ShardedAndMergedEqualsUnshardedAndJobsDoNotMatter) {
  TempDir tmp("morpheus_batch");
  const fs::path f = tmp.path() / "sweep.yaml";
  write(f, stepScenario("sweep", 12.0,
                        "expect: {max_ep: {max: 0.11}, final_ep: {max: 0.03}}\n"
                        "sweep:\n  seed: 5\n  count: 4\n  parameters:\n"
                        "    controller.gains.kp: {values: [4, 12]}\n"
                        "    vehicle.mass: {scale: true, uniform: [0.8, 1.2]}\n"));
  const std::string all = (tmp.path() / "all").string(), all1 = (tmp.path() / "all1").string();
  const int code = sim({"batch", f.string(), "--jobs", "2", "--out", all, "--quiet"}, tmp).code;
  EXPECT_TRUE(code == 0 || code == 1);
  EXPECT_EQ(sim({"batch", f.string(), "--jobs", "1", "--out", all1, "--quiet"}, tmp).code, code);
  const auto rows = csvWithoutTimes(fs::path(all) / "batch.csv");
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_EQ(rows, csvWithoutTimes(fs::path(all1) / "batch.csv"));
  std::vector<std::string> shards;
  for (int k = 0; k < 3; ++k) {
    shards.push_back((tmp.path() / ("s" + std::to_string(k))).string());
    EXPECT_LE(sim({"batch", f.string(), "--shard", std::to_string(k) + "/3", "--jobs", "1", "--out", shards.back(), "--quiet"}, tmp).code, 1);
  }
  const std::string merged = (tmp.path() / "merged").string();
  const CliResult m = sim({"merge", shards[2], shards[0], shards[1], "--out", merged}, tmp);
  EXPECT_EQ(m.code, code) << m.output;
  EXPECT_EQ(rows, csvWithoutTimes(fs::path(merged) / "batch.csv"));
  const nlohmann::json a = nlohmann::json::parse(readFile(fs::path(all) / "batch.json"));
  const nlohmann::json b = nlohmann::json::parse(readFile(fs::path(merged) / "batch.json"));
  EXPECT_EQ(a["batch_id"], b["batch_id"]);
  ASSERT_EQ(a["runs"].size(), b["runs"].size());
  for (std::size_t i = 0; i < a["runs"].size(); ++i) {
    for (const char* key : {"index", "scenario", "sweep_index", "sets", "parameters", "status", "exit_code", "metrics"}) {
      EXPECT_EQ(a["runs"][i][key], b["runs"][i][key]) << "run " << i << " " << key;
    }
  }
  // Refused: a shard twice, a shard missing.
  const CliResult dup = sim({"merge", shards[0], shards[0], shards[1], "--out", merged}, tmp);
  EXPECT_EQ(dup.code, 2);
  EXPECT_TRUE(contains(dup.output, "shard 0/3 given twice")) << dup.output;
  const CliResult miss = sim({"merge", shards[0], shards[1], "--out", merged}, tmp);
  EXPECT_EQ(miss.code, 2);
  EXPECT_TRUE(contains(miss.output, "missing shard(s) 2/3")) << miss.output;
}

// A deliberately changed gain in a copy of a scenario is caught as drift (exit 1, the metric,
// its old and new values named); the unchanged batch is not.
TEST(BatchCli, BaselineCatchesAChangedGain) {
  TempDir tmp("morpheus_batch");
  const fs::path orig = tmp.path() / "a" / "step.yaml", changed = tmp.path() / "b" / "step.yaml";
  write(orig, stepScenario("step", 12.0, "expect: {max_ep: {max: 0.11}}\n"));
  write(changed, stepScenario("step", 13.2, "expect: {max_ep: {max: 0.11}}\n"));
  const std::string base = (tmp.path() / "base.json").string(), out = (tmp.path() / "out").string();
  ASSERT_EQ(sim({"batch", orig.string(), "--out", out, "--write-baseline", base, "--quiet"}, tmp).code, 0);
  const CliResult same = sim({"batch", orig.string(), "--out", out, "--baseline", base}, tmp);
  EXPECT_EQ(same.code, 0) << same.output;
  EXPECT_TRUE(contains(same.output, "no drift")) << same.output;
  const CliResult drift = sim({"batch", changed.string(), "--out", out, "--baseline", base}, tmp);
  EXPECT_EQ(drift.code, 1) << drift.output;
  EXPECT_TRUE(contains(drift.output, "drift: step: rms_ep was ")) << drift.output;
  EXPECT_TRUE(contains(drift.output, "(tolerance abs 1e-9 + rel 1e-4)")) << drift.output;
  // A tolerance wide enough for the change accepts it.
  std::vector<std::string> args = {"batch", changed.string(), "--out", out, "--baseline", base};
  for (const char* m : {"rms_ep", "max_ep", "final_ep", "final_px", "max_psi", "max_theta", "final_psi", "final_theta",
                        "max_speed", "max_rate", "final_py", "final_pz", "min_pz", "max_pz", "max_residual",
                        "saturated_fraction", "seam_transits"}) {
    args.push_back(std::string("--tolerance=") + m + "=1,1");
  }
  const CliResult wide = sim(args, tmp);
  EXPECT_EQ(wide.code, 0) << wide.output;
}
}  // namespace test_batch_cli
