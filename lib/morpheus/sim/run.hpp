// A run of a scenario, one control tick at a time: the stepping API for the caller's own
// controller (C++ here, Python through lib/python/). runScenario() is this loop with the
// scenario's own command at every tick, so a stepped run and a CLI run are the same code:
//
//   Run run(scenario, options);         // as the CLI: earlier run files removed, CSV opened
//   while (!run.done()) run.step();     // tick k: command, samples, metrics, row, integrate
//   RunResult r = run.finish();         // summary.json (and the CSV) written, as the CLI
//
// Tick k (time k / control_rate) of step(): the command for tick k takes effect (the scenario's
// controller or schedule, or the caller's), the contact and camera are sampled, the metrics
// updated, a row logged at every log sample, and [t_k, t_k+1] integrated with the command held.
// The tick at the duration's end (k = numTicks()) takes a command and logs its row but is not
// integrated: a run of duration T at rate r has r T + 1 steps, and done() turns true after the
// last one (or after a numerical failure, a collision that stops the run, or a stop request).
//
// Frames and units (README, "Frames"): W world (z up), B body; SI. The state vector is
// Simulation::state() (model/dynamics.hpp, idx::): p_W, v_W, q_WB (w, x, y, z), w_B, the servo
// angles alpha, beta, their rates, the eight rotor speeds.
//
// No global state: several Runs (each with its own Scenario) may live and step in one process,
// on different threads. A Run keeps a reference to its Scenario, which must outlive it.
#pragma once

#include <memory>

#include "morpheus/sim/simulation.hpp"

namespace morpheus {

class Run {
 public:
  // Starts the run as runScenario does: options.out_dir (if non-empty; it must exist and the
  // caller owns it) loses an earlier run's files and gets trajectory.csv.partial. Throws
  // OutputError when the CSV cannot be opened.
  Run(const Scenario& scenario, const RunOptions& options);
  ~Run();
  Run(const Run&) = delete;
  Run& operator=(const Run&) = delete;

  // One tick with the scenario's own command (geometric controller + allocator, or schedule).
  // Returns !done().
  bool step();
  // One tick with the caller's actuator commands: alpha, beta (rad) per arm, omega (rad/s) per
  // rotor (2i upper, 2i + 1 lower of arm i), through the actuator models as a schedule's command.
  // Throws std::invalid_argument (nothing stepped) for a non-finite value or one outside the
  // servo ranges or [speed_min, speed_max]: nothing is clamped.
  bool step(const ActuatorCommand& cmd);
  // One tick with the caller's desired body wrench (f_B N, tau_B N m; B, about the centre of
  // mass), allocated by the scenario's allocator (its seam state carried as in a CLI run).
  // Throws std::invalid_argument for an open-loop scenario (no allocator) or a non-finite wrench.
  bool step(const WrenchCommand& wrench_B);

  bool done() const;
  // The contact, camera and clearance at the current state (Simulation::readout): reading them
  // changes nothing in the run.
  Readout readout(bool with_clearance = true);
  const Simulation& simulation() const;
  const Scenario& scenario() const;

  // Ends the run and writes summary.json (and commits trajectory.csv) into out_dir, if given;
  // RunResult::summary has the summary's text either way. A run finished before done() is
  // partial: its last row (the state reached, the command last applied) is logged, its status is
  // "interrupted" with "finished_by_caller": true, the exit code 0. Call once; throws OutputError
  // when the files cannot be written.
  RunResult finish();
  // A section of summary.json written by finish(): `key` (not one of the run's own) holding the
  // JSON value json_text (the PX4 link's statistics, sim/px4_link.hpp).
  void addSummarySection(const std::string& key, const std::string& json_text);

 private:
  struct Impl;  // simulation.cpp
  std::unique_ptr<Impl> impl_;
  bool stepWith(const ExternalCommand& external);
};

// Throws std::invalid_argument naming the first value of cmd outside the vehicle's servo ranges,
// [speed_min, speed_max] or non-finite.
void checkActuatorCommand(const Scenario& scenario, const ActuatorCommand& cmd);

}  // namespace morpheus
