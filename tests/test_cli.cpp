// End-to-end tests of the morpheus-sim command line: exit codes, error messages with
// FILE:LINE:COL positions, and the files a run writes (or, on bad input, does not write).
//
// The malformed-input corpus lives in tests/malformed/*.yaml (vehicle files they reference in
// tests/malformed/vehicles/). Each corpus file begins with two comment lines:
//   # expect: <fragment the error message must contain>
//   # at: <path relative to tests/malformed>:LINE:COL [| <alternative>:LINE:COL ...]
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"

namespace fs = std::filesystem;

#include "cli_util.hpp"
namespace test_cli {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

const std::string kExe = MORPHEUS_SIM_EXE;
const fs::path kSourceDir = MORPHEUS_SOURCE_DIR;
const fs::path kMalformedDir = kSourceDir / "tests" / "malformed";
const fs::path kScenarioDir = kSourceDir / "scenarios";
const fs::path kHover = kScenarioDir / "open_loop_hover.yaml";

CliResult runSim(const std::vector<std::string>& args, const TempDir& tmp) { return runCommand(kExe, args, tmp); }


std::vector<std::string> split(const std::string& s, const std::string& sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = s.find(sep, start);
    parts.push_back(s.substr(start, pos == std::string::npos ? std::string::npos : pos - start));
    if (pos == std::string::npos) break;
    start = pos + sep.size();
  }
  return parts;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// The value of the comment "# KEY: VALUE" among the leading comment lines, or "".
std::string headerValue(const fs::path& file, const std::string& key) {
  const std::string prefix = "# " + key + ":";
  for (const auto& line : lines(readFile(file))) {
    if (line.rfind("#", 0) != 0) break;
    if (line.rfind(prefix, 0) == 0) return trim(line.substr(prefix.size()));
  }
  return "";
}

std::vector<fs::path> yamlFilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool hasPartialFile(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    if (contains(entry.path().filename().string(), ".partial")) return true;
  }
  return false;
}

const std::regex kPositionRe(R"(\.yaml:[0-9]+:[0-9]+:)");

// ---- malformed corpus --------------------------------------------------------------------

TEST(CliMalformedCorpus, HasAtLeastTwentyAnnotatedFiles) {
  const auto files = yamlFilesIn(kMalformedDir);
  EXPECT_GE(files.size(), 20u) << "in " << kMalformedDir;
  for (const auto& f : files) {
    const std::vector<std::string> head = lines(readFile(f));
    ASSERT_FALSE(head.empty()) << f;
    EXPECT_EQ(head[0].rfind("# expect: ", 0), 0u) << f << ": the first line must be '# expect: <fragment>'";
    EXPECT_FALSE(headerValue(f, "expect").empty()) << f;
    EXPECT_FALSE(headerValue(f, "at").empty()) << f << ": needs a '# at: FILE:LINE:COL' line";
  }
}

class CliMalformed : public ::testing::TestWithParam<fs::path> {};

TEST_P(CliMalformed, RejectedWithPositionAndNothingWritten) {
  const fs::path file = GetParam();
  const std::string expect = headerValue(file, "expect");
  const std::string at = headerValue(file, "at");
  ASSERT_FALSE(expect.empty()) << file << " has no '# expect:' line";
  ASSERT_FALSE(at.empty()) << file << " has no '# at:' line";

  TempDir tmp;
  const fs::path out = tmp.path() / "x";
  const CliResult r = runSim({file.string(), "--out", out.string(), "--quiet"}, tmp);
  SCOPED_TRACE("morpheus-sim " + file.string() + " said: " + r.output);

  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.output, "error: ")) << "no 'error: ' prefix";
  EXPECT_FALSE(contains(r.output, "internal error")) << "an internal error instead of an input error";
  EXPECT_TRUE(contains(r.output, expect)) << "expected the fragment: " << expect;
  EXPECT_TRUE(std::regex_search(r.output, kPositionRe)) << "no FILE.yaml:LINE:COL: position";

  // The position must be the defect's: one of the '# at:' alternatives, as a full path suffix.
  bool at_ok = false;
  for (const std::string& alt : split(at, "|")) {
    if (contains(r.output, "/" + trim(alt) + ":")) at_ok = true;
  }
  EXPECT_TRUE(at_ok) << "expected the position " << at;

  EXPECT_FALSE(fs::exists(out)) << "bad input must not create the output directory " << out;

  // `validate` rejects the file the same way.
  const CliResult v = runSim({"validate", file.string()}, tmp);
  EXPECT_EQ(v.code, 2) << v.output;
  EXPECT_TRUE(contains(v.output, expect)) << v.output;
}

std::string corpusTestName(const ::testing::TestParamInfo<fs::path>& info) {
  std::string name = info.param.stem().string();
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Cli, CliMalformed, ::testing::ValuesIn(yamlFilesIn(kMalformedDir)), corpusTestName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(CliMalformed);

// ---- valid scenarios and normal runs -------------------------------------------------------

TEST(CliValidate, EveryShippedScenarioIsValid) {
  const auto files = yamlFilesIn(kScenarioDir);
  ASSERT_FALSE(files.empty()) << "no scenarios in " << kScenarioDir;
  TempDir tmp;
  for (const auto& f : files) {
    const CliResult r = runSim({"validate", f.string()}, tmp);
    EXPECT_EQ(r.code, 0) << f << ": " << r.output;
    EXPECT_TRUE(contains(r.output, ": ok")) << f << ": " << r.output;
  }
}

TEST(CliRun, OpenLoopHoverWritesTrajectoryAndSummary) {
  TempDir tmp;
  const fs::path out = tmp.path() / "hover";
  const CliResult r = runSim({kHover.string(), "--out", out.string(), "--quiet"}, tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(contains(r.output, "error")) << r.output;

  const fs::path csv = out / "trajectory.csv";
  const fs::path summary = out / "summary.json";
  ASSERT_TRUE(fs::is_regular_file(csv));
  ASSERT_TRUE(fs::is_regular_file(summary));
  EXPECT_FALSE(hasPartialFile(out)) << "a .partial file was left in " << out;

  const std::vector<std::string> rows = lines(readFile(csv));
  ASSERT_GE(rows.size(), 2u) << "trajectory.csv has no data rows";
  const std::vector<std::string> header = split(rows[0], ",");
  const std::vector<std::string> state = {"t",  "px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy",
                                          "qz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty", "tz"};
  ASSERT_GE(header.size(), state.size());
  for (std::size_t i = 0; i < state.size(); ++i) EXPECT_EQ(header[i], state[i]) << "column " << i;
  for (int arm = 1; arm <= 4; ++arm) {
    for (const char* f : {"alpha", "beta", "omega", "thrust"}) {
      const std::string col = f + std::to_string(arm);
      EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << "no per-arm column " << col;
    }
  }
  for (std::size_t i = 1; i < rows.size(); ++i) {
    ASSERT_EQ(split(rows[i], ",").size(), header.size()) << "row " << i << ": " << rows[i];
  }
  // 5 s logged at 100 Hz: t = 0, 0.01, ..., 5.
  EXPECT_EQ(rows.size() - 1, 501u);

  const std::string json = readFile(summary);
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("status"\s*:\s*"ok")"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("csv_rows"\s*:\s*501\b)"))) << json;
}

