// morpheus-sim: command-line front end. Commands: a scenario file (run it), `validate`; each
// command is a function taking its own argc/argv (kCommands). Exit codes: kExitCodesHelp (README,
// "Exit codes").
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <map>
#include <memory>
#include <optional>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <initializer_list>
#include <string>
#include <vector>

#include "morpheus/batch/batch.hpp"
#include "morpheus/batch/batch_io.hpp"
#include "morpheus/batch/batch_report.hpp"
#include "morpheus/control/envelope_report.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/scenario/envelope_input.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"
#include "morpheus/io/yaml_reader.hpp"

namespace fs = std::filesystem;
using namespace morpheus;

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
// The first stop signal asks the run to stop: it does at its next right-hand-side evaluation,
// then flushes its outputs and marks them partial (milliseconds). A second one ends the process
// at once (only .partial files are then left, which the next run in the directory removes).
extern "C" void onStopSignal(int sig) {
  if (g_stop_signal != 0) _exit(128 + sig);
  g_stop_signal = sig;
}

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 4;

const char* const kExitCodesHelp =
    "Exit codes:\n"
    "  0      ran; every expectation held\n"
    "  1      ran; an expectation failed (each failed expectation is named on stderr, also with --quiet),\n"
    "         or a collision stopped the run (status `collision`; the message names part, object and time)\n"
    "  2      bad input (command line, scenario, vehicle or mesh file), an output directory that cannot be\n"
    "         written, or one in use by another run (the message names the holder)\n"
    "  3      simulation failed (outputs written, marked failed and partial)\n"
    "  4      internal error\n"
    "  128+N  stopped by signal N: 129 SIGHUP, 130 SIGINT, 131 SIGQUIT, 143 SIGTERM (outputs flushed and\n"
    "         marked partial; a second signal ends the run at once, leaving only .partial files)";

void printError(const std::string& what) { std::fprintf(stderr, "error: %s\n", what.c_str()); }

// Options that take a value never take the next option as it (`--out --quiet` would otherwise
// write into a directory named "--quiet"). A value that begins with '-' is written OPTION=VALUE.
// An empty value is refused too: CLI11 reads `--out=` as `--out` followed by its value (the next
// argument), and an empty --out would silently mean the default directory.
bool optionValuesOk(int argc, char** argv, std::initializer_list<std::string> valued) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    const bool empty_inline = !arg.empty() && arg.back() == '=' &&
                              std::find(valued.begin(), valued.end(), arg.substr(0, arg.size() - 1)) != valued.end();
    const bool separate = std::find(valued.begin(), valued.end(), arg) != valued.end() && i + 1 < argc;
    if (empty_inline || (separate && argv[i + 1][0] == '\0')) {
      printError(fmt::format("{} needs a value, got an empty one", empty_inline ? arg.substr(0, arg.size() - 1) : arg));
      return false;
    }
    if (!separate) continue;
    const std::string next = argv[i + 1];
    if (next.size() > 1 && next[0] == '-') {
      printError(fmt::format("{} needs a value, not the option '{}' (write {}=VALUE for a value that begins with '-')",
                             arg, next, arg));
      return false;
    }
    ++i;
  }
  return true;
}

// Parse; `done` when the command ends here (help, version, or a parse error: exit 2). `valued`:
// the command's options that take a value (optionValuesOk).
int parseOrExit(CLI::App& app, int argc, char** argv, bool& done,
                std::initializer_list<std::string> valued = {"--out", "--set"}) {
  done = true;
  if (!optionValuesOk(argc, argv, valued)) return kExitBadInput;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  done = false;
  return kExitOk;
}

// --set PATH=VALUE, repeatable; each takes exactly one value, so options and the scenario may
// come in any order.
void addSetOption(CLI::App& app, std::vector<std::string>& sets) {
  app.add_option("--set", sets, "Override a scenario value: PATH=VALUE (repeatable)")->allow_extra_args(false);
}

