// Vehicle parameters (what a vehicle file holds) and their validation.
//
// Frames: B is the body frame (x forward, y left, z up) with its origin at the centre of mass.
// Arm i's gimbal centre is p_BAi (m, expressed in B). All units SI.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "morpheus/model/aero.hpp"
#include "morpheus/model/camera.hpp"
#include "morpheus/model/contact.hpp"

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

// The vehicle's collision shapes (vehicle file `shapes`), for clearance and collision with the
// world (world/world.hpp). Body: a box centred at the centre of mass, axes along B. Rotor discs:
// cylinders of the given radius and thickness, coaxial with arm i's thrust direction u_i, the
// upper one centred at p_BAi + rotor_offset u_i, the lower at p_BAi - rotor_offset u_i.
struct VehicleShapes {
  Eigen::Vector3d body_size = Eigen::Vector3d(0.30, 0.30, 0.10);  // m, full extents
  double rotor_radius = 0.11;     // m
  double rotor_thickness = 0.01;  // m
  double rotor_offset = 0.03;     // m, along u_i
};

// The body-fixed tool (vehicle file `tool`): a rod (a cylinder of rod_radius from rod_base_B to
// the tip centre) ending in the tip sphere that touches the world (contact.p_BT, tip_radius and
// the contact material, model/contact.hpp). contact.enabled is the tool's presence.
struct ToolParams {
  Eigen::Vector3d rod_base_B = Eigen::Vector3d(0.15, 0.0, 0.0);  // m
  double rod_radius = 0.005;      // m
  ContactParams contact;
};

// The PX4 link's actuator mapping (vehicle file `px4.outputs`; sim/px4_messages.hpp): which
// HIL_ACTUATOR_CONTROLS output (index 0..15) drives which actuator, and the actuator's values at
// the output's ends (rotor pairs: u in [0, 1]; servos: u in [-1, 1]). Not given: MorphEUS's
// default, outputs 0..3 the rotor pairs of arms 1..4, 4..7 their alpha, 8..11 their beta, each over
// the actuator's whole range.
enum class Px4Actuator { kNone, kRotorPair, kAlpha, kBeta };
struct Px4OutputSpec {
  Px4Actuator actuator = Px4Actuator::kNone;
  int arm = 0;                 // 0..3
  bool has_min = false, has_max = false;
  double min = 0.0, max = 0.0;  // rad/s or rad at u_min and u_max (default: the actuator's range)
};
struct Px4Params {
  bool given = false;  // px4.outputs in the vehicle file
  std::array<Px4OutputSpec, 16> outputs{};
  std::string where;   // file:line:column of px4.outputs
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
  VehicleShapes shapes;
  ToolParams tool;
  CameraParams camera;
  DragParams drag;  // body drag (model/aero.hpp), zero by default
  Px4Params px4;    // the PX4 link's output mapping

  // Per-arm maximum thrust (both rotors at speed_max), N.
  double maxArmThrust() const { return 2.0 * rotor.thrust_coefficient * rotor.speed_max * rotor.speed_max; }
};

// Apply the keys present in a vehicle map (file contents or inline overrides) onto `params`.
void applyVehicleYaml(MapReader& reader, VehicleParams& params);
// Apply only the actuator-model keys (scenario `actuators.servo` / `actuators.rotor`).
void applyServoModelYaml(MapReader& reader, ServoParams& servo);
void applyRotorModelYaml(MapReader& reader, RotorParams& rotor);

// The vehicle file's `px4` section (model/vehicle_px4.cpp): read, and its key table.
void applyPx4Yaml(MapReader& reader, VehicleParams& params);
std::vector<KeySpec> px4Keys();
// The resolved output specs (min/max filled in; the default when not given).
std::array<Px4OutputSpec, 16> px4Outputs(const VehicleParams& params);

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