TEST(CliRun, SetIntegratorMethodRk4) {
  TempDir tmp;
  const fs::path out = tmp.path() / "rk4";
  const CliResult r =
      runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "integrator.method=rk4"}, tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string json = readFile(out / "summary.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("method"\s*:\s*"rk4")"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("status"\s*:\s*"ok")"))) << json;
  EXPECT_FALSE(hasPartialFile(out));
}

// output.writer_thread: inline, on a writer thread and auto write the same bytes; summary.json
// records what auto resolved to: inline below kAutoWriterThreadRows rows, else a thread when the
// process may use two or more CPUs (pinned to one CPU with taskset, where the machine has it, it
// must resolve to inline).
TEST(CliRun, WriterThreadModesWriteTheSameCsv) {
  TempDir tmp;
  const fs::path scenario = kScenarioDir / "flip.yaml";
  // 2 s at 1 kHz: 2001 rows, just above the automatic threshold.
  static_assert(morpheus::kAutoWriterThreadRows <= 2001, "the test's run must reach the automatic threshold");
  auto run = [&](const std::string& mode, const std::string& log_rate, const std::string& prefix = "") {
    const fs::path out = tmp.path() / ("wt_" + mode + "_" + log_rate + (prefix.empty() ? "" : "_pinned"));
    std::string cmd = prefix + shellQuote(kExe) + " " + shellQuote(scenario.string()) + " --quiet --out " +
                      shellQuote(out.string()) + " --set duration=2 --set output.log_rate=" + log_rate +
                      " --set output.writer_thread=" + mode + " >/dev/null 2>&1";
    const int rc = std::system(cmd.c_str());
    // 1: the flip's expectations are not met in 2 s, which is not what this test is about
    EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) <= 1) << cmd;
    return std::make_pair(readFile(out / "trajectory.csv"), readFile(out / "summary.json"));
  };
  const std::string yes = "\"csv_writer_thread\": true", no = "\"csv_writer_thread\": false";
  const auto inline_run = run("false", "1000"), thread_run = run("true", "1000"), auto_run = run("auto", "1000");
  ASSERT_EQ(lines(inline_run.first).size(), 2002u);  // the header and 2001 rows
  EXPECT_EQ(thread_run.first, inline_run.first);
  EXPECT_EQ(auto_run.first, inline_run.first);
  EXPECT_TRUE(contains(inline_run.second, no)) << inline_run.second;
  EXPECT_TRUE(contains(thread_run.second, yes)) << thread_run.second;
  const bool many_cpus = morpheus::useWriterThread(morpheus::OutputConfig{}, morpheus::kAutoWriterThreadRows);
  EXPECT_TRUE(contains(auto_run.second, many_cpus ? yes : no)) << auto_run.second;
  const auto short_run = run("auto", "100");  // 201 rows: inline whatever the machine
  EXPECT_TRUE(contains(short_run.second, no)) << short_run.second;
  // Pinned to one CPU of this process's own mask (CPU 0 need not be in it).
  cpu_set_t set;
  CPU_ZERO(&set);
  int first_cpu = -1;
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    for (int c = 0; c < CPU_SETSIZE && first_cpu < 0; ++c) {
      if (CPU_ISSET(c, &set)) first_cpu = c;
    }
  }
  if (first_cpu >= 0 && std::system("command -v taskset >/dev/null 2>&1") == 0) {
    const auto pinned = run("auto", "1000", "taskset -c " + std::to_string(first_cpu) + " ");
    EXPECT_EQ(pinned.first, inline_run.first);
    EXPECT_TRUE(contains(pinned.second, no)) << pinned.second;
  }
}

