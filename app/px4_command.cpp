// `morpheus-sim px4 SCENARIO.yaml`: the scenario flown by an autopilot (PX4) over MAVLink
// (README, "The PX4 link"; sim/px4_link.hpp).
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
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/px4_link.hpp"

namespace morpheus::cli {
namespace {

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void onPx4StopSignal(int sig) {
  if (g_stop_signal != 0) _exit(128 + sig);
  g_stop_signal = sig;
}

struct Px4Args {
  std::string scenario, out;
  std::vector<std::string> sets;
  bool quiet = false, no_ground_truth = false;
  Px4LinkOptions link;
};

void addOptions(CLI::App& app, Px4Args& a) {
  app.add_option("scenario", a.scenario, "Scenario YAML file")->required();
  app.add_option("--out", a.out, "Output directory (default: output.dir, else out/<scenario name>)")->allow_extra_args(false);
  addSetOption(app, a.sets);
  app.add_option("--port", a.link.port, "TCP port to listen on (PX4 connects to 4560; 0: any free port, printed)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", a.link.bind, "IPv4 address to listen on (default 127.0.0.1: this host only)");
  app.add_flag("--realtime", a.link.realtime, "Free-running at real time instead of lockstep");
  app.add_option("--timeout", a.link.answer_timeout, "Lockstep: seconds (wall) to wait for each answer (default 10)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--connect-timeout", a.link.connect_timeout, "Seconds (wall) to wait for the autopilot (default 120)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_flag("--no-ground-truth", a.no_ground_truth, "Do not send HIL_STATE_QUATERNION (sensors only)");
  app.add_flag("--quiet", a.quiet, "No result line (the listening line and errors are still printed)");
}

void report(const Scenario& s, const Px4LinkResult& r, const std::string& dir, bool quiet) {
  if (r.run.exit_code == 3) printError(r.run.message);
  if (!r.message.empty()) std::fprintf(stderr, "%s: px4 link: %s\n", s.name.c_str(), r.message.c_str());
  if (r.run.exit_code > 128) std::fprintf(stderr, "%s: %s\n", s.name.c_str(), r.run.message.c_str());
  for (const std::string& e : r.run.failed_expectations) std::fprintf(stderr, "%s: expectation failed: %s\n", s.name.c_str(), e.c_str());
  if (quiet || r.end == LinkEnd::kNoConnection) return;
  const std::string line = fmt::format(
      "{}: px4 link {} ({} HIL_ACTUATOR_CONTROLS received, {} skipped frames) in {:.3f} s wall ({:.1f}x real time) -> {}\n",
      s.name, linkEndName(r.end), r.stats.received_actuator, r.stats.parser.skipped(), r.run.wall_time,
      r.run.real_time_factor, dir);
  std::fputs(line.c_str(), stderr);
}

}  // namespace

int px4Command(int argc, char** argv) {
  CLI::App app{"morpheus-sim px4: fly a scenario with the actuator commands of an autopilot (PX4) connected over\n"
               "PX4's simulator MAVLink interface (TCP; the simulator listens, the autopilot connects).\n"
               "  morpheus-sim px4 SCENARIO.yaml [--port 4560] [--bind 127.0.0.1] [--realtime] [--timeout S]\n"
               "                   [--connect-timeout S] [--no-ground-truth] [--out DIR] [--set PATH=VALUE]... [--quiet]"};
  app.name("morpheus-sim px4");
  app.footer(kExitCodesHelp);
  Px4Args a;
  addOptions(app, a);
  bool done = false;
  const int rc = parseOrExit(app, argc, argv, done, {"--out", "--set", "--port", "--bind", "--timeout", "--connect-timeout"});
  if (done) return rc;
  a.link.ground_truth = !a.no_ground_truth;
  Scenario s;
  RunOptions opt;
  if (!prepareSingleRun(a.scenario, a.sets, a.out, &g_stop_signal, s, opt)) return kExitBadInput;
  const std::string& dir = opt.out_dir;
  a.link.on_listening = [&](int port) {
    std::fprintf(stderr, "px4: listening on %s:%d (waiting up to %g s for the autopilot)\n", a.link.bind.c_str(), port,
                 a.link.connect_timeout);
    std::fflush(stderr);
  };
  installStopHandlers(onPx4StopSignal);
  try {
    const DirectoryLock lock(dir);
    const Px4LinkResult r = runPx4Link(s, opt, a.link);
    report(s, r, dir, a.quiet);
    return r.exit_code;
  } catch (const LinkError& e) {
    printError(e.what());
    return kExitBadInput;
  } catch (const OutputError& e) {
    printError(e.what());
    return kExitBadInput;
  }
}

}  // namespace morpheus::cli
