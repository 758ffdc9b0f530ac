// A scenario, read strictly from YAML (see README "Scenario schema").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "morpheus/control/allocation.hpp"
#include "morpheus/control/controller.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/control/trajectory.hpp"
#include "morpheus/integrate/integrator.hpp"
#include "morpheus/model/vehicle.hpp"
#include "morpheus/scenario/sweep.hpp"
#include "morpheus/model/wind.hpp"
#include "morpheus/sensors/sensors.hpp"
#include "morpheus/world/world.hpp"

namespace morpheus {

// Open-loop actuator schedule: commands at given times, sampled at each control tick.
struct OpenLoopSchedule {
  enum class Interpolation { kStep, kLinear };
  struct Point {
    double t = 0.0;  // s
    ActuatorCommand cmd;
  };
  Interpolation interpolation = Interpolation::kStep;
  std::vector<Point> points;  // t strictly increasing, points[0].t == 0

  // The command at time t: the last point at or before t (step), or linear between points.
  // No allocation.
  ActuatorCommand at(double t) const;
};

struct InitialState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // m/s
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();  // rad/s, body frame
};

struct OutputConfig {
  std::string dir;          // "" = out/<name>
  double log_rate = 100.0;  // rows per second
  bool csv = true;
  // Format CSV rows on a writer thread (CsvWriter's background mode) or on the simulation's
  // thread. kAuto: the thread when the run logs at least kAutoWriterThreadRows rows and the
  // process may run on two or more CPUs (useWriterThread in simulation.hpp; README).
  enum class WriterThread { kAuto, kOn, kOff };
  WriterThread writer_thread = WriterThread::kAuto;
  // Trajectory export (docs/export.md): flight.glb and replay.json, samples at export_rate.
  bool export_gltf = false;      // output.export
  double export_rate = 50.0;     // Hz, animation samples per second; must divide controller.rate
  bool export_spin = false;      // rotor spin animation
  std::string export_meshes;     // folder of the vehicle part meshes (body.glb, ...), resolved
  // The vehicle part meshes (exportPartNames() order), loaded at scenario load when export_gltf.
  std::vector<std::shared_ptr<const TriangleMesh>> export_parts;
};

// Divergence bounds: a run whose state leaves them stops with exit code 3.
struct Limits {
  double max_position = 1e4;      // m, |p_W|
  double max_speed = 1e3;         // m/s, |v_W|
  double max_rate = 1e3;          // rad/s, |w_B|
  double max_residual = INFINITY; // N and N m, allocation residual (closed loop); inf = no check
};

// A metric threshold, over the whole run or over the window [from, to] (s) of simulated time.
struct Expectation {
  std::string metric;
  bool has_max = false, has_min = false;
  double max = 0.0, min = 0.0;
  bool windowed = false;  // from/to given
  double from = 0.0, to = INFINITY;
  // The name its value is reported under (summary.json `metrics`, batch.csv, the batch line): the
  // metric's, with its window when it has one: `contact_fraction[6,42]`.
  std::string reportedName() const;
};

// The outcome a scenario expects (`expect: {status: ...}`): a completed flight, or a flight that
// ends in a collision by design (scenarios/conduit_collision.yaml).
enum class ExpectedStatus { kOk, kCollision };

// The camera's target (scenario `camera.target`), resolved at load to a point in W.
struct CameraTarget {
  enum class Kind { kNone, kPoint, kMesh, kPrimitive };
  Kind kind = Kind::kNone;
  std::string object;  // the mesh or primitive named
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  // m
};

struct Scenario {
  std::string file;  // the scenario file it was read from
  std::string name;
  std::string description;
  double duration = 0.0;  // s
  std::uint64_t seed = 0;
  VehicleParams vehicle;
  bool ideal_actuators = false;
  Eigen::Vector3d gravity_W = Eigen::Vector3d(0.0, 0.0, -9.81);  // m/s^2
  WindConfig wind;  // environment.wind (scenario/wind_yaml.cpp)
  double control_rate = 1000.0;  // Hz
  enum class ControlMode { kOpenLoop, kGeometric };
  ControlMode mode = ControlMode::kOpenLoop;
  OpenLoopSchedule schedule;     // open_loop
  ControllerGains gains;         // geometric
  AllocatorConfig allocator;     // geometric
  Trajectory trajectory;         // geometric
  InitialState initial;
  IntegratorConfig integrator;
  OutputConfig output;
  Limits limits;
  WorldConfig world;           // meshes loaded at scenario load
  CameraTarget camera_target;  // with the vehicle's camera
  FaultSchedule faults;        // actuator faults (scenario `faults`, docs/faults.md)
  SensorsConfig sensors;       // vehicle file and scenario `sensors` (scenario/sensors_yaml.cpp)
  std::vector<Expectation> expect;
  ExpectedStatus expect_status = ExpectedStatus::kOk;  // expect.status
  SweepSpec sweep;           // `sweep:` (batch only; a single run ignores it)
  std::string vehicle_file;  // the vehicle file read, "" when none (batch ids hash its contents)

  long numTicks() const;      // duration * control_rate, exactly an integer
  long ticksPerLog() const;   // control_rate / log_rate, exactly an integer
  long ticksPerExport() const;  // control_rate / output.export_rate, exactly an integer
};

// Metrics that `expect` may name: every run, and closed-loop runs only; with a non-empty world,
// with the tool, with the camera.
const std::vector<std::string>& openLoopMetricNames();
const std::vector<std::string>& closedLoopMetricNames();
const std::vector<std::string>& worldMetricNames();
const std::vector<std::string>& contactMetricNames();
const std::vector<std::string>& cameraMetricNames();

struct KeySpec;
// The scenario's keys (README "Scenario schema"): types, the ranges the reader checks, defaults
// (from Scenario{}), units and meaning. The vehicle's keys are vehicleKeys() (vehicle.hpp).
const std::vector<KeySpec>& scenarioKeys();
// The entry `path` of scenarioKeys(); std::logic_error when absent (a programming error).
const KeySpec& scenarioKey(const std::string& path);
// Both key tables as markdown, as `morpheus-sim schema` prints them and the README holds them
// between its schema markers.
std::string schemaMarkdown();

// Read and validate a scenario. `sets` are "PATH=VALUE" overrides applied to the YAML tree
// before it is read. Throws InputError (file:line:column) on any problem.
Scenario loadScenario(const std::string& path, const std::vector<std::string>& sets = {});
// The same from YAML text (a string or a map built in memory): `name` stands for the file in
// messages and summary.json ("<yaml string>:3:5: ..."); relative file names in it (vehicle,
// meshes) are resolved against the current directory.
Scenario loadScenarioText(const std::string& text, const std::string& name, const std::vector<std::string>& sets = {});

// Read and validate a vehicle file alone (the `envelope` command). `sets` are "vehicle.KEY=VALUE"
// overrides, as on a scenario that names this file as its vehicle. Throws InputError.
VehicleParams loadVehicleFile(const std::string& path, const std::vector<std::string>& sets = {});

}  // namespace morpheus
