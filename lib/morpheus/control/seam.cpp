#include "morpheus/control/seam.hpp"

#include <algorithm>
#include <cmath>

#include "morpheus/control/allocation.hpp"

namespace morpheus {

namespace {

constexpr double kSettleTol = 0.02;        // rad, the servo is at its new end
constexpr double kSpinUpTol = 0.05;        // the rejoining arm's thrust within 5 % of its command
constexpr double kSpinUpTimeConstants = 4; // or after this many rotor time constants

using Phase = SeamState::Phase;

double armThrust(const Model& m, const StateVector& x, int j) {
  const double w1 = x[idx::kOmega + 2 * j], w2 = x[idx::kOmega + 2 * j + 1];
  return m.params.rotor.thrust_coefficient * (w1 * w1 + w2 * w2);
}

void enter(SeamState& s, Phase p) {
  s.phase = p;
  s.phase_ticks = 0;
}

void toIdle(SeamState& s) {
  enter(s, Phase::kIdle);
  s.transit_arm = -1;
  s.target = 0;
}

// A transit that cannot finish: counted, warned about (the run prints it), the arm back in.
void abandon(SeamState& s, bool held) {
  ++s.abandoned;
  s.abandoned_held = held;
  s.warn = true;
  s.abandoned_arm = s.transit_arm;
  toIdle(s);
}

void start(SeamState& s, int arm, int target) {
  s.transit_arm = arm;
  s.target = target;
  enter(s, Phase::kSpinDown);
}

// kIdle: the start rules (a) crowding and (b) look-ahead (seam.hpp).
void startRule(const SeamReport& last, SeamState& s) {
  if (!last.valid) return;
  int n_up = 0, n_lo = 0;
  bool all_at_end = true;
  for (int i = 0; i < 4; ++i) {
    all_at_end = all_at_end && last.at_end[i];
    n_up += last.side[i] > 0;
    n_lo += last.side[i] < 0;
  }
  const int crowded = !all_at_end ? 0 : n_up >= 3 ? +1 : n_lo >= 3 ? -1 : 0;
  if (crowded != 0) {
    for (int i = 0; i < 4; ++i) {
      if (last.side[i] == crowded && preferredEnd(i) != crowded && !last.held[i]) {
        start(s, i, -crowded);
        return;
      }
    }
  }
  int best = -1;
  double best_time = INFINITY;
  for (int i = 0; i < 4; ++i) {
    if (last.need[i] == 0 || last.held[i]) continue;
    // Among arms that need it as soon, the one whose preferred end it is goes first.
    const double key = last.cross_time[i] - (preferredEnd(i) == last.need[i] ? 1e-3 : 0.0);
    if (key < best_time) {
      best_time = key;
      best = i;
    }
  }
  if (best >= 0) start(s, best, last.need[best]);
}

}  // namespace

double seamPhaseBudget(SeamState::Phase p, const Model& m, const AllocatorConfig& c) {
  const ServoParams& sv = m.params.servo;
  const double tau_s = sv.response == ServoResponse::kFirstOrder ? sv.time_constant
                                                                : 2.0 * sv.damping / sv.natural_frequency;
  const double tau_r = m.params.rotor.time_constant;
  switch (p) {
    case Phase::kSpinDown:  // from T_max to 1 % of it: tau_r ln(100)
      return c.transit_fade + tau_r * std::log(100.0) + 0.01;
    case Phase::kRamp:
      return (sv.alpha_max - sv.alpha_min) / sv.rate_max + 0.01;
    case Phase::kSettle:
      return 8.0 * tau_s + 0.02;
    case Phase::kSpinUp:
      return c.transit_fade + kSpinUpTimeConstants * tau_r;
    case Phase::kIdle:
      break;
  }
  return INFINITY;
}

SeamState seamStep(const SeamState& s0, const SeamReport& last, const StateVector& x, const ActuatorCommand* previous,
                   const Model& model, const AllocatorConfig& c) {
  SeamState s = s0;
  s.warn = false;
  if (!c.seam_guard) return s;
  if (!previous) {  // no command to continue from: nothing in transit
    if (s.inTransit()) toIdle(s);
    return s;
  }
  ++s.phase_ticks;
  const int j = s.transit_arm;
  if (s.inTransit() && last.valid && last.held[j]) {  // its alpha is known stuck: it cannot finish
    abandon(s, true);
    return s;
  }
  const ServoParams& sv = model.params.servo;
  const double target = s.target > 0 ? sv.alpha_max : sv.alpha_min;
  const double t_max = 2.0 * model.params.rotor.thrust_coefficient * model.params.rotor.speed_max *
                       model.params.rotor.speed_max;
  const double dt = c.control_period;
  switch (s.phase) {
    case Phase::kIdle:
      startRule(last, s);
      return s;
    case Phase::kSpinDown:
      if (armThrust(model, x, j) <= c.transit_thrust_fraction * t_max) enter(s, Phase::kRamp);
      break;
    case Phase::kRamp:
      if (previous->alpha[j] == target) enter(s, Phase::kSettle);
      break;
    case Phase::kSettle:
      if (std::abs(x[idx::kAlpha + j] - target) <= kSettleTol) enter(s, Phase::kSpinUp);
      break;
    case Phase::kSpinUp: {
      const double T = armThrust(model, x, j), Tc = last.thrust_cmd[j];
      const double t_phase = static_cast<double>(s.phase_ticks) * dt;
      if ((t_phase >= c.transit_fade && std::abs(T - Tc) <= kSpinUpTol * Tc + c.transit_thrust_fraction * t_max) ||
          t_phase >= seamPhaseBudget(Phase::kSpinUp, model, c)) {
        ++s.transits;
        toIdle(s);
      }
      return s;
    }
  }
  // The phase in force now (one just entered has phase_ticks 0) against its budget.
  if (s.inTransit() && static_cast<double>(s.phase_ticks) * dt > 2.0 * seamPhaseBudget(s.phase, model, c)) abandon(s, false);
  return s;
}

}  // namespace morpheus
