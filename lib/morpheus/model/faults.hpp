// Actuator faults (docs/faults.md): the schedule a scenario gives, the plant's fault state and
// the controller's knowledge of it. Nothing here allocates after construction.
//
// Plant side (what the dynamics see; changed only at control-tick boundaries):
//   rotor j thrust and drag coefficients scaled by thrust_scale[j] (a damaged propeller: both
//   scale with the blade area; 0 = propeller lost); a dead motor gets speed command 0 (it spins
//   down with the rotor time constant); a stuck servo's command is replaced by its stuck angle
//   (with first-order servos a' = sat((c - a)/T) is then exactly 0 at the angle; a second-order
//   servo's rate state is zeroed when it sticks where it is); a servo's rate limit can be
//   lowered (servo_rate_max[k]). An arm lost is both of its motors dead: the mass and inertia
//   are unchanged (a propulsion loss, not a structural one).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace morpheus {

struct FaultEvent {
  enum class Kind { kRotorDead, kRotorThrust, kServoStuck, kServoRate, kArmLost };
  Kind kind = Kind::kRotorDead;
  double t = 0.0;              // s, applied at the first control tick at or after t
  int arm = 0;                 // 0..3 (arm 1..4)
  int rotor = 0;               // 0 upper, 1 lower (rotor faults)
  int servo = 0;               // 0 alpha, 1 beta (servo faults)
  double factor = 1.0;         // kRotorThrust: thrust (and drag) coefficient factor in [0, 1]
  bool has_angle = false;      // kServoStuck: at `angle` (else where it is at t)
  double angle = 0.0;          // rad
  double rate_max = 0.0;       // kServoRate: the new rate limit, rad/s
  double detection_delay = 0.0;  // s, the controller learns of it this long after it is applied
  std::string where;           // file:line:column of the event (messages)
};

struct FaultSchedule {
  std::vector<FaultEvent> events;  // in the order given (times need not be sorted)
  bool empty() const { return events.empty(); }
};

const char* faultKindName(FaultEvent::Kind k);

// The plant's fault state, held in the Model (dynamics.hpp) and read by the right-hand side.
struct PlantFaults {
  std::array<double, 8> thrust_scale{1, 1, 1, 1, 1, 1, 1, 1};  // rotor j: c_t and c_q factor
  std::array<bool, 8> motor_dead{};                            // rotor j: speed command 0
  std::array<bool, 8> servo_stuck{};                           // servo k (0..3 alpha, 4..7 beta)
  std::array<double, 8> servo_angle{};                         // rad, the stuck angle
  std::array<double, 8> servo_rate_max{};                      // rad/s, 0 = the vehicle's rate_max
};

// What the controller knows (the detected events), in allocation terms. Per rotor j the factor
// the allocator assumes (0 dead), per servo channel k whether it is stuck and at which angle.
struct ActuatorKnowledge {
  std::array<double, 8> rotor_factor{1, 1, 1, 1, 1, 1, 1, 1};
  std::array<bool, 8> servo_stuck{};
  std::array<double, 8> servo_angle{};
  bool any() const {
    for (int k = 0; k < 8; ++k) {
      if (rotor_factor[k] != 1.0 || servo_stuck[k]) return true;
    }
    return false;
  }
};

}  // namespace morpheus
