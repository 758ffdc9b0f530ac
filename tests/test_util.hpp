// Helpers shared by the physics tests: scenarios built in code, run tick by tick.
#pragma once

#include <vector>

#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"

namespace morpheus::test {

// Default vehicle, gravity on, one open-loop point with every actuator at zero.
inline Scenario baseScenario(double duration = 1.0, double rate = 1000.0) {
  Scenario s;
  s.name = "test";
  s.duration = duration;
  s.control_rate = rate;
  s.output.log_rate = rate;
  s.schedule.points.push_back({0.0, ActuatorCommand{}});
  return s;
}

// The state at every tick t_k = k / rate, k = 0..N (after the tick's command took effect).
struct Trace {
  std::vector<double> t;
  std::vector<StateVector> x;
  IntegratorStats stats;
  bool ok = true;
};

inline Trace simulate(const Scenario& s) {
  Trace tr;
  Simulation sim(s);
  const long n = s.numTicks();
  for (long k = 0;; ++k) {
    if (!sim.prepareTick()) {
      tr.ok = false;
      break;
    }
    tr.t.push_back(sim.time());
    tr.x.push_back(sim.state());
    if (k == n) break;
    if (!sim.integrateTick()) {
      tr.ok = false;
      break;
    }
  }
  tr.stats = sim.integrator().stats();
  return tr;
}

inline ActuatorCommand uniformCommand(double alpha, double beta, double omega) {
  ActuatorCommand c;
  c.alpha.setConstant(alpha);
  c.beta.setConstant(beta);
  c.omega.setConstant(omega);
  return c;
}

}  // namespace morpheus::test