TEST(CliRun, FailedExpectationExitsOne) {
  TempDir tmp;
  const fs::path out = tmp.path() / "expect";
  const CliResult r =
      runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "expect.max_speed.max=0.0001"}, tmp);
  EXPECT_EQ(r.code, 1) << r.output;
  const std::string json = readFile(out / "summary.json");
  EXPECT_FALSE(std::regex_search(json, std::regex(R"("status"\s*:\s*"ok")"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("pass"\s*:\s*false)"))) << json;
}

// ---- command-line errors ------------------------------------------------------------------

TEST(CliSet, WrongTypeNamesTheSetArgument) {
  TempDir tmp;
  const fs::path out = tmp.path() / "x";
  const CliResult r = runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "duration=abc"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--set duration=abc")) << r.output;
  EXPECT_TRUE(contains(r.output, "expected a finite number")) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliSet, UnknownKeyIsRejected) {
  TempDir tmp;
  const fs::path out = tmp.path() / "x";
  const CliResult r = runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "controller.kp=1"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--set controller.kp=1")) << r.output;
  EXPECT_TRUE(contains(r.output, "did you mean") || contains(r.output, "unknown key")) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliSet, MisspelledKeyGetsASuggestion) {
  TempDir tmp;
  const CliResult r = runSim({"validate", kHover.string(), "--set", "integrator.rtoll=1e-6"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "did you mean 'rtol'")) << r.output;
}

TEST(CliSet, ValidateAcceptsAGoodOverride) {
  TempDir tmp;
  const CliResult r = runSim({"validate", kHover.string(), "--set", "duration=2"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "2 s")) << r.output;
}

// Cross-field vehicle checks (speed_min < speed_max, servo ranges within +-pi) on a value that
// came from --set must name the --set argument, like every other --set error.
TEST(CliSet, VehicleRangeErrorFromOverrideNamesTheSetArgument) {
  TempDir tmp;
  for (const std::string arg : {"vehicle.rotor.speed_min=2000", "vehicle.servo.alpha_max=4"}) {
    const CliResult r = runSim({"validate", kHover.string(), "--set", arg}, tmp);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_TRUE(contains(r.output, "--set " + arg)) << "the message should name '--set " << arg << "': " << r.output;
  }
}

// A scenario without a `vehicle` key uses the built-in vehicle; --set vehicle.KEY overrides it.
TEST(CliSet, VehicleOverrideWithoutVehicleKey) {
  TempDir tmp;
  const fs::path scenario = tmp.path() / "no_vehicle.yaml";
  std::ofstream(scenario) << "name: no_vehicle\n"
                             "duration: 0.1\n"
                             "controller:\n"
                             "  type: open_loop\n"
                             "  schedule:\n"
                             "    - {t: 0.0, alpha: [0, 0, 0, 0], beta: [0, 0, 0, 0], omega: [600, 600, 600, 600]}\n";
  const CliResult plain = runSim({"validate", scenario.string()}, tmp);
  EXPECT_EQ(plain.code, 0) << plain.output;
  const CliResult r = runSim({"validate", scenario.string(), "--set", "vehicle.mass=2"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "vehicle mass 2 kg")) << r.output;
}

TEST(CliErrors, MissingScenarioFileExitsTwo) {
  TempDir tmp;
  const fs::path missing = tmp.path() / "no_such_scenario.yaml";
  const fs::path out = tmp.path() / "x";
  const CliResult r = runSim({missing.string(), "--out", out.string(), "--quiet"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, missing.string())) << r.output;
  EXPECT_FALSE(fs::exists(out));
  const CliResult v = runSim({"validate", missing.string()}, tmp);
  EXPECT_EQ(v.code, 2) << v.output;
}

TEST(CliErrors, NoScenarioArgumentExitsTwo) {
  TempDir tmp;
  const CliResult r = runSim({}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
}

TEST(CliHelp, HelpExitsZero) {
  TempDir tmp;
  const CliResult r = runSim({"--help"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "morpheus-sim")) << r.output;
  EXPECT_TRUE(contains(r.output, "--set")) << r.output;
  const CliResult v = runSim({"validate", "--help"}, tmp);
  EXPECT_EQ(v.code, 0) << v.output;
}

}  // namespace

// Numerical failure: CVODE allowed one internal step per tick cannot reach the tick's end. The
// run stops with exit 3 and a diagnostic; trajectory.csv keeps the rows up to the failure (valid
// CSV), and summary.json says the run failed and why.
TEST(CliRun, IntegratorFailureExitsThreeAndKeepsWhatWasLogged) {
  TempDir tmp;
  const fs::path out = tmp.path() / "fail";
  const CliResult r = runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "integrator.max_steps=1",
                              "--set", "integrator.continue_history=false"},
                             tmp);
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "simulation failed at t = ")) << r.output;
  EXPECT_TRUE(contains(r.output, "CV_TOO_MUCH_WORK")) << r.output;
  EXPECT_TRUE(contains(r.output, "last command")) << r.output;
  const std::vector<std::string> rows = lines(readFile(out / "trajectory.csv"));
  ASSERT_GE(rows.size(), 2u);  // the header and the row at t = 0
  const std::size_t ncol = split(rows[0], ",").size();
  for (std::size_t i = 1; i < rows.size(); ++i) EXPECT_EQ(split(rows[i], ",").size(), ncol) << rows[i];
  const std::string json = readFile(out / "summary.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("status"\s*:\s*"failed")"))) << json;
  EXPECT_TRUE(contains(json, "CV_TOO_MUCH_WORK")) << json;
  EXPECT_FALSE(hasPartialFile(out));
}

// An error inside a sequence given by --set names the --set argument, not a position in the file.
TEST(CliSet, ErrorInsideAnOverriddenSequenceNamesTheSetArgument) {
  TempDir tmp;
  const CliResult r = runSim({"validate", kHover.string(), "--set", "controller.schedule=[1,2]"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--set controller.schedule=[1,2]")) << r.output;
  EXPECT_FALSE(contains(r.output, "open_loop_hover.yaml:")) << r.output;
}

// A log interval longer than the run (or an absurd one) is bad input, not a one-row CSV.
TEST(CliSet, LogRateBelowOneOverDurationIsRejected) {
  TempDir tmp;
  // 1e-300 is below the key's range (schema: [1e-9, 1e6] Hz); 0.1 Hz is below 1 / duration.
  for (const char* v : {"output.log_rate=1e-300", "output.log_rate=0.1"}) {
    const CliResult r = runSim({"validate", kHover.string(), "--set", v}, tmp);
    EXPECT_EQ(r.code, 2) << v << ": " << r.output;
    EXPECT_TRUE(contains(r.output, "log_rate >= 1 / duration") || contains(r.output, "expected a number in [1e-9, 1e6] Hz"))
        << r.output;
  }
}

namespace {
const fs::path kClosedHover = kScenarioDir / "hover.yaml";

// Every data row of a CSV has the header's number of fields and parses as numbers.
void expectValidCsv(const fs::path& csv) {
  const std::vector<std::string> rows = lines(readFile(csv));
  ASSERT_GE(rows.size(), 2u) << csv;
  const std::size_t ncol = split(rows[0], ",").size();
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto f = split(rows[i], ",");
    ASSERT_EQ(f.size(), ncol) << "row " << i << ": " << rows[i];
    for (const auto& v : f) {
      char* end = nullptr;
      std::strtod(v.c_str(), &end);
      ASSERT_TRUE(end && *end == '\0' && !v.empty()) << "row " << i << ": '" << v << "'";
    }
  }
}
}  // namespace

// Forced numerical failures stop with exit 3, name the check, keep a valid CSV up to the failure
// and mark summary.json failed and partial.
TEST(CliFailure, StiffRotorLagFailsTheIntegrator) {
  TempDir tmp;
  const fs::path out = tmp.path() / "stiff";
  // Integrated numerically (exact_actuators off), a 0.1 us rotor lag is too stiff for Adams.
  const CliResult r = runSim({kClosedHover.string(), "--out", out.string(), "--quiet", "--set",
                              "vehicle.rotor.time_constant=1e-7", "--set", "initial_state.rpy=[0.1,0,0]", "--set",
                              "integrator.exact_actuators=false"},
                             tmp);
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "check 'integrator'")) << r.output;
  expectValidCsv(out / "trajectory.csv");
  const std::string json = readFile(out / "summary.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("status"\s*:\s*"failed")"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("partial"\s*:\s*true)"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("check"\s*:\s*"integrator")"))) << json;
}

// Solved in closed form (the default), the same stiff lag is no burden: the rotors simply follow
// their commands almost at once, and the run completes.
TEST(CliFailure, StiffRotorLagIsExactWithExactActuators) {
  TempDir tmp;
  const fs::path out = tmp.path() / "stiff_exact";
  const CliResult r = runSim({kClosedHover.string(), "--out", out.string(), "--quiet", "--set",
                              "vehicle.rotor.time_constant=1e-7", "--set", "initial_state.rpy=[0.1,0,0]"},
                             tmp);
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.output;
  const std::string json = readFile(out / "summary.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("exact_actuators"\s*:\s*true)"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("partial"\s*:\s*false)"))) << json;
}

TEST(CliFailure, DivergenceBoundStopsTheRun) {
  TempDir tmp;
  const fs::path out = tmp.path() / "div";
  const CliResult r = runSim({kClosedHover.string(), "--out", out.string(), "--quiet", "--set", "limits.max_position=1.5",
                              "--set", "trajectory.points.0.position=[0,0,1.6]"},
                             tmp);
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "exceeds limits.max_position = 1.5 m")) << r.output;
  expectValidCsv(out / "trajectory.csv");
  const std::string json = readFile(out / "summary.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("check"\s*:\s*"divergence")"))) << json;
}

