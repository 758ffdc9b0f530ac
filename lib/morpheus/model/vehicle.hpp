// Vehicle parameters (what a vehicle file holds) and their validation.
//
// Frames: B is the body frame (x forward, y left, z up) with its origin at the centre of mass.
// Arm i's gimbal centre is p_BAi (m, expressed in B). All units SI.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace morpheus {

class MapReader;
struct KeySpec;

enum class ServoResponse { kFirstOrder, kSecondOrder };

struct RotorParams {
  double thrust_coefficient = 1.0e-5;  // c_t, N/(rad/s)^2 per rotor
  double drag_coefficient = 1.6e-7;    // c_q, N m/(rad/s)^2 per rotor
  double inertia = 2.5e-5;             // I_r, kg m^2, rotor + motor bell about the spin axis
  double speed_min = 0.0;              // rad/s
  double speed_max = 1000.0;           // rad/s
  double time_constant = 0.03;         // s, first-order speed lag
};

struct ServoParams {
  double alpha_min = -M_PI;  // rad, about the body y axis
  double alpha_max = M_PI;   // rad
  double beta_min = -M_PI / 2;  // rad, about the rotated x axis
  double beta_max = M_PI / 2;   // rad
  double rate_max = 10.0;       // rad/s, |angle rate| limit of every servo
  ServoResponse response = ServoResponse::kFirstOrder;
  double time_constant = 0.02;       // s, first-order response
  double natural_frequency = 50.0;   // rad/s, second-order response
  double damping = 0.8;              // -, second-order response
};

struct VehicleParams {
  std::string name = "morpheus-default";
  double mass = 3.0;  // kg
  // kg m^2, about the centre of mass, expressed in B.
  Eigen::Matrix3d inertia = (Eigen::Matrix3d() << 0.056, 0, 0, 0, 0.056, 0, 0, 0, 0.108).finished();
  // p_BAi, m: arm 1 (+lx,+ly), arm 2 (+lx,-ly), arm 3 (-lx,-ly), arm 4 (-lx,+ly).
  std::array<Eigen::Vector3d, 4> arm_positions = {
      Eigen::Vector3d(0.2, 0.2, 0.0), Eigen::Vector3d(0.2, -0.2, 0.0),
      Eigen::Vector3d(-0.2, -0.2, 0.0), Eigen::Vector3d(-0.2, 0.2, 0.0)};
  RotorParams rotor;
  ServoParams servo;

  // Per-arm maximum thrust (both rotors at speed_max), N.
  double maxArmThrust() const { return 2.0 * rotor.thrust_coefficient * rotor.speed_max * rotor.speed_max; }
};

// Apply the keys present in a vehicle map (file contents or inline overrides) onto `params`.
void applyVehicleYaml(MapReader& reader, VehicleParams& params);
// Apply only the actuator-model keys (scenario `actuators.servo` / `actuators.rotor`).
void applyServoModelYaml(MapReader& reader, ServoParams& servo);
void applyRotorModelYaml(MapReader& reader, RotorParams& rotor);

// The vehicle file's keys (README "Vehicle file"): types, the ranges the reader checks, defaults
// (from VehicleParams{}), units and meaning. Paths without the "vehicle." prefix.
const std::vector<KeySpec>& vehicleKeys();
// The entry of one key ("rotor.time_constant"); std::logic_error when absent.
const KeySpec& vehicleKey(const std::string& path);

// Physical validity: positive mass, symmetric positive-definite inertia satisfying the triangle
// inequality, ordered limits, every parameter within its vehicleKeys() range (a backstop: the
// readers check each key where it is written). Throws InputError naming `where`.
void validateVehicle(const VehicleParams& params, const std::string& where);

}  // namespace morpheus
