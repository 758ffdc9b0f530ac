// The commands of morpheus-sim, one file each (app/*_command.cpp); main.cpp dispatches on the
// first argument. Each takes its own argc/argv (argv[0] is the command's name, or the program's
// for a run) and returns the process's exit code (README, "Exit codes").
#pragma once

namespace morpheus::cli {

int runCommand(int argc, char** argv);       // morpheus-sim SCENARIO.yaml: one run
int validateCommand(int argc, char** argv);  // parse and check only
int schemaCommand(int argc, char** argv);    // the scenario and vehicle key tables
int batchCommand(int argc, char** argv);     // many runs, sweeps, shards, baselines
int mergeCommand(int argc, char** argv);     // join the shards of a batch
int envelopeCommand(int argc, char** argv);  // force and torque envelopes
int px4Command(int argc, char** argv);       // fly a scenario with an autopilot over MAVLink

}  // namespace morpheus::cli