// A NaN through --set is bad input (exit 2, nothing written), caught before the run starts.
TEST(CliFailure, NanThroughSetIsBadInput) {
  TempDir tmp;
  const fs::path out = tmp.path() / "nan";
  const CliResult r = runSim({kClosedHover.string(), "--out", out.string(), "--set", "controller.gains.kp=.nan"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "--set controller.gains.kp=.nan")) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// SIGTERM during a long run: exit 128 + 15, trajectory.csv complete up to the stop (valid CSV),
// summary.json says interrupted and partial.
TEST(CliSignal, TermDuringLongRunFlushesAndMarksPartial) {
  TempDir tmp;
  const fs::path out = tmp.path() / "long";
  const fs::path log = tmp.path() / "log.txt";
  const std::string cmd = shellQuote(kExe) + " " + shellQuote(kClosedHover.string()) + " --out " +
                          shellQuote(out.string()) + " --quiet --set duration=36000" +
                          " --set 'initial_state.position=[0.02,0,1]' > " + shellQuote(log.string()) +
                          " 2>&1 & pid=$!; sleep 1; kill -TERM $pid; wait $pid; echo $? >> " +
                          shellQuote(log.string());
  ASSERT_EQ(std::system(("bash -c " + shellQuote(cmd)).c_str()), 0);
  const std::vector<std::string> out_lines = lines(readFile(log));
  ASSERT_FALSE(out_lines.empty());
  EXPECT_EQ(trim(out_lines.back()), "143") << readFile(log);
  expectValidCsv(out / "trajectory.csv");
  EXPECT_FALSE(hasPartialFile(out));
  const std::string json = readFile(out / "summary.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("status"\s*:\s*"interrupted")"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("partial"\s*:\s*true)"))) << json;
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("stopped_by_signal"\s*:\s*15)"))) << json;
}

// A closed-loop run writes every column the contract requires, and summary.json the vehicle as
// simulated and the required metrics.
TEST(CliRun, ClosedLoopCsvHasTheContractColumns) {
  TempDir tmp;
  const fs::path out = tmp.path() / "hover";
  const CliResult r = runSim({kClosedHover.string(), "--out", out.string(), "--quiet", "--set", "duration=1"}, tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<std::string> rows = lines(readFile(out / "trajectory.csv"));
  const std::vector<std::string> header = split(rows.at(0), ",");
  std::vector<std::string> required = {"t",    "px",   "py",   "pz",   "vx",     "vy",     "vz",     "qw",
                                       "qx",   "qy",   "qz",   "wx",   "wy",     "wz",     "px_d",   "py_d",
                                       "pz_d", "qw_d", "qx_d", "qy_d", "qz_d",   "ep",     "psi",    "theta",
                                       "fx",   "fy",   "fz",   "tx",   "ty",     "tz",     "fx_cmd", "fy_cmd",
                                       "fz_cmd", "tx_cmd", "ty_cmd", "tz_cmd"};
  for (int i = 1; i <= 4; ++i) {
    for (const char* f : {"alpha%d", "beta%d", "omega%d", "alpha%d_cmd", "beta%d_cmd", "omega%d_cmd", "thrust%d"}) {
      char name[32];
      std::snprintf(name, sizeof(name), f, i);
      required.emplace_back(name);
    }
  }
  for (const auto& c : required) {
    EXPECT_NE(std::find(header.begin(), header.end(), c), header.end()) << "missing column " << c;
  }
  expectValidCsv(out / "trajectory.csv");
  const std::string json = readFile(out / "summary.json");
  for (const char* key : {"\"max_psi\"", "\"max_theta\"", "\"rms_ep\"", "\"max_ep\"", "\"arm_positions\"",
                          "\"inertia\"", "\"gravity\"", "\"rhs_evals\"", "\"real_time_factor\""}) {
    EXPECT_TRUE(contains(json, key)) << key;
  }
}

// Output failures are bad input/environment (exit 2) with a clear message, and leave nothing that
// looks complete: an output directory that cannot be created, and writes that fail
// (FailedWriteLeavesNoFinishedLookingFile below).
TEST(CliOutput, UncreatableOutputDirectory) {
  TempDir tmp;
  const fs::path file = tmp.path() / "a_file";
  std::ofstream(file) << "x";
  const CliResult r = runSim({kClosedHover.string(), "--out", (file / "sub").string(), "--quiet"}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, "cannot create the output directory")) << r.output;
}

// An allocation that cannot be met: the flip passes gimbal lock, where the hybrid's alpha step
// limit leaves a transient residual of several newtons; with limits.max_residual below it the
// run stops with exit 3 and check 'allocation'.
TEST(CliFailure, AllocationResidualBoundStopsTheRun) {
  TempDir tmp;
  const fs::path out = tmp.path() / "alloc";
  const CliResult r = runSim({(kScenarioDir / "flip.yaml").string(), "--out", out.string(), "--quiet", "--set",
                              "limits.max_residual=0.5"},
                             tmp);
  ASSERT_EQ(r.code, 3) << r.output;
  EXPECT_TRUE(contains(r.output, "check 'allocation'")) << r.output;
  expectValidCsv(out / "trajectory.csv");
  const std::string json = readFile(out / "summary.json");
  EXPECT_TRUE(std::regex_search(json, std::regex(R"("check"\s*:\s*"allocation")"))) << json;
}

// ---- run I/O: output directory claim, final row, signals, failed writes, messages, options ----

namespace {

// Run a bash script with job control on (set -m), so that background jobs keep the default
// SIGINT and SIGQUIT dispositions (a non-interactive shell without job control makes its
// background jobs ignore both, and the simulator keeps an inherited "ignore", as nohup expects).
int runBash(const std::string& script) {
  const int status = std::system(("bash -c " + shellQuote("set -m\n" + script)).c_str());
  return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(readFile(p)); }

// The data rows' t column (the first field) of a CSV.
std::vector<double> csvTimes(const fs::path& csv) {
  std::vector<double> t;
  const std::vector<std::string> rows = lines(readFile(csv));
  for (std::size_t i = 1; i < rows.size(); ++i) t.push_back(std::strtod(rows[i].c_str(), nullptr));
  return t;
}

// summary.json and trajectory.csv of `dir` belong to one run: the CSV's header is that of the
// summary's controller type, its rows and bytes are the summary's csv_rows and csv_bytes, and its
// last row is at the summary's simulated_time.
void expectOneRunsFiles(const fs::path& dir) {
  ASSERT_TRUE(fs::is_regular_file(dir / "summary.json")) << dir;
  ASSERT_TRUE(fs::is_regular_file(dir / "trajectory.csv")) << dir;
  EXPECT_FALSE(hasPartialFile(dir)) << dir;
  const nlohmann::json j = readJson(dir / "summary.json");
  const std::string csv = readFile(dir / "trajectory.csv");
  const std::vector<std::string> rows = lines(csv);
  ASSERT_GE(rows.size(), 2u);
  const bool closed_loop = j.at("controller").at("type") == "geometric";
  EXPECT_EQ(contains(rows[0], ",px_d,"), closed_loop) << j.at("name") << ": " << rows[0];
  EXPECT_EQ(j.at("csv_rows").get<long>(), static_cast<long>(rows.size() - 1)) << dir;
  EXPECT_EQ(j.at("csv_bytes").get<long>(), static_cast<long>(csv.size())) << dir;
  EXPECT_EQ(csvTimes(dir / "trajectory.csv").back(), j.at("simulated_time").get<double>()) << dir;
  expectValidCsv(dir / "trajectory.csv");
}

}  // namespace

// A run holding a directory makes a second run on it fail at once (exit 2) naming the directory
// and the holder's pid, and the second run writes nothing there.
TEST(CliLock, SecondRunOnADirectoryInUseFailsNamingTheHolder) {
  TempDir tmp;
  const fs::path out = tmp.path() / "shared";
  const fs::path t = tmp.path();
  const std::string exe = shellQuote(kExe), o = shellQuote(out.string());
  const std::string script =
      exe + " " + shellQuote(kClosedHover.string()) + " --out " + o +
      " --quiet --set duration=36000 >" + shellQuote((t / "first.txt").string()) + " 2>&1 & pid=$!\n" +
      "for i in $(seq 200); do [ -e " + o + "/trajectory.csv.partial ] && break; sleep 0.05; done\n" + exe + " " +
      shellQuote(kHover.string()) + " --out " + o + " --quiet --set duration=0.2 >" +
      shellQuote((t / "second.txt").string()) + " 2>&1; echo $? >" + shellQuote((t / "second_rc").string()) +
      "\necho $pid >" + shellQuote((t / "pid").string()) + "\nkill -TERM $pid; wait $pid; echo $? >" +
      shellQuote((t / "first_rc").string());
  ASSERT_EQ(runBash(script), 0);
  const std::string second = readFile(t / "second.txt");
  EXPECT_EQ(trim(readFile(t / "second_rc")), "2") << second;
  EXPECT_TRUE(contains(second, out.string())) << second;
  EXPECT_TRUE(contains(second, "in use")) << second;
  EXPECT_TRUE(contains(second, "pid " + trim(readFile(t / "pid")))) << second;
  EXPECT_EQ(trim(readFile(t / "first_rc")), "143") << readFile(t / "first.txt");
  // What is left is the first run's, whole.
  expectOneRunsFiles(out);
  EXPECT_EQ(readJson(out / "summary.json").at("name"), "hover");
}

// Pairs of different scenarios started together on one directory, many times: each run either
// completes (exit 0) or is turned away at once (exit 2, "in use"); every directory holds one
// run's consistent CSV and summary.
TEST(CliLock, ConcurrentPairsNeverMixTheirFiles) {
  TempDir tmp;
  constexpr int kPairs = 16;
  std::string script;
  for (int i = 0; i < kPairs; ++i) {
    const std::string d = shellQuote((tmp.path() / ("pair" + std::to_string(i))).string());
    script += shellQuote(kExe) + " " + shellQuote(kHover.string()) + " --quiet --set duration=0.3 --out " + d + " >" +
              d + ".a 2>&1 & a=$!\n" + shellQuote(kExe) + " " + shellQuote(kClosedHover.string()) +
              " --quiet --set duration=0.2 --out " + d + " >" + d + ".b 2>&1 & b=$!\n" + "wait $a; echo $? >" + d +
              ".arc; wait $b; echo $? >" + d + ".brc\n";
  }
  ASSERT_EQ(runBash(script), 0);
  int turned_away = 0;
  for (int i = 0; i < kPairs; ++i) {
    const fs::path d = tmp.path() / ("pair" + std::to_string(i));
    SCOPED_TRACE(d.string());
    int ok = 0;
    for (const char* run : {"a", "b"}) {
      const std::string rc = trim(readFile(d.string() + "." + run + "rc"));
      const std::string said = readFile(d.string() + "." + run);
      EXPECT_TRUE(rc == "0" || rc == "2") << run << ": " << rc << ": " << said;
      if (rc == "0") ++ok;
      if (rc == "2") {
        ++turned_away;
        EXPECT_TRUE(contains(said, "in use")) << said;
      }
    }
    EXPECT_GE(ok, 1);
    expectOneRunsFiles(d);
  }
  std::printf("[ info ] %d of %d runs found their directory in use\n", turned_away, 2 * kPairs);
}

// The last tick is always logged: rows at every log sample and at the final time, once.
TEST(CliOutput, LastRowIsAtTheFinalTimeForAnyDuration) {
  struct Case {
    std::string duration, log_rate;
    long every;  // ticks per row at 1 kHz
    long ticks;
  };
  for (const Case& c : {Case{"0.123", "100", 10, 123}, Case{"7.001", "100", 10, 7001}, Case{"10", "0.25", 4000, 10000},
                        Case{"10", "0.1", 10000, 10000}, Case{"5", "100", 10, 5000}}) {
    SCOPED_TRACE("duration " + c.duration + ", log_rate " + c.log_rate);
    TempDir tmp;
    const fs::path out = tmp.path() / "o";
    const CliResult r = runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "duration=" + c.duration,
                                "--set", "output.log_rate=" + c.log_rate},
                               tmp);
    ASSERT_EQ(r.code, 0) << r.output;
    std::vector<double> expected;
    for (long k = 0; k <= c.ticks; k += c.every) expected.push_back(static_cast<double>(k) / 1000.0);
    if (c.ticks % c.every != 0) expected.push_back(static_cast<double>(c.ticks) / 1000.0);
    EXPECT_EQ(csvTimes(out / "trajectory.csv"), expected);
    expectOneRunsFiles(out);
    EXPECT_EQ(readJson(out / "summary.json").at("simulated_time").get<double>(), std::stod(c.duration));
  }
}

