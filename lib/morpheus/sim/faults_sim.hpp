// The fault schedule at run time (docs/faults.md): applies each event to the plant at its tick,
// tells the controller after the detection delay (re-deriving the fault-aware allocation then),
// filters the plant's command (dead motors, stuck servos) and records what happened for the
// CSV health flags and summary.json's `faults` section. No heap allocation per tick (the records
// are sized at construction; the re-derivation uses fixed-size storage).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "morpheus/control/degradation.hpp"
#include "morpheus/model/faults.hpp"
#include "morpheus/scenario/scenario.hpp"

namespace morpheus {

class Allocator;
struct AlphaHolds;     // control/allocation.hpp
class FaultAllocator;  // control/fault_allocation.hpp

class FaultRunner {
 public:
  FaultRunner(const Scenario& s, const Allocator* base);
  ~FaultRunner();
  FaultRunner(const FaultRunner&) = delete;
  FaultRunner& operator=(const FaultRunner&) = delete;

  // At the tick at time t (before the controller): apply the events due to the plant (model and
  // state) and update the controller's knowledge. Returns true when the plant changed.
  bool update(double t, Model& model, StateVector& x);
  // The plant's command: a dead motor gets 0, a stuck servo its stuck angle.
  static void filterCommand(const Model& model, ActuatorCommand& cmd);

  bool controllerKnows() const { return know_.any(); }
  const FaultAllocator* allocator() const { return alloc_.get(); }
  // What the controller knows is only stuck alpha servos: fills `holds` (the run then keeps the
  // seam guard and the gimbal-lock blend of the nominal allocation, holding those arms; otherwise
  // the fault-aware allocation takes over).
  bool alphaHoldsOnly(AlphaHolds& holds) const;
  DegradationMode mode() const { return mode_; }
  long knownEvents() const { return known_; }
  // A degradation began at the last update() (the Simulation's caller warns once on stderr).
  bool takeWarning() {
    const bool w = warn_pending_;
    warn_pending_ = false;
    return w;
  }
  std::string warningText() const;
  nlohmann::json summaryJson() const;

 private:
  struct Record {
    double applied_at = -1.0, detected_at = -1.0;  // s, -1 not yet
  };
  const Scenario& s_;
  std::vector<Record> rec_;
  ActuatorKnowledge know_;
  std::unique_ptr<FaultAllocator> alloc_;
  DegradationMode mode_ = DegradationMode::kFull;
  DegradationMode worst_ = DegradationMode::kFull;
  double degraded_at_ = -1.0;
  long known_ = 0;
  bool warn_pending_ = false;
  void applyToPlant(const FaultEvent& e, Model& model, StateVector& x);
  void learn(const FaultEvent& e, const Model& model);
};

// Health flags of the plant (CSV): rotor{i}_upper_ok, rotor{i}_lower_ok, servo{i}_alpha_ok,
// servo{i}_beta_ok (1 healthy, 0 faulted), then faults_known and degraded (DegradationMode).
int fillFaultColumns(const Model& model, const FaultRunner& f, double* row, int n);
std::vector<std::string> faultColumns();

}  // namespace morpheus
