// morpheus-sim: command-line front end. Exit codes (README, "Exit codes"):
//   0 ran, every expectation held; 1 an expectation failed; 2 bad input; 3 simulation failed.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "morpheus/output.hpp"
#include "morpheus/scenario.hpp"
#include "morpheus/simulation.hpp"
#include "morpheus/yaml_reader.hpp"

namespace fs = std::filesystem;
using namespace morpheus;

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void onStopSignal(int sig) { g_stop_signal = sig; }

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;

int parseOrExit(CLI::App& app, int argc, char** argv, bool& done) {
  done = false;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    done = true;
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    done = true;
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    done = true;
    app.exit(e);
    return kExitBadInput;
  }
  return kExitOk;
}

int validateCommand(int argc, char** argv) {
  CLI::App app{"morpheus-sim validate: parse and check a scenario without running it"};
  app.name("morpheus-sim validate");
  std::string scenario;
  std::vector<std::string> sets;
  app.add_option("scenario", scenario, "Scenario YAML file")->required();
  app.add_option("--set", sets, "Override a scenario value: PATH=VALUE (repeatable)")->take_all();
  bool done = false;
  const int rc = parseOrExit(app, argc, argv, done);
  if (done) return rc;
  try {
    const Scenario s = loadScenario(scenario, sets);
    std::printf("%s: ok (scenario '%s', %.6g s at %.6g Hz, vehicle mass %.6g kg)\n", scenario.c_str(), s.name.c_str(),
                s.duration, s.control_rate, s.vehicle.mass);
    return kExitOk;
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  }
}

int runCommand(int argc, char** argv) {
  CLI::App app{"morpheus-sim: rigid-body simulator of the MorphEUS omnidirectional co-axial quadrotor.\n"
               "  morpheus-sim SCENARIO.yaml [--out DIR] [--set PATH=VALUE]... [--quiet]\n"
               "  morpheus-sim validate SCENARIO.yaml [--set PATH=VALUE]...\n"
               "  morpheus-sim schema   (every scenario and vehicle key: type, range, default, meaning)\n"
               "Exit codes: 0 ok, 1 an expectation failed, 2 bad input, 3 simulation failed."};
  app.name("morpheus-sim");
  app.set_version_flag("--version", std::string("morpheus-sim ") + MORPHEUS_VERSION);
  std::string scenario, out;
  std::vector<std::string> sets;
  bool quiet = false;
  app.add_option("scenario", scenario, "Scenario YAML file")->required();
  app.add_option("--out", out, "Output directory (default: output.dir, else out/<scenario name>)");
  app.add_option("--set", sets, "Override a scenario value: PATH=VALUE (repeatable)")->take_all();
  app.add_flag("--quiet", quiet, "No progress line");
  bool done = false;
  const int rc = parseOrExit(app, argc, argv, done);
  if (done) return rc;

  Scenario s;
  try {
    s = loadScenario(scenario, sets);
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  }
  const std::string dir = !out.empty() ? out : !s.output.dir.empty() ? s.output.dir : "out/" + s.name;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    std::fprintf(stderr, "error: %s: cannot create the output directory (%s)\n", dir.c_str(),
                 ec ? ec.message().c_str() : "not a directory");
    return kExitBadInput;
  }
  if (!s.output.csv) fs::remove(fs::path(dir) / "trajectory.csv", ec);  // no stale CSV beside a new summary

  RunOptions opt;
  opt.out_dir = dir;
  opt.progress = !quiet && isatty(STDERR_FILENO);
  // SIGINT / SIGTERM: the run loop stops at the next tick, flushes the outputs and marks them
  // partial; the exit code is 128 + the signal number.
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  opt.stop_signal = &g_stop_signal;
  try {
    const RunResult r = runScenario(s, opt);
    if (r.exit_code == 3) std::fprintf(stderr, "error: %s\n", r.message.c_str());
    if (r.exit_code > 128) std::fprintf(stderr, "%s: %s\n", s.name.c_str(), r.message.c_str());
    if (!quiet) {
      std::fprintf(stderr, "%s: %s in %.3f s wall (%.1fx real time), %ld CVODE/RK4 steps, %.2f RHS evaluations per tick -> %s\n",
                   s.name.c_str(),
                   r.exit_code == 0   ? "ok"
                   : r.exit_code == 1 ? "expectation failed"
                   : r.exit_code == 3 ? "FAILED"
                                      : "interrupted",
                   r.wall_time, r.real_time_factor, r.stats.steps,
                   r.stats.ticks ? double(r.stats.rhs_evals) / double(r.stats.ticks) : 0.0, dir.c_str());
    }
    return r.exit_code;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2 && std::string(argv[1]) == "validate") return validateCommand(argc - 1, argv + 1);
    // `schema`: the scenario and vehicle key tables (the README's schema section is this output).
    if (argc == 2 && std::string(argv[1]) == "schema") {
      std::fputs(schemaMarkdown().c_str(), stdout);
      return kExitOk;
    }
    if (argc >= 2 && (std::string(argv[1]) == "batch" || std::string(argv[1]) == "envelope")) {
      std::fprintf(stderr, "error: the '%s' command is not part of this version yet (see README)\n", argv[1]);
      return kExitBadInput;
    }
    return runCommand(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 4;
  }
}