namespace {
struct StopResult {
  int code = -1;
  double seconds = 0.0;  // from the (last) signal to the exit
  std::string output;
};

// Start morpheus-sim with args in the background; once its CSV exists in `out` (its signal
// handlers are then installed) and `delay` s more have passed, send it the signals and wait; a
// watchdog kills it with SIGKILL after `bound` s.
StopResult stopRun(const std::vector<std::string>& args, const fs::path& out, const std::vector<std::string>& signals,
                   double delay, double bound, const TempDir& tmp) {
  const fs::path t = tmp.path();
  std::string cmd = shellQuote(kExe);
  for (const auto& a : args) cmd += " " + shellQuote(a);
  std::string kills;
  for (const auto& s : signals) kills += "kill -" + s + " $pid; ";
  const std::string res = shellQuote((t / "stop_result").string());
  const std::string script = cmd + " >" + shellQuote((t / "stop_log").string()) + " 2>&1 </dev/null & pid=$!\n" +
                             "for i in $(seq 400); do [ -e " + shellQuote((out / "trajectory.csv.partial").string()) +
                             " ] && break; sleep 0.05; done\n" + "sleep " + std::to_string(delay) + "\n" + kills + "t0=$(date +%s.%N)\n" +
                             "( sleep " + std::to_string(bound) + "; kill -KILL $pid 2>/dev/null ) & dog=$!\n" +
                             "wait $pid; rc=$?; t1=$(date +%s.%N); kill $dog 2>/dev/null; wait $dog 2>/dev/null\n" +
                             "echo $rc $t0 $t1 >" + res;
  StopResult r;
  if (runBash(script) != 0) return r;
  std::istringstream in(readFile(t / "stop_result"));
  double t0 = 0.0, t1 = 0.0;
  in >> r.code >> t0 >> t1;
  r.seconds = t1 - t0;
  r.output = readFile(t / "stop_log");
  return r;
}

// A run whose first tick takes minutes: 0.1 s ticks with CVODE steps of at most 1 ns.
std::vector<std::string> slowTickArgs(const fs::path& out) {
  return {kHover.string(),          "--out", out.string(), "--quiet", "--set", "controller.rate=10", "--set",
          "output.log_rate=10",     "--set", "duration=1", "--set",   "integrator.max_step=1e-9",    "--set",
          "integrator.max_steps=100000000"};
}

void expectInterrupted(const fs::path& out, int signal) {
  expectOneRunsFiles(out);
  const nlohmann::json j = readJson(out / "summary.json");
  EXPECT_EQ(j.at("status"), "interrupted");
  EXPECT_EQ(j.at("partial"), true);
  EXPECT_EQ(j.at("stopped_by_signal"), signal);
}
}  // namespace

