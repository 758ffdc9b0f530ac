#include "morpheus/export/recorder.hpp"

namespace morpheus {

FlightRecorder::FlightRecorder(const Scenario& s) : every_(s.ticksPerExport()) {
  samples_.reserve(static_cast<std::size_t>(s.numTicks() / every_ + 2));
}

void FlightRecorder::atTick(long k, bool last, double t, const StateVector& x) {
  if ((k % every_ != 0 && !last) || k == last_tick_) return;
  // The capacity covers every multiple of every_ up to numTicks() and one last tick; a tick
  // beyond it cannot come, but it would be dropped rather than allocate.
  if (samples_.size() == samples_.capacity()) return;
  last_tick_ = k;
  ExportSample e;
  e.t = t;
  for (int c = 0; c < 3; ++c) e.p_W[c] = x[idx::kP + c];
  for (int c = 0; c < 4; ++c) e.q_WB[c] = x[idx::kQ + c];
  for (int i = 0; i < 4; ++i) {
    e.alpha[i] = x[idx::kAlpha + i];
    e.beta[i] = x[idx::kBeta + i];
  }
  for (int j = 0; j < 8; ++j) e.omega[j] = x[idx::kOmega + j];
  samples_.push_back(e);
}

}  // namespace morpheus