int validateCommand(int argc, char** argv) {
  CLI::App app{"morpheus-sim validate: parse and check a scenario without running it (writes nothing)"};
  app.name("morpheus-sim validate");
  app.footer("Exit codes: 0 valid, 2 bad input (the message names file:line:column), 4 internal error.");
  std::string scenario;
  std::vector<std::string> sets;
  app.add_option("scenario", scenario, "Scenario YAML file")->required();
  addSetOption(app, sets);
  bool done = false;
  const int rc = parseOrExit(app, argc, argv, done);
  if (done) return rc;
  try {
    const Scenario s = loadScenario(scenario, sets);
    std::fputs(fmt::format("{}: ok (scenario '{}', {} s at {} Hz, vehicle mass {} kg)\n", scenario, s.name, s.duration,
                           s.control_rate, s.vehicle.mass)
                   .c_str(),
               stdout);
    return kExitOk;
  } catch (const InputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
}

// SIGHUP, SIGINT, SIGQUIT, SIGTERM stop the run cleanly (exit 128 + N). A signal that was ignored
// when the program started stays ignored (nohup; background jobs of a shell without job
// control). SA_RESTART: a write interrupted by a signal resumes instead of failing. SIGPIPE is
// ignored: a closed stderr pipe must not kill the run before its outputs are written.
void installStopHandlers(void (*handler)(int) = onStopSignal) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sa.sa_flags = SA_RESTART;
  sigemptyset(&sa.sa_mask);
  for (int sig : kStopSignals) sigaddset(&sa.sa_mask, sig);
  for (int sig : kStopSignals) {
    struct sigaction old {};
    if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    sigaction(sig, &sa, nullptr);
  }
  std::signal(SIGPIPE, SIG_IGN);
}

void reportRun(const Scenario& s, const RunResult& r, const std::string& dir, bool quiet) {
  if (r.exit_code == 3) printError(r.message);
  if (r.collision) std::fprintf(stderr, "%s: %s\n", s.name.c_str(), r.message.c_str());
  if (r.exit_code > 128) std::fprintf(stderr, "%s: %s\n", s.name.c_str(), r.message.c_str());
  for (const std::string& e : r.failed_expectations) std::fprintf(stderr, "%s: expectation failed: %s\n", s.name.c_str(), e.c_str());
  if (quiet) return;
  const char* outcome = r.exit_code == 0 ? "ok" : r.collision ? "collision" : r.exit_code == 1 ? "expectation failed" : r.exit_code == 3 ? "FAILED" : "interrupted";
  // Measured figures, rounded (their last digits are noise).
  const std::string line = fmt::format(
      "{}: {} in {:.3f} s wall ({:.1f}x real time), {} CVODE/RK4 steps, {:.2f} RHS evaluations per tick -> {}\n", s.name,
      outcome, r.wall_time, r.real_time_factor, r.stats.steps,
      r.stats.ticks ? double(r.stats.rhs_evals) / double(r.stats.ticks) : 0.0, dir);
  std::fputs(line.c_str(), stderr);
}