// A stop request takes effect inside a long tick (within the bound, not at the tick's end
// minutes later): exit 128 + N, outputs flushed and marked partial, the last row at the last
// complete tick.
TEST(CliSignal, StopInsideALongTick) {
  struct Case {
    std::string signal;
    int number;
    std::string method;
  };
  for (const Case& c : {Case{"INT", 2, "cvode_adams"}, Case{"TERM", 15, "cvode_adams"}, Case{"INT", 2, "arkode_erk"}}) {
    const std::string& name = c.signal;
    const int number = c.number;
    SCOPED_TRACE(name + ", " + c.method);
    TempDir tmp;
    const fs::path out = tmp.path() / "slow";
    std::vector<std::string> args = slowTickArgs(out);
    args.insert(args.end(), {"--set", "integrator.method=" + c.method});
    const StopResult r = stopRun(args, out, {name}, 0.5, 10.0, tmp);
    EXPECT_EQ(r.code, 128 + number) << r.output;
    EXPECT_LT(r.seconds, 2.0) << "the stop took effect only after " << r.seconds << " s";
    expectInterrupted(out, number);
  }
}

// A second SIGINT ends the run at once; whatever it leaves is one run's consistent files or only
// .partial files, never a finished-looking mixture.
TEST(CliSignal, SecondInterruptEndsAtOnce) {
  TempDir tmp;
  const fs::path out = tmp.path() / "slow";
  const StopResult r = stopRun(slowTickArgs(out), out, {"INT", "INT"}, 0.5, 10.0, tmp);
  EXPECT_EQ(r.code, 130) << r.output;
  EXPECT_LT(r.seconds, 2.0);
  if (fs::exists(out / "summary.json")) {
    expectInterrupted(out, 2);
  } else {
    EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
  }
}

// Closing the terminal (SIGHUP) and SIGQUIT stop the run like SIGTERM: summary written.
TEST(CliSignal, HangupAndQuitWriteTheSummary) {
  for (const auto& [name, number] : {std::pair<std::string, int>{"HUP", 1}, {"QUIT", 3}}) {
    SCOPED_TRACE(name);
    TempDir tmp;
    const fs::path out = tmp.path() / "long";
    const StopResult r = stopRun({kClosedHover.string(), "--out", out.string(), "--quiet", "--set", "duration=36000"},
                                 out, {name}, 0.5, 10.0, tmp);
    EXPECT_EQ(r.code, 128 + number) << r.output;
    expectInterrupted(out, number);
  }
}

// Stale .partial files of a killed run are removed by the next run in the directory, also by one
// that writes no CSV.
TEST(CliOutput, StalePartialFilesAreCleaned) {
  TempDir tmp;
  const fs::path out = tmp.path() / "o";
  fs::create_directories(out);
  for (const char* f : {"trajectory.csv.partial", "summary.json.partial", "trajectory.csv"}) {
    std::ofstream(out / f) << "t,px\n0,1\n";
  }
  const CliResult r =
      runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "duration=0.1", "--set", "output.csv=false"},
             tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_FALSE(hasPartialFile(out));
  EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
  EXPECT_EQ(readJson(out / "summary.json").at("csv_rows"), 0);
}

// A run that cannot write (a file size limit: every write beyond 16 KiB fails) in a directory
// holding an earlier run's files leaves nothing that looks like a finished run: the CSV failing
// (on the simulation's thread or on the writer thread), and the summary failing.
TEST(CliOutput, FailedWriteLeavesNoFinishedLookingFile) {
  struct Case {
    std::string what, limit_kib;
    std::vector<std::string> sets;
  };
  for (const Case& c : {Case{"csv inline", "16", {"output.writer_thread=false"}},
                        Case{"csv on the writer thread", "16", {"output.writer_thread=true"}},
                        Case{"summary", "1", {"output.csv=false"}}}) {
    SCOPED_TRACE(c.what);
    TempDir tmp;
    const fs::path out = tmp.path() / "o";
    const CliResult first = runSim({kClosedHover.string(), "--out", out.string(), "--quiet", "--set", "duration=1"}, tmp);
    ASSERT_EQ(first.code, 0) << first.output;
    ASSERT_TRUE(fs::exists(out / "trajectory.csv") && fs::exists(out / "summary.json"));
    std::string cmd = "trap '' XFSZ; ulimit -f " + c.limit_kib + "; exec " + shellQuote(kExe) + " " +
                      shellQuote(kClosedHover.string()) + " --out " + shellQuote(out.string()) + " --quiet";
    for (const auto& s : c.sets) cmd += " --set " + shellQuote(s);
    cmd += " >" + shellQuote((tmp.path() / "log").string()) + " 2>&1";
    const int rc = runBash(cmd);
    const std::string said = readFile(tmp.path() / "log");
    EXPECT_EQ(rc, 2) << said;
    EXPECT_TRUE(contains(said, "write failed")) << said;
    EXPECT_FALSE(contains(said, "internal error")) << said;
    EXPECT_FALSE(fs::exists(out / "trajectory.csv"));
    EXPECT_FALSE(fs::exists(out / "summary.json"));
  }
}

