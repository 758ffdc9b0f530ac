// `morpheus-sim SCENARIO.yaml`: one run (README, "Commands").
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <string>
#include <vector>

#include "cli.hpp"
#include "commands.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/integrate/integrator.hpp"
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"

namespace morpheus::cli {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
// The first stop signal asks the run to stop: it does at its next right-hand-side evaluation,
// then flushes its outputs and marks them partial (milliseconds). A second one ends the process
// at once (only .partial files are then left, which the next run in the directory removes).
extern "C" void onStopSignal(int sig) {
  if (g_stop_signal != 0) _exit(128 + sig);
  g_stop_signal = sig;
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
      "{}: {} in {:.3f} s wall ({:.1f}x real time), {} {} steps, {:.2f} RHS evaluations per tick -> {}\n", s.name,
      outcome, r.wall_time, r.real_time_factor, r.stats.steps, methodName(s.integrator.method),
      r.stats.ticks ? double(r.stats.rhs_evals) / double(r.stats.ticks) : 0.0, dir);
  std::fputs(line.c_str(), stderr);
}

}  // namespace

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
               "  morpheus-sim px4      SCENARIO.yaml [--port 4560] [--bind 127.0.0.1] [--realtime] [--timeout S] [--out DIR] ...\n"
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
  RunOptions opt;
  if (!prepareSingleRun(scenario, sets, out, &g_stop_signal, s, opt)) return kExitBadInput;
  const std::string& dir = opt.out_dir;
  opt.progress = !quiet && isatty(STDERR_FILENO);
  installStopHandlers(onStopSignal);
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

}  // namespace morpheus::cli