int runCommand(int argc, char** argv) {
  CLI::App app{"morpheus-sim: rigid-body simulator of the MorphEUS omnidirectional co-axial quadrotor.\n"
               "  morpheus-sim SCENARIO.yaml [--out DIR] [--set PATH=VALUE]... [--quiet]\n"
               "  morpheus-sim validate SCENARIO.yaml [--set PATH=VALUE]...\n"
               "  morpheus-sim schema   (every scenario and vehicle key: type, range, default, meaning)\n"
               "  morpheus-sim batch PATH... [--jobs N] [--shard K/N] [--out DIR] [--set PATH=VALUE]... [--junit FILE]\n"
               "                     [--baseline FILE] [--write-baseline FILE] [--tolerance METRIC=ABS,REL]... [--quiet]\n"
               "  morpheus-sim merge DIR... [--out DIR] [--junit FILE]\n"
               "  morpheus-sim envelope SCENARIO_OR_VEHICLE.yaml [--out DIR] [--set PATH=VALUE]... [--directions N]\n"
               "                        [--fault arm:I | rotor:I:upper|lower]... [--no-plot] [--quiet]\n"
               "Options may come before or after the scenario."};
  app.name("morpheus-sim");
  app.footer(kExitCodesHelp);
  app.set_version_flag("--version", std::string("morpheus-sim ") + MORPHEUS_VERSION);
  std::string scenario, out;
  std::vector<std::string> sets;
  bool quiet = false;
  app.add_option("scenario", scenario, "Scenario YAML file")->required();
  app.add_option("--out", out, "Output directory (default: output.dir, else out/<scenario name>); one run at a time")
      ->allow_extra_args(false);
  addSetOption(app, sets);
  app.add_flag("--quiet", quiet,
               "No progress line and no result line; errors, failed expectations and signals are still reported");
  bool done = false;
  const int rc = parseOrExit(app, argc, argv, done);
  if (done) return rc;

  Scenario s;
  try {
    s = loadScenario(scenario, sets);
  } catch (const InputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
  const std::string dir = !out.empty() ? out : !s.output.dir.empty() ? s.output.dir : "out/" + s.name;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    printError(fmt::format("{}: cannot create the output directory ({})", dir, ec ? ec.message() : "not a directory"));
    return kExitBadInput;
  }
  RunOptions opt;
  opt.out_dir = dir;
  opt.progress = !quiet && isatty(STDERR_FILENO);
  opt.stop_signal = &g_stop_signal;
  installStopHandlers();
  try {
    const DirectoryLock lock(dir);  // held until the run's outputs are written
    const RunResult r = runScenario(s, opt);
    reportRun(s, r, dir, quiet);
    return r.exit_code;
  } catch (const OutputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
}

// ---- batch and merge (README "Batch runs and sweeps", docs/batch.md) ----------------------

volatile std::sig_atomic_t g_batch_signal = 0;
volatile std::sig_atomic_t g_batch_signals = 0;
// The first stop signal is forwarded to the running runs (which stop cleanly) and no new run
// starts; a second one kills the runs at once. The batch then writes its summary either way.
extern "C" void onBatchSignal(int sig) {
  if (g_batch_signal == 0) g_batch_signal = sig;
  g_batch_signals = g_batch_signals + 1;
}

const char* const kBatchExitHelp =
    "Exit codes (the first that applies): 2 bad input (every error is listed; nothing is run or written), 128+N\n"
    "stopped by signal N (summary written, unstarted runs `not_run`), 3 a run failed numerically, crashed or could\n"
    "not run, 1 an expectation failed, a run collided or the batch drifted from --baseline, 0 otherwise. With\n"
    "--baseline, a run that fails exactly as the baseline records (same status and exit code) is not counted.";

// "K/N" with 0 <= K < N.
bool parseShard(const std::string& text, long& k, long& n) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) return false;
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  if (a.find_first_not_of("0123456789") != std::string::npos || b.find_first_not_of("0123456789") != std::string::npos ||
      a.size() > 9 || b.size() > 9) {
    return false;
  }
  k = std::stol(a);
  n = std::stol(b);
  return n >= 1 && k < n;
}

std::string clockText(double s) {
  const long t = std::lround(s);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60) : fmt::format("{:02}:{:02}", t / 60, t % 60);
}

// The progress line (a terminal only): done/total, failures, elapsed, estimate.
struct BatchProgress {
  bool on = false;
  long total = 0, done = 0, failed = 0;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
  void clear() const {
    if (on) std::fputs("\r\033[K", stderr);
  }
  void draw() const {
    if (!on) return;
    const double e = elapsed();
    const std::string eta = done > 0 ? clockText(e / static_cast<double>(done) * static_cast<double>(total - done)) : "--:--";
    std::fprintf(stderr, "\r\033[K[%ld/%ld] %ld failed, %s elapsed, about %s to go", done, total, failed, clockText(e).c_str(),
                 eta.c_str());
    std::fflush(stderr);
  }
};

void writeFileOrThrow(const std::string& path, const std::string& text) {
  writePartialFile(path, text);
  commitFile(path);
}

