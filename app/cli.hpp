// Helpers shared by the commands of the command-line front end (app/*_command.cpp): exit codes,
// option parsing, error printing, stop-signal handlers, output directories.
#pragma once

#include <CLI/CLI.hpp>
#include <csignal>
#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

namespace morpheus {
class DirectoryLock;
struct Scenario;
struct RunOptions;
}  // namespace morpheus

namespace morpheus::cli {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 3;
constexpr int kExitInternal = 4;
constexpr int kExitLinkFailed = 5;  // morpheus-sim px4 (sim/px4_link.hpp)

// The exit-code table of `morpheus-sim --help` (README, "Exit codes").
extern const char* const kExitCodesHelp;

// "error: WHAT" on stderr.
void printError(const std::string& what);

// Options that take a value never take the next option as it (`--out --quiet` would otherwise
// write into a directory named "--quiet"). A value that begins with '-' is written OPTION=VALUE.
// An empty value is refused too: CLI11 reads `--out=` as `--out` followed by its value (the next
// argument), and an empty --out would silently mean the default directory.
bool optionValuesOk(int argc, char** argv, std::initializer_list<std::string> valued);

// Parse; `done` when the command ends here (help, version, or a parse error: exit 2). `valued`:
// the command's options that take a value (optionValuesOk).
int parseOrExit(CLI::App& app, int argc, char** argv, bool& done,
                std::initializer_list<std::string> valued = {"--out", "--set"});

// --set PATH=VALUE, repeatable; each takes exactly one value, so options and the scenario may
// come in any order.
void addSetOption(CLI::App& app, std::vector<std::string>& sets);

// SIGHUP, SIGINT, SIGQUIT, SIGTERM call `handler` (kStopSignals). A signal that was ignored
// when the program started stays ignored (nohup; background jobs of a shell without job
// control). SA_RESTART: a write interrupted by a signal resumes instead of failing. SIGPIPE is
// ignored: a closed stderr pipe must not kill the run before its outputs are written.
void installStopHandlers(void (*handler)(int));

// Creates dir (and its parents); false, with the message printed, when it cannot.
bool makeOutputDir(const std::string& dir);

// A single run's scenario and options (run and px4): the scenario loaded with its --set values;
// out_dir is `out`, else the scenario's output.dir, else out/<name>, created; stop_signal is
// `stop`; run_id the batch's MORPHEUS_RUN_ID (summary.json echoes it, so a batch never takes an
// earlier run's summary). False, with the message printed, on bad input or when the directory
// cannot be made.
bool prepareSingleRun(const std::string& scenario, const std::vector<std::string>& sets, const std::string& out,
                      volatile std::sig_atomic_t* stop, Scenario& s, RunOptions& opt);

// Writes path through its .partial file (io/output.hpp), so that a reader never sees half a file.
void writeFileOrThrow(const std::string& path, const std::string& text);

// A batch or merge output directory, created and claimed (DirectoryLock); its previous batch
// summary removed. False, with the message printed, when it cannot.
bool claimBatchDir(const std::string& dir, std::unique_ptr<DirectoryLock>& lock);

}  // namespace morpheus::cli
