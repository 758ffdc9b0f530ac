#include "morpheus/sim/faults_sim.hpp"

#include <fmt/format.h>

#include <cmath>

#include "morpheus/control/fault_allocation.hpp"

namespace morpheus {

namespace {
constexpr double kTimeTol = 1e-9;  // s: an event at t applies at the tick t_k >= t - this
}

FaultRunner::FaultRunner(const Scenario& s, const Allocator* base) : s_(s), rec_(s.faults.events.size()) {
  if (base) alloc_ = std::make_unique<FaultAllocator>(*base);
}

FaultRunner::~FaultRunner() = default;

void FaultRunner::applyToPlant(const FaultEvent& e, Model& m, StateVector& x) {
  PlantFaults& f = m.faults;
  const int j = 2 * e.arm + e.rotor, k = e.arm + 4 * e.servo;
  switch (e.kind) {
    case FaultEvent::Kind::kRotorDead:
      f.motor_dead[j] = true;
      break;
    case FaultEvent::Kind::kRotorThrust:
      f.thrust_scale[j] = e.factor;
      break;
    case FaultEvent::Kind::kArmLost:
      f.motor_dead[2 * e.arm] = f.motor_dead[2 * e.arm + 1] = true;
      break;
    case FaultEvent::Kind::kServoStuck:
      f.servo_stuck[k] = true;
      f.servo_angle[k] = e.has_angle ? e.angle : x[idx::kAlpha + k];
      if (!e.has_angle) x[idx::kAlphaRate + k] = 0.0;  // a second-order servo stops there
      break;
    case FaultEvent::Kind::kServoRate:
      f.servo_rate_max[k] = e.rate_max;
      break;
  }
}

// The controller's view: a dead motor or lost arm is factor 0, a weakened rotor its factor, a
// stuck servo its angle (measured: the servo angles are in the state). A lowered rate limit
// changes no allocation (a slower servo is a lag, not a lost degree of freedom).
void FaultRunner::learn(const FaultEvent& e, const Model& m) {
  const int j = 2 * e.arm + e.rotor, k = e.arm + 4 * e.servo;
  switch (e.kind) {
    case FaultEvent::Kind::kRotorDead:
      know_.rotor_factor[j] = 0.0;
      break;
    case FaultEvent::Kind::kRotorThrust:
      if (know_.rotor_factor[j] > 0.0) know_.rotor_factor[j] = e.factor;
      break;
    case FaultEvent::Kind::kArmLost:
      know_.rotor_factor[2 * e.arm] = know_.rotor_factor[2 * e.arm + 1] = 0.0;
      break;
    case FaultEvent::Kind::kServoStuck:
      know_.servo_stuck[k] = true;
      know_.servo_angle[k] = m.faults.servo_angle[k];
      break;
    case FaultEvent::Kind::kServoRate:
      break;
  }
}

bool FaultRunner::alphaHoldsOnly(AlphaHolds& holds) const {
  if (!know_.any()) return false;
  for (int k = 0; k < 8; ++k) {
    if (know_.rotor_factor[k] != 1.0) return false;
  }
  for (int i = 0; i < 4; ++i) {
    if (know_.servo_stuck[4 + i]) return false;
    holds.held[i] = know_.servo_stuck[i];
    holds.angle[i] = know_.servo_angle[i];
  }
  return true;
}

bool FaultRunner::update(double t, Model& m, StateVector& x) {
  bool plant = false, learned = false;
  for (std::size_t i = 0; i < rec_.size(); ++i) {
    const FaultEvent& e = s_.faults.events[i];
    Record& r = rec_[i];
    if (r.applied_at < 0.0 && t >= e.t - kTimeTol) {
      applyToPlant(e, m, x);
      r.applied_at = t;
      plant = true;
    }
    if (r.applied_at >= 0.0 && r.detected_at < 0.0 && t >= r.applied_at + e.detection_delay - kTimeTol) {
      learn(e, m);
      r.detected_at = t;
      ++known_;
      learned = true;
    }
  }
  if (learned && alloc_) {
    alloc_->configure(know_);
    const DegradationMode before = mode_;
    mode_ = alloc_->mode();
    if (mode_ > worst_) worst_ = mode_;
    if (mode_ != DegradationMode::kFull && before == DegradationMode::kFull) {
      if (degraded_at_ < 0.0) degraded_at_ = t;
      warn_pending_ = true;
    }
  }
  return plant;
}

void FaultRunner::filterCommand(const Model& m, ActuatorCommand& cmd) {
  const PlantFaults& f = m.faults;
  for (int j = 0; j < kNumRotors; ++j) {
    if (f.motor_dead[j]) cmd.omega[j] = 0.0;
  }
  for (int i = 0; i < kNumArms; ++i) {
    if (f.servo_stuck[i]) cmd.alpha[i] = f.servo_angle[i];
    if (f.servo_stuck[4 + i]) cmd.beta[i] = f.servo_angle[4 + i];
  }
}

std::string FaultRunner::warningText() const {
  std::string dirs;
  if (alloc_) {
    const auto& L = alloc_->lostDirections();
    for (int c = 0; c < 6 - alloc_->rank(); ++c) {
      dirs += fmt::format("{}[{:.3f}, {:.3f}, {:.3f} | {:.3f}, {:.3f}, {:.3f}]", c ? ", " : "", L(0, c), L(1, c),
                          L(2, c), L(3, c), L(4, c), L(5, c));
    }
  }
  return fmt::format(
      "{}: warning: full 6-DoF control lost at t = {} s (allocation rank {}): degraded mode '{}' (priority: force, "
      "then tilt torque, then yaw); wrench directions [f | tau] out of reach: {}",
      s_.name, degraded_at_, alloc_ ? alloc_->rank() : 0, degradationName(mode_), dirs);
}

nlohmann::json FaultRunner::summaryJson() const {
  nlohmann::json ev = nlohmann::json::array();
  for (std::size_t i = 0; i < rec_.size(); ++i) {
    const FaultEvent& e = s_.faults.events[i];
    nlohmann::json o = {{"type", faultKindName(e.kind)}, {"t", e.t}, {"arm", e.arm + 1},
                        {"detection_delay", e.detection_delay}};
    if (e.kind == FaultEvent::Kind::kRotorDead || e.kind == FaultEvent::Kind::kRotorThrust) {
      o["rotor"] = e.rotor == 0 ? "upper" : "lower";
    }
    if (e.kind == FaultEvent::Kind::kServoStuck || e.kind == FaultEvent::Kind::kServoRate) {
      o["servo"] = e.servo == 0 ? "alpha" : "beta";
    }
    if (e.kind == FaultEvent::Kind::kRotorThrust) o["factor"] = e.factor;
    if (e.kind == FaultEvent::Kind::kServoStuck && e.has_angle) o["angle"] = e.angle;
    if (e.kind == FaultEvent::Kind::kServoRate) o["rate_max"] = e.rate_max;
    o["applied_at"] = rec_[i].applied_at >= 0.0 ? nlohmann::json(rec_[i].applied_at) : nlohmann::json(nullptr);
    o["detected_at"] = rec_[i].detected_at >= 0.0 ? nlohmann::json(rec_[i].detected_at) : nlohmann::json(nullptr);
    ev.push_back(o);
  }
  nlohmann::json j = {{"events", ev}, {"mode", degradationName(mode_)}, {"worst_mode", degradationName(worst_)}};
  j["degraded_at"] = degraded_at_ >= 0.0 ? nlohmann::json(degraded_at_) : nlohmann::json(nullptr);
  if (alloc_) {
    j["allocation_rank"] = alloc_->rank();
    nlohmann::json caps = nlohmann::json::array();
    for (int i = 0; i < 4; ++i) caps.push_back(alloc_->armCapacity(i));
    j["arm_capacity"] = caps;
  }
  if (degraded_at_ >= 0.0) j["warning"] = warningText();
  return j;
}

std::vector<std::string> faultColumns() {
  std::vector<std::string> c;
  for (int i = 1; i <= 4; ++i) {
    for (const char* f : {"rotor{}_upper_ok", "rotor{}_lower_ok", "servo{}_alpha_ok", "servo{}_beta_ok"}) {
      c.push_back(fmt::format(fmt::runtime(f), i));
    }
  }
  c.emplace_back("faults_known");
  c.emplace_back("degraded");
  return c;
}

int fillFaultColumns(const Model& m, const FaultRunner& fr, double* row, int n) {
  const PlantFaults& f = m.faults;
  for (int i = 0; i < 4; ++i) {
    for (int j = 2 * i; j <= 2 * i + 1; ++j) row[n++] = !f.motor_dead[j] && f.thrust_scale[j] == 1.0 ? 1.0 : 0.0;
    for (int k = i; k <= i + 4; k += 4) row[n++] = !f.servo_stuck[k] && f.servo_rate_max[k] == 0.0 ? 1.0 : 0.0;
  }
  row[n++] = static_cast<double>(fr.knownEvents());
  row[n++] = static_cast<double>(static_cast<int>(fr.mode()));
  return n;
}

}  // namespace morpheus