// A failed expectation is named on stderr (metric, value, bound), also with --quiet; numbers in
// shortest round-trip form.
TEST(CliMessages, FailedExpectationIsNamedEvenWhenQuiet) {
  TempDir tmp;
  const fs::path out = tmp.path() / "o";
  const CliResult r = runSim({kHover.string(), "--out", out.string(), "--quiet", "--set", "duration=0.5", "--set",
                              "expect.final_pz.min=1000.5", "--set", "expect.max_speed.max=1e3"},
                             tmp);
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_TRUE(contains(r.output, "expectation failed: final_pz = ")) << r.output;
  EXPECT_TRUE(contains(r.output, "min 1000.5")) << r.output;
  EXPECT_FALSE(contains(r.output, "1000.500000")) << r.output;
  EXPECT_FALSE(contains(r.output, "max_speed")) << "a passed expectation was reported: " << r.output;
  const double final_pz = readJson(out / "summary.json").at("metrics").at("final_pz").get<double>();
  EXPECT_TRUE(contains(r.output, fmt::format("final_pz = {} ", final_pz))) << r.output;
}

TEST(CliMessages, ValidateEchoesValuesInShortestForm) {
  TempDir tmp;
  const CliResult r = runSim({"validate", kHover.string(), "--set", "vehicle.mass=3.1234567"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "vehicle mass 3.1234567 kg")) << r.output;
}

// Options before the scenario work for run and validate alike.
TEST(CliOptions, OptionsBeforeTheScenario) {
  TempDir tmp;
  const fs::path out = tmp.path() / "o";
  const CliResult r = runSim(
      {"--set", "duration=0.2", kHover.string(), "--out", out.string(), "--quiet", "--set", "output.log_rate=50"}, tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = readJson(out / "summary.json");
  EXPECT_EQ(j.at("duration"), 0.2);
  EXPECT_EQ(j.at("csv_rows"), 11);
  const CliResult v = runSim({"validate", "--set", "duration=2", kHover.string(), "--set", "seed=3"}, tmp);
  EXPECT_EQ(v.code, 0) << v.output;
  EXPECT_TRUE(contains(v.output, "2 s")) << v.output;
  const CliResult eq = runSim({"--out=" + out.string(), "--set=duration=0.1", "--quiet", kHover.string()}, tmp);
  EXPECT_EQ(eq.code, 0) << eq.output;
  EXPECT_EQ(readJson(out / "summary.json").at("duration"), 0.1);
}

// An option never takes the next option as its value.
TEST(CliOptions, OptionIsNotTakenAsAValue) {
  TempDir tmp;
  const std::string cd = "cd " + shellQuote(tmp.path().string()) + " && " + shellQuote(kExe) + " ";
  const std::string log = " >" + shellQuote((tmp.path() / "log").string()) + " 2>&1";
  EXPECT_EQ(runBash(cd + "--out --quiet " + shellQuote(kHover.string()) + log), 2) << readFile(tmp.path() / "log");
  EXPECT_TRUE(contains(readFile(tmp.path() / "log"), "--out")) << readFile(tmp.path() / "log");
  EXPECT_FALSE(fs::exists(tmp.path() / "--quiet")) << "--quiet was taken as the output directory";
  EXPECT_EQ(runBash(cd + shellQuote(kHover.string()) + " --set --quiet" + log), 2) << readFile(tmp.path() / "log");
  EXPECT_EQ(runBash(cd + shellQuote(kHover.string()) + " --out" + log), 2) << readFile(tmp.path() / "log");
  EXPECT_EQ(runBash(cd + "validate --set --quiet " + shellQuote(kHover.string()) + log), 2)
      << readFile(tmp.path() / "log");
}

// An empty value (`--out=`, `--out ''`) is an error too: CLI11 would take the next argument as the
// value of `--out=` (writing into a directory named "--quiet"), and an empty --out would
// silently fall back to the default directory.
TEST(CliOptions, EmptyValueIsAnError) {
  TempDir tmp;
  const std::string cd = "cd " + shellQuote(tmp.path().string()) + " && " + shellQuote(kExe) + " ";
  const fs::path log = tmp.path() / "log";
  const std::string to_log = " >" + shellQuote(log.string()) + " 2>&1";
  const std::string hover = shellQuote(kHover.string());
  for (const std::string& args : {hover + " --out= --quiet --set duration=0.01", "--out= " + hover + " --quiet",
                                  hover + " --out '' --quiet --set duration=0.01",
                                  hover + " --set= duration=0.01 --quiet", "validate " + hover + " --set= seed=1"}) {
    EXPECT_EQ(runBash(cd + args + to_log), 2) << args << ": " << readFile(log);
    EXPECT_TRUE(contains(readFile(log), "needs a value")) << args << ": " << readFile(log);
    std::vector<std::string> written;
    for (const auto& e : fs::directory_iterator(tmp.path())) {
      if (e.path() != log) written.push_back(e.path().filename().string());
    }
    EXPECT_TRUE(written.empty()) << args << ": wrote " << (written.empty() ? "" : written[0]);
  }
}

TEST(CliHelp, HelpStatesQuietAndEveryExitCode) {
  TempDir tmp;
  const CliResult r = runSim({"--help"}, tmp);
  EXPECT_EQ(r.code, 0) << r.output;
  for (const char* s : {"--quiet", "expectation", "in use", "129", "130", "131", "143", "internal error"}) {
    EXPECT_TRUE(contains(r.output, s)) << "--help does not mention '" << s << "':\n" << r.output;
  }
}

// ==== Schema and README commands ============================================================
// The README's key tables are the reader's own (scenarioKeys, vehicleKeys: the ranges it checks),
// and every morpheus-sim command in a README code block runs with the exit code it documents.


namespace {

// The README text between "<!-- schema:NAME:begin -->\n" and "<!-- schema:NAME:end -->".
std::string readmeBlock(const std::string& readme, const std::string& name) {
  const std::string begin = "<!-- schema:" + name + ":begin -->\n", end = "<!-- schema:" + name + ":end -->";
  const std::size_t b = readme.find(begin), e = readme.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return "(no " + name + " markers)";
  return readme.substr(b + begin.size(), e - b - begin.size());
}

// The command lines of the README's fenced code blocks that run morpheus-sim on real files
// (not the synopsis lines with SCENARIO.yaml, [OPTIONS] or alternatives).
std::vector<std::string> readmeCommands(const std::string& readme) {
  std::vector<std::string> commands;
  bool in_block = false;
  for (const std::string& line : lines(readme)) {
    if (line.rfind("```", 0) == 0) {
      in_block = !in_block;
      continue;
    }
    if (!in_block) continue;
    const std::size_t at = line.find("./build/app/morpheus-sim ");
    const std::string cmd = at != std::string::npos ? line.substr(at)
                            : line.rfind("morpheus-sim ", 0) == 0 ? line
                                                                  : "";
    if (cmd.empty() || contains(cmd, "SCENARIO") || contains(cmd, "[--") || contains(cmd, " | ")) continue;
    commands.push_back(cmd);
  }
  return commands;
}

}  // namespace

TEST(CliSchema, ReadmeTablesAreTheReadersKeyTables) {
  const std::string readme = readFile(kSourceDir / "README.md");
  EXPECT_EQ(readmeBlock(readme, "scenario"), morpheus::renderKeyTable(morpheus::scenarioKeys()))
      << "README's scenario table differs from `morpheus-sim schema`: paste its output";
  EXPECT_EQ(readmeBlock(readme, "vehicle"), morpheus::renderKeyTable(morpheus::vehicleKeys()))
      << "README's vehicle table differs from `morpheus-sim schema`: paste its output";
  TempDir tmp;
  const CliResult r = runSim({"schema"}, tmp);
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.output, morpheus::schemaMarkdown());
}

