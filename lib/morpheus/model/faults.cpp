#include "morpheus/model/faults.hpp"

namespace morpheus {

const char* faultKindName(FaultEvent::Kind k) {
  switch (k) {
    case FaultEvent::Kind::kRotorDead:
      return "rotor_dead";
    case FaultEvent::Kind::kRotorThrust:
      return "rotor_thrust";
    case FaultEvent::Kind::kServoStuck:
      return "servo_stuck";
    case FaultEvent::Kind::kServoRate:
      return "servo_rate";
    case FaultEvent::Kind::kArmLost:
      return "arm_lost";
  }
  return "unknown";
}

}  // namespace morpheus
