#include "cli.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "morpheus/io/output.hpp"
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"

namespace fs = std::filesystem;

namespace morpheus::cli {

const char* const kExitCodesHelp =
    "Exit codes:\n"
    "  0      ran; every expectation held\n"
    "  1      ran; an expectation failed (each failed expectation is named on stderr, also with --quiet),\n"
    "         or a collision stopped the run (status `collision`; the message names part, object and time)\n"
    "  2      bad input (command line, scenario, vehicle or mesh file), an output directory that cannot be\n"
    "         written, or one in use by another run (the message names the holder)\n"
    "  3      simulation failed (outputs written, marked failed and partial)\n"
    "  4      internal error\n"
    "  5      px4: the autopilot link ended the run (no connection within --connect-timeout, no answer within\n"
    "         --timeout in lockstep, or the autopilot disconnected; outputs flushed and marked partial)\n"
    "  128+N  stopped by signal N: 129 SIGHUP, 130 SIGINT, 131 SIGQUIT, 143 SIGTERM (outputs flushed and\n"
    "         marked partial; a second signal ends the run at once, leaving only .partial files)";

void printError(const std::string& what) { std::fprintf(stderr, "error: %s\n", what.c_str()); }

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

int parseOrExit(CLI::App& app, int argc, char** argv, bool& done, std::initializer_list<std::string> valued) {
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

void addSetOption(CLI::App& app, std::vector<std::string>& sets) {
  app.add_option("--set", sets, "Override a scenario value: PATH=VALUE (repeatable)")->allow_extra_args(false);
}

void installStopHandlers(void (*handler)(int)) {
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

bool makeOutputDir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    printError(fmt::format("{}: cannot create the output directory ({})", dir, ec ? ec.message() : "not a directory"));
    return false;
  }
  return true;
}

bool prepareSingleRun(const std::string& scenario, const std::vector<std::string>& sets, const std::string& out,
                      volatile std::sig_atomic_t* stop, Scenario& s, RunOptions& opt) {
  try {
    s = loadScenario(scenario, sets);
  } catch (const InputError& e) {
    printError(e.what());
    return false;
  }
  opt.out_dir = !out.empty() ? out : !s.output.dir.empty() ? s.output.dir : "out/" + s.name;
  if (!makeOutputDir(opt.out_dir)) return false;
  opt.stop_signal = stop;
  if (const char* id = std::getenv("MORPHEUS_RUN_ID")) opt.run_id = id;
  return true;
}

void writeFileOrThrow(const std::string& path, const std::string& text) {
  writePartialFile(path, text);
  commitFile(path);
}

bool claimBatchDir(const std::string& dir, std::unique_ptr<DirectoryLock>& lock) {
  if (!makeOutputDir(dir)) return false;
  try {
    lock = std::make_unique<DirectoryLock>(dir);
  } catch (const OutputError& e) {
    printError(e.what());
    return false;
  }
  for (const char* f : {"batch.csv", "batch.json", "batch.csv.partial", "batch.json.partial"}) ::unlink((dir + "/" + f).c_str());
  return true;
}

}  // namespace morpheus::cli