TEST(CliSchema, EveryReadmeCommandExitsAsDocumented) {
  const std::vector<std::string> commands = readmeCommands(readFile(kSourceDir / "README.md"));
  ASSERT_GE(commands.size(), 6u) << "the README's examples were not found";
  TempDir tmp;
  int n = 0;
  for (std::string cmd : commands) {
    int expected = 0;
    const std::size_t hash = cmd.find(" #");
    if (hash != std::string::npos) {
      std::smatch m;
      const std::string comment = cmd.substr(hash);
      if (std::regex_search(comment, m, std::regex(R"(exit (\d+))"))) expected = std::stoi(m[1]);
      cmd = trim(cmd.substr(0, hash));
    }
    const std::string word = cmd.rfind("./build/app/morpheus-sim", 0) == 0 ? "./build/app/morpheus-sim" : "morpheus-sim";
    std::string args = cmd.substr(word.size());
    const bool writes = !contains(args, " validate ") && !contains(args, " schema") && !contains(args, "--help") &&
                        !contains(args, "--version");
    if (writes) args += " --quiet --out " + shellQuote((tmp.path() / ("run" + std::to_string(n++))).string());
    const std::string full = "cd " + shellQuote(kSourceDir.string()) + " && " + shellQuote(kExe) + args + " >" +
                             shellQuote((tmp.path() / "log").string()) + " 2>&1";
    const int status = std::system(full.c_str());
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    EXPECT_EQ(code, expected) << cmd << "\n" << readFile(tmp.path() / "log");
    std::printf("README command (exit %d): %s\n", code, cmd.c_str());
  }
}

// ---- the alpha seam through the CLI: allocator.seam keys, the `transit` column, seam_transits ----

// Pitched 1.5 rad towards a setpoint pitched 3.1 rad: every arm's alpha walks to the same end,
// so one arm must cross the seam (tests/test_inverted.cpp). The CSV's `transit` column names it
// in one interval of at least 2 pi / (rate_max dt) = 629 ticks (logged at every tick), and
// summary.json's seam_transits counts the intervals.
TEST(CliSeam, TransitColumnAndMetricAgree) {
  TempDir tmp;
  const fs::path scn = tmp.path() / "pitch.yaml";
  std::ofstream(scn) << "name: pitch\nduration: 6.0\n"
                        "initial_state: {position: [0, 0, 1], rpy: [0, 1.5, 0]}\n"
                        "controller: {type: geometric}\n"
                        "trajectory: {type: setpoints, points: [{t: 0, position: [0, 0, 1], rpy: [0, 3.1, 0]}]}\n"
                        "output: {log_rate: 1000}\n";
  const fs::path out = tmp.path() / "out";
  const CliResult r = runSim({scn.string(), "--out", out.string(), "--quiet"}, tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::vector<std::string> rows = lines(readFile(out / "trajectory.csv"));
  const std::vector<std::string> header = split(rows.at(0), ",");
  const auto col = std::find(header.begin(), header.end(), "transit");
  ASSERT_NE(col, header.end());
  const size_t c = static_cast<size_t>(col - header.begin());
  int intervals = 0, prev = 0;
  long run = 0, shortest = 1L << 40;
  for (size_t i = 1; i < rows.size(); ++i) {
    const int arm = std::stoi(split(rows[i], ",").at(c));
    ASSERT_GE(arm, 0);
    ASSERT_LE(arm, 4);
    if (arm != 0 && arm != prev) {
      ++intervals;
      run = 0;
    }
    if (arm != 0) ++run;
    if (arm == 0 && prev != 0) shortest = std::min(shortest, run);
    prev = arm;
  }
  EXPECT_GE(intervals, 1);
  EXPECT_GE(shortest, 629);
  const nlohmann::json j = nlohmann::json::parse(readFile(out / "summary.json"));
  EXPECT_EQ(j["metrics"]["seam_transits"].get<double>(), intervals);
}

// allocator.seam.guard=false restores the nearest-solution IK: upside down 1 cm off along x the
// shipped scenario's expectations then fail (the vehicle is lost), with the guard they hold.
TEST(CliSeam, GuardOffLosesTheInvertedHover) {
  TempDir tmp;
  const std::string scn = (kScenarioDir / "inverted_hover.yaml").string();
  const CliResult on = runSim({scn, "--out", (tmp.path() / "on").string(), "--quiet"}, tmp);
  EXPECT_EQ(on.code, 0) << on.output;
  const CliResult off =
      runSim({scn, "--out", (tmp.path() / "off").string(), "--quiet", "--set", "allocator.seam.guard=false"}, tmp);
  EXPECT_EQ(off.code, 1) << off.output;
  EXPECT_TRUE(contains(off.output, "expectation failed: max_ep")) << off.output;
  const CliResult bad = runSim({scn, "--out", (tmp.path() / "bad").string(), "--set", "allocator.seam.margin=2"}, tmp);
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_TRUE(contains(bad.output, "allocator.seam.margin")) << bad.output;
}
}  // namespace test_cli
