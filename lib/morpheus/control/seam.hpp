// The alpha seam's discrete state: transits of one arm at a time from one alpha end to the other
// (docs/control.md, "The alpha seam"). The run owns a SeamState and advances it once per control
// tick with seamStep(), before the allocation; the allocation reads it (const) and reports what
// the machine needs for the next tick (SeamReport). Everything here is fixed-size: no heap.
//
// Machine (arm j, target end e = +1 alpha_max / -1 alpha_min):
//
//   kIdle ──start──> kSpinDown ──thrust_j <= f T_max──> kRamp ──alpha_cmd_j = a_e──> kSettle
//     ^                                                                                 │
//     │                                                              |alpha_j - a_e| <= 0.02 rad
//     └──── |T_j - T_cmd_j| <= 5 % (or 4 rotor time constants) ──── kSpinUp <──────────┘
//   any phase ──(no previous command, or the phase overran its time budget: a stuck servo)──> kIdle
//   (abandoned, counted, with a warning); any phase ──(the arm's alpha known stuck: held)──> kIdle
//   (abandoned, counted, with a warning).
//
// start (kIdle only): (a) crowding: every arm held at an end and three or four at the same one:
// an arm of that end whose preferred end is the other; (b) look-ahead: an arm whose desired
// direction, turned at the trajectory's body rate, passes its end within the horizon (the
// allocation's report need/cross_time), the earliest first. A held arm (alpha known stuck) is
// never picked.
// Invariants: phase == kIdle <=> arm == -1; target in {-1, +1} while not idle; only one arm is
// out of the allocation at a time; the arm out of the allocation in kSpinDown..kSettle gets no
// thrust command (rotors to speed_min), in kSpinUp its share of the wrench while the others
// carry the rest against its measured thrust.
#pragma once

#include "morpheus/model/dynamics.hpp"

namespace morpheus {

struct AllocatorConfig;

struct SeamState {
  enum class Phase { kIdle, kSpinDown, kRamp, kSettle, kSpinUp };
  Phase phase = Phase::kIdle;
  int transit_arm = -1;   // 0..3, the arm in transit, or -1 (kIdle)
  int target = 0;         // +1: to alpha_max, -1: to alpha_min
  long phase_ticks = 0;   // control ticks spent in the current phase
  long transits = 0;      // transits completed
  long abandoned = 0;     // transits abandoned (a phase overran its time budget)
  bool warn = false;      // a transit was abandoned at this step (the run prints a warning)
  int abandoned_arm = -1; // the arm of the last abandoned transit
  bool abandoned_held = false;  // ... because its alpha became known stuck (else: a phase overran)
  bool inTransit() const { return phase != Phase::kIdle; }
  // The arm is out of the allocation (its thrust is fixed, not allocated).
  bool excludes(int arm) const { return phase != Phase::kIdle && arm == transit_arm; }
};

// What one allocation tells the machine about the next tick.
struct SeamReport {
  int side[4] = {0, 0, 0, 0};            // -1 held on alpha_min's side, +1 alpha_max's, 0 free
  bool at_end[4] = {false, false, false, false};  // the reference alpha is within the margin of an end
  int need[4] = {0, 0, 0, 0};            // look-ahead: the end the arm will need (+1 / -1), or 0
  double cross_time[4] = {0, 0, 0, 0};   // s, when its desired alpha passes its current end (need != 0)
  double thrust_cmd[4] = {0, 0, 0, 0};   // N, the thrust commanded to each arm
  bool held[4] = {false, false, false, false};  // the arm's alpha is known stuck (AlphaHolds): it never transits
  bool valid = false;                    // filled by an allocation with the seam guard on
};

// Advance the machine by one control tick. `previous` is the command of the tick before (null
// at the first tick), x the state now. No allocation.
SeamState seamStep(const SeamState& s, const SeamReport& last, const StateVector& x, const ActuatorCommand* previous,
                   const Model& model, const AllocatorConfig& config);

// Preferred alpha end of arm i (0-based) at the seam: +1 alpha_max (arms 1, 3), -1 alpha_min.
inline int preferredEnd(int arm) { return arm % 2 == 0 ? +1 : -1; }

// The time budget of a transit's phases (s), from the servo and rotor parameters: a phase that
// takes longer than twice its budget is abandoned.
double seamPhaseBudget(SeamState::Phase p, const Model& model, const AllocatorConfig& config);

}  // namespace morpheus