// The output directory, created and claimed (DirectoryLock); the previous summary removed.
bool claimBatchDir(const std::string& dir, std::unique_ptr<DirectoryLock>& lock) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    printError(fmt::format("{}: cannot create the output directory ({})", dir, ec ? ec.message() : "not a directory"));
    return false;
  }
  try {
    lock = std::make_unique<DirectoryLock>(dir);
  } catch (const OutputError& e) {
    printError(e.what());
    return false;
  }
  for (const char* f : {"batch.csv", "batch.json", "batch.csv.partial", "batch.json.partial"}) ::unlink((dir + "/" + f).c_str());
  return true;
}

struct BatchArgs {
  std::vector<std::string> paths, sets, tolerances;
  std::string out = "out/batch", shard, junit, baseline, write_baseline;
  int jobs = 0;
  bool quiet = false;
  long shard_k = 0, shard_n = 1;
};

// Baseline comparison: prints each drift; the runs that fail as the baseline records.
BaselineComparison checkBaseline(const BatchArgs& a, const Baseline& base, const BatchSummary& b, const BatchPlan& plan,
                                 const std::map<std::string, Tolerance>& overrides) {
  std::vector<std::string> labels;
  for (const BatchRun& r : plan.runs) labels.push_back(r.label());
  BaselineComparison cmp = compareBaseline(base, b.runs, labels, overrides);
  for (const Drift& d : cmp.drifts) std::fprintf(stderr, "drift: %s\n", d.text().c_str());
  if (!a.quiet) {
    for (const std::string& n : cmp.notes) std::printf("note: %s\n", n.c_str());
  }
  if (!cmp.drifts.empty()) {
    std::fprintf(stderr, "%zu drift(s) from the baseline %s (regenerate it with --write-baseline FILE if the change is intended)\n",
                 cmp.drifts.size(), a.baseline.c_str());
  } else if (!a.quiet) {
    std::printf("baseline %s: no drift (%zu runs compared)\n", a.baseline.c_str(), b.runs.size());
  }
  return cmp;
}

// Write batch.csv, batch.json, the JUnit file and the baseline.
void writeBatchOutputs(const BatchArgs& a, const BatchSummary& b, const Baseline& tolerances) {
  writeFileOrThrow(a.out + "/batch.csv", batchCsv(b));
  writeFileOrThrow(a.out + "/batch.json", batchJson(b));
  if (!a.junit.empty()) writeFileOrThrow(a.junit, junitXml(b));
  if (!a.write_baseline.empty()) writeFileOrThrow(a.write_baseline, baselineJson(b, tolerances));
}

int batchExitCode(const BatchSummary& b, const BaselineComparison* cmp) {
  if (b.stopped_by_signal) return 128 + b.stopped_by_signal;
  std::vector<BatchRun> counted;
  for (const BatchRun& r : b.runs) {
    if (!cmp || !cmp->as_baseline.count(r.index)) counted.push_back(r);
  }
  const int code = batchTotals(counted).exit_code;
  return code == 0 && cmp && !cmp->drifts.empty() ? 1 : code;
}

int parseBatchArgs(int argc, char** argv, BatchArgs& a, bool& done) {
  CLI::App app{"morpheus-sim batch: run scenario files and directories (their *.yaml, not recursively), sweeps expanded,\n"
               "in parallel; batch.csv, batch.json and one directory per run in --out"};
  app.name("morpheus-sim batch");
  app.footer(kBatchExitHelp);
  app.add_option("paths", a.paths, "Scenario files and directories")->required();
  app.add_option("--jobs", a.jobs, "Runs at once (default: the usable cores)")->check(CLI::Range(1, 4096))->allow_extra_args(false);
  app.add_option("--shard", a.shard, "K/N: only the runs i with i mod N == K (K from 0)")->allow_extra_args(false);
  app.add_option("--out", a.out, "Batch output directory (default out/batch); one batch at a time")->allow_extra_args(false);
  addSetOption(app, a.sets);
  app.add_option("--junit", a.junit, "Write JUnit XML to FILE")->allow_extra_args(false);
  app.add_option("--baseline", a.baseline, "Compare the metrics with a baseline FILE; drift exits 1")->allow_extra_args(false);
  app.add_option("--write-baseline", a.write_baseline, "Record this batch's metrics as a baseline FILE")->allow_extra_args(false);
  app.add_option("--tolerance", a.tolerances, "METRIC=ABS,REL for --baseline (repeatable)")->allow_extra_args(false);
  app.add_flag("--quiet", a.quiet, "Only failures, drifts and errors (no result lines, no progress)");
  const int rc = parseOrExit(app, argc, argv, done,
                             {"--out", "--set", "--jobs", "--shard", "--junit", "--baseline", "--write-baseline", "--tolerance"});
  if (done) return rc;
  done = true;
  if (!a.shard.empty() && !parseShard(a.shard, a.shard_k, a.shard_n)) {
    printError(fmt::format("--shard '{}': expected K/N with 0 <= K < N (e.g. --shard 0/4 ... --shard 3/4)", a.shard));
    return kExitBadInput;
  }
  if (a.jobs == 0) a.jobs = usableCores();
  done = false;
  return kExitOk;
}

