// The trajectory export's samples (docs/export.md): recorded at the control ticks that are
// multiples of ticksPerExport() and at the last tick the run reaches, into a buffer reserved
// before the run (sample() does not allocate; tests/test_no_alloc.cpp).
#pragma once

#include <array>
#include <vector>

#include "morpheus/model/dynamics.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

// One animation key: the state's pose and gimbal angles at time t.
struct ExportSample {
  double t = 0.0;                     // s
  std::array<double, 3> p_W{};        // m, the body's centre of mass in W
  std::array<double, 4> q_WB{};       // w, x, y, z (unit)
  std::array<double, 4> alpha{};      // rad, arm i's outer gimbal stage (about y_B)
  std::array<double, 4> beta{};       // rad, arm i's inner gimbal stage (about the rotated x)
  std::array<double, 8> omega{};      // rad/s, rotor 2i upper, 2i + 1 lower of arm i
};

class FlightRecorder {
 public:
  // Reserves every sample a run of the scenario can take (duration * export_rate + 2).
  explicit FlightRecorder(const Scenario& s);
  // The tick loop's hook, at tick k after the tick's command took effect: records a sample when k
  // is a multiple of ticksPerExport() or `last` (the last tick the run reaches), once per tick.
  void atTick(long k, bool last, double t, const StateVector& x);
  long ticksPerSample() const { return every_; }
  const std::vector<ExportSample>& samples() const { return samples_; }

 private:
  long every_;
  long last_tick_ = -1;
  std::vector<ExportSample> samples_;
};

}  // namespace morpheus
