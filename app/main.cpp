// morpheus-sim: command-line front end. The first argument names a command (kCommands, one file
// each: app/*_command.cpp); anything else is a scenario to run. Exit codes: README, "Exit codes".
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <string>

#include "cli.hpp"
#include "commands.hpp"

namespace {

struct Command {
  const char* name;
  int (*run)(int argc, char** argv);  // argv[0] is the command's name
};

constexpr Command kCommands[] = {{"validate", morpheus::cli::validateCommand},
                                 {"schema", morpheus::cli::schemaCommand},
                                 {"batch", morpheus::cli::batchCommand},
                                 {"merge", morpheus::cli::mergeCommand},
                                 {"envelope", morpheus::cli::envelopeCommand},
                                 {"px4", morpheus::cli::px4Command}};

// A first argument that is a word (no '.', no '/'), names no file and is no command: a command
// mistyped or assumed (`morpheus-sim run x.yaml`), not a scenario.
bool looksLikeACommand(const std::string& first) {
  if (first.empty() || first[0] == '-' || first.find_first_of("./") != std::string::npos) return false;
  return access(first.c_str(), F_OK) != 0;
}

int unknownCommand(const std::string& first) {
  std::string names;
  for (const Command& c : kCommands) names += std::string(names.empty() ? "" : ", ") + c.name;
  morpheus::cli::printError("command line: '" + first + "' is not a command (" + names +
                            ") nor a scenario file; a scenario runs without a command: morpheus-sim SCENARIO.yaml "
                            "[--out DIR] [--set PATH=VALUE]... (morpheus-sim --help)");
  return morpheus::cli::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2) {
      const std::string first = argv[1];
      for (const Command& c : kCommands) {
        if (first == c.name) return c.run(argc - 1, argv + 1);
      }
      if (looksLikeACommand(first)) return unknownCommand(first);
    }
    return morpheus::cli::runCommand(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return morpheus::cli::kExitInternal;
  }
}