// Run the plan's runs of this shard; fills b.runs.
void executeBatch(const BatchArgs& a, BatchPlan& plan, BatchSummary& b) {
  std::vector<BatchRun*> mine;
  for (std::size_t i : shardRuns(plan.runs.size(), a.shard_k, a.shard_n)) mine.push_back(&plan.runs[i]);
  BatchProgress progress;
  progress.on = !a.quiet && isatty(STDERR_FILENO);
  progress.total = static_cast<long>(mine.size());
  RunnerOptions opt;
  opt.out_dir = a.out;
  opt.jobs = a.jobs;
  opt.stop_signal = &g_batch_signal;
  opt.stop_count = &g_batch_signals;
  opt.on_done = [&](const BatchRun& r) {
    ++progress.done;
    if (!r.passed()) ++progress.failed;
    progress.clear();
    if (!a.quiet || !r.passed()) std::fprintf(a.quiet ? stderr : stdout, "%s\n", runLine(r).c_str());
    std::fflush(stdout);
    progress.draw();
  };
  opt.on_tick = [&] { progress.draw(); };
  installStopHandlers(onBatchSignal);
  b.stopped_by_signal = runBatch(mine, opt);
  progress.clear();
  for (BatchRun* r : mine) b.runs.push_back(*r);
}

