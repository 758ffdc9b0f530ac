// morpheus-sim: command-line front end. Commands: a scenario file (run it), `validate`; each
// command is a function taking its own argc/argv (kCommands). Exit codes: kExitCodesHelp (README,
// "Exit codes").
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <initializer_list>
#include <string>
#include <vector>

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

// Parse; `done` when the command ends here (help, version, or a parse error: exit 2).
int parseOrExit(CLI::App& app, int argc, char** argv, bool& done) {
  done = true;
  if (!optionValuesOk(argc, argv, {"--out", "--set", "--fault", "--directions"})) return kExitBadInput;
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
void installStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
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
  const int rc = parseOrExit(app, argc, argv, done);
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

constexpr Command kCommands[] = {
    {"validate", validateCommand}, {"schema", schemaCommand}, {"envelope", envelopeCommand}};

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2) {
      const std::string first = argv[1];
      for (const Command& c : kCommands) {
        if (first == c.name) return c.run(argc - 1, argv + 1);
      }
      if (first == "batch") {
        printError(fmt::format("the '{}' command is not part of this version yet (see README)", first));
        return kExitBadInput;
      }
    }
    return runCommand(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return kExitInternal;
  }
}