int batchCommand(int argc, char** argv) {
  BatchArgs a;
  bool done = false;
  const int rc = parseBatchArgs(argc, argv, a, done);
  if (done) return rc;
  std::map<std::string, Tolerance> overrides;
  Baseline base;
  try {
    for (const std::string& t : a.tolerances) overrides.insert(parseTolerance(t));
    if (!a.baseline.empty()) base = readBaseline(a.baseline);
  } catch (const InputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
  BatchPlan plan = planBatch(a.paths, a.sets);
  for (const std::string& e : plan.errors) printError(e);
  if (!plan.errors.empty()) {
    std::fprintf(stderr, "%zu input error(s); no run started, nothing written\n", plan.errors.size());
    return kExitBadInput;
  }
  std::unique_ptr<DirectoryLock> lock;
  if (!claimBatchDir(a.out, lock)) return kExitBadInput;
  BatchSummary b;
  b.batch_id = plan.batch_id;
  b.shard_k = a.shard_k;
  b.shard_n = a.shard_n;
  b.total_runs = static_cast<long>(plan.runs.size());
  b.param_columns = plan.param_columns;
  const auto t0 = std::chrono::steady_clock::now();
  executeBatch(a, plan, b);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::optional<BaselineComparison> cmp;
  if (!a.baseline.empty()) cmp = checkBaseline(a, base, b, plan, overrides);
  try {
    Baseline tolerances;  // the written baseline keeps the compared one's tolerances
    if (!a.baseline.empty()) tolerances = base;
    for (const auto& [m, t] : overrides) tolerances.metric_tolerance[m] = t;
    writeBatchOutputs(a, b, tolerances);
  } catch (const OutputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
  if (!a.quiet) std::fputs(totalsText(b, wall).c_str(), stdout);
  return batchExitCode(b, cmp ? &*cmp : nullptr);
}

int mergeCommand(int argc, char** argv) {
  CLI::App app{"morpheus-sim merge: join the outputs of `batch --shard K/N` (each DIR's batch.json) into one batch summary"};
  app.name("morpheus-sim merge");
  app.footer("Exit codes: 2 bad input (a shard missing, duplicated, or of another batch), else as the merged batch: 3 a run\n"
             "failed numerically or crashed, 1 an expectation failed or a run collided, 0 otherwise.");
  std::vector<std::string> dirs;
  std::string out = "out/merged", junit;
  bool quiet = false;
  app.add_option("dirs", dirs, "Shard output directories")->required();
  app.add_option("--out", out, "Output directory of the merged batch.csv and batch.json (default out/merged)")->allow_extra_args(false);
  app.add_option("--junit", junit, "Write JUnit XML to FILE")->allow_extra_args(false);
  app.add_flag("--quiet", quiet, "No totals line");
  bool done = false;
  const int rc = parseOrExit(app, argc, argv, done, {"--out", "--junit"});
  if (done) return rc;
  BatchSummary m;
  try {
    std::vector<BatchSummary> shards;
    shards.reserve(dirs.size());
    for (const std::string& d : dirs) shards.push_back(readBatchJson(d + "/batch.json"));
    m = mergeShards(shards, dirs);
  } catch (const InputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
  std::unique_ptr<DirectoryLock> lock;
  if (!claimBatchDir(out, lock)) return kExitBadInput;
  try {
    writeFileOrThrow(out + "/batch.csv", batchCsv(m));
    writeFileOrThrow(out + "/batch.json", batchJson(m));
    if (!junit.empty()) writeFileOrThrow(junit, junitXml(m));
  } catch (const OutputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
  if (!quiet) std::fputs(totalsText(m, 0.0).c_str(), stdout);
  return batchExitCode(m, nullptr);
}

struct Command {
  const char* name;
  int (*run)(int argc, char** argv);  // argv[0] is the command's name
};
// `schema`: the scenario and vehicle key tables (the README's schema section is this output).
int schemaCommand(int argc, char** /*argv*/) {
  if (argc != 1) {
    printError("schema takes no arguments");
    return kExitBadInput;
  }
  std::fputs(schemaMarkdown().c_str(), stdout);
  return kExitOk;
}

// `envelope`: force and torque envelopes (docs/envelope.md). The figures come from
// tools/plot_envelope (matplotlib) run by /usr/bin/python3 (MORPHEUS_PYTHON overrides it).
constexpr int kExitFailed = 3;

// Run the plotting script on dir; false (with the message printed) when it cannot.
bool plotEnvelope(const std::string& dir) {
  const char* env_python = std::getenv("MORPHEUS_PYTHON");
  const std::string python = env_python && *env_python ? env_python : "/usr/bin/python3";
  const std::string script = MORPHEUS_PLOT_ENVELOPE;
  if (access(python.c_str(), X_OK) != 0) {
    printError(fmt::format("figures not written: no Python at {} (install python3 and python3-matplotlib, as "
                           "tools/setup.sh does, or set MORPHEUS_PYTHON; --no-plot skips the figures)", python));
    return false;
  }
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    execl(python.c_str(), python.c_str(), script.c_str(), dir.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    printError(fmt::format("figures not written: {} {} {} failed (exit {}; it needs numpy and matplotlib: install "
                           "python3-numpy python3-matplotlib, as tools/setup.sh does; --no-plot skips the figures)",
                           python, script, dir, WIFEXITED(status) ? WEXITSTATUS(status) : -1));
    return false;
  }
  return true;
}

struct EnvelopeArgs {
  std::string input, out;
  std::vector<std::string> sets, faults;
  int directions = 2000;
  bool no_plot = false, quiet = false;
};

// Compute, write envelope.csv and envelope.json into dir (locked), print the table.
int writeEnvelope(const EnvelopeInput& in, const std::vector<EnvelopeFault>& faults, const EnvelopeArgs& a,
                  const std::string& dir) {
  const auto start = std::chrono::steady_clock::now();
  const EnvelopeProblem p = buildEnvelopeProblem(in.vehicle, faults);
  const Envelope env = computeEnvelope(p, fibonacciSphere(a.directions));
  EnvelopeMeta meta;
  meta.input = in.file;
  meta.kind = in.kind == EnvelopeInput::Kind::kScenario ? "scenario" : "vehicle";
  meta.name = in.name;
  meta.vehicle_name = in.vehicle.name;
  meta.faults = faults;
  for (int i = 0; i < 4; ++i) meta.arm_positions.col(i) = in.vehicle.arm_positions[i];
  meta.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const DirectoryLock lock(dir);
  for (const char* f : kEnvelopeFiles) {
    fs::remove(fs::path(dir) / f);
    fs::remove(fs::path(dir) / (std::string(f) + ".partial"));
  }
  writeEnvelopeCsv((fs::path(dir) / "envelope.csv").string(), env);
  const std::string json_path = (fs::path(dir) / "envelope.json").string();
  writePartialFile(json_path, envelopeJson(env, p, meta));
  commitFile(json_path);
  if (!a.quiet) std::fputs((envelopeTable(env, meta) + "  -> " + dir + "\n").c_str(), stdout);
  if (!env.all_converged) {
    printError(fmt::format("the optimal envelope's certificate did not converge in every direction (largest relative "
                           "gap {:.3g}); envelope.json says where", env.max_gap_rel));
    return kExitFailed;
  }
  if (!a.no_plot && !plotEnvelope(dir)) return kExitFailed;
  return kExitOk;
}

int envelopeCommand(int argc, char** argv) {
  CLI::App app{"morpheus-sim envelope: force envelope at zero torque and torque envelope at zero force, for the\n"
               "pseudo-inverse allocation and the optimal one (docs/envelope.md)"};
  app.name("morpheus-sim envelope");
  app.footer("Writes envelope.csv, envelope.json and figures (envelope_force.png, envelope_torque.png) into the output\n"
             "directory. Exit codes: 0 done, 2 bad input, 3 a certificate did not converge or the figures could not\n"
             "be made (CSV and JSON kept), 4 internal error.");
  EnvelopeArgs a;
  app.add_option("input", a.input, "Scenario or vehicle YAML file")->required();
  app.add_option("--out", a.out, "Output directory (default: out/<name>/envelope)")->allow_extra_args(false);
  addSetOption(app, a.sets);
  app.add_option("--directions", a.directions, "Number of directions (Fibonacci lattice on the sphere)")
      ->check(CLI::Range(1, 1000000))->allow_extra_args(false);
  app.add_option("--fault", a.faults, "A fault: arm:I (arm I lost) or rotor:I:upper|lower (that rotor dead); repeatable")
      ->allow_extra_args(false);
  app.add_flag("--no-plot", a.no_plot, "Write no figures (no Python needed)");
  app.add_flag("--quiet", a.quiet, "Print no table");
  bool done = false;
  const int rc = parseOrExit(app, argc, argv, done, {"--out", "--set", "--fault", "--directions"});
  if (done) return rc;
  try {
    const EnvelopeInput in = loadEnvelopeInput(a.input, a.sets);
    std::vector<EnvelopeFault> faults;
    for (const std::string& f : a.faults) faults.push_back(parseEnvelopeFault(f));
    const std::string dir = !a.out.empty() ? a.out : "out/" + in.name + "/envelope";
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      printError(fmt::format("{}: cannot create the output directory ({})", dir, ec ? ec.message() : "not a directory"));
      return kExitBadInput;
    }
    return writeEnvelope(in, faults, a, dir);
  } catch (const InputError& e) {
    printError(e.what());
    return kExitBadInput;
  } catch (const OutputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
}

constexpr Command kCommands[] = {{"validate", validateCommand},
                                 {"schema", schemaCommand},
                                 {"batch", batchCommand},
                                 {"merge", mergeCommand},
                                 {"envelope", envelopeCommand}};

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2) {
      const std::string first = argv[1];
      for (const Command& c : kCommands) {
        if (first == c.name) return c.run(argc - 1, argv + 1);
      }
    }
    return runCommand(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return kExitInternal;
  }
}
