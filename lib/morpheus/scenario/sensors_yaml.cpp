#include "morpheus/scenario/sensors_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

namespace morpheus {

namespace {

constexpr double kIntegerTol = 1e-9;

const KeySpec& sensorKey(const std::string& path) { return scenarioKey("sensors." + path); }

void readVector6(MapReader& r, const char* k, const std::string& spec, Eigen::Matrix<double, 6, 1>& out) {
  if (YAML::Node n = r.get(k)) out = readVectorInRange(n, r.childPath(k), r.source(), 6, sensorKey(spec));
}

// rate, position, rpy: every sensor's keys.
void readCommon(MapReader& r, const std::string& name, SensorCommon& c) {
  if (!c.present) c.where = locate(r.node(), r.path(), r.source());
  c.present = true;
  if (YAML::Node n = r.get("rate")) {
    c.rate = readInRange(n, r.childPath("rate"), r.source(), sensorKey(name + ".rate"));
    c.rate_where = locate(n, r.childPath("rate"), r.source());
  }
  r.ranged("position", c.p_BS, sensorKey(name + ".position"));
  r.ranged("rpy", c.rpy, sensorKey(name + ".rpy"));
}

void readInertial(MapReader& parent, const char* which, InertialErrors& e) {
  YAML::Node n = parent.get(which);
  if (!n) return;
  MapReader r(n, parent.childPath(which), parent.source());
  const std::string p = std::string("imu.") + which + ".";
  r.ranged("noise_density", e.noise_density, sensorKey(p + "noise_density"));
  r.ranged("bias_random_walk", e.bias_random_walk, sensorKey(p + "bias_random_walk"));
  r.ranged("turn_on_bias", e.turn_on_bias, sensorKey(p + "turn_on_bias"));
  r.ranged("scale", e.scale, sensorKey(p + "scale"));
  readVector6(r, "misalignment", p + "misalignment", e.misalignment);
  r.ranged("range", e.range, sensorKey(p + "range"));
  r.ranged("resolution", e.resolution, sensorKey(p + "resolution"));
  r.finish();
}

void readImu(MapReader& r, ImuConfig& c) {
  readCommon(r, "imu", c);
  readInertial(r, "accelerometer", c.accel);
  readInertial(r, "gyroscope", c.gyro);
  r.ranged("filter_cutoff", c.filter_cutoff, sensorKey("imu.filter_cutoff"));
}

void readMagnetometer(MapReader& r, MagnetometerConfig& c) {
  readCommon(r, "magnetometer", c);
  r.ranged("field", c.field_W, sensorKey("magnetometer.field"));
  r.ranged("noise", c.noise, sensorKey("magnetometer.noise"));
  r.ranged("hard_iron", c.hard_iron, sensorKey("magnetometer.hard_iron"));
  if (YAML::Node n = r.get("soft_iron")) {
    c.soft_iron = readMatrix3(n, r.childPath("soft_iron"), r.source());
    if (!(std::abs(c.soft_iron.determinant()) > 1e-3) || (c.soft_iron - Eigen::Matrix3d::Identity()).norm() > 1.0) {
      failAt(n, r.childPath("soft_iron"), r.source(),
             "expected a soft-iron matrix near the identity (|A - I| <= 1, |det A| > 1e-3)");
    }
  }
}

void readBarometer(MapReader& r, BarometerConfig& c) {
  readCommon(r, "barometer", c);
  r.ranged("reference_altitude", c.reference_altitude, sensorKey("barometer.reference_altitude"));
  r.ranged("noise", c.noise, sensorKey("barometer.noise"));
  r.ranged("drift", c.drift, sensorKey("barometer.drift"));
}

void readLatency(MapReader& r, const std::string& name, double& latency, std::string& where) {
  if (YAML::Node n = r.get("latency")) {
    latency = readInRange(n, r.childPath("latency"), r.source(), sensorKey(name + ".latency"));
    where = locate(n, r.childPath("latency"), r.source());
  }
}

void readGnss(MapReader& r, GnssConfig& c) {
  readCommon(r, "gnss", c);
  readLatency(r, "gnss", c.latency, c.latency_where);
  r.ranged("position_sigma", c.position_sigma, sensorKey("gnss.position_sigma"));
  r.ranged("time_constant", c.time_constant, sensorKey("gnss.time_constant"));
  r.ranged("velocity_sigma", c.velocity_sigma, sensorKey("gnss.velocity_sigma"));
  r.ranged("outage_probability", c.outage_probability, sensorKey("gnss.outage_probability"));
}

void readMocap(MapReader& r, MocapConfig& c) {
  readCommon(r, "mocap", c);
  readLatency(r, "mocap", c.latency, c.latency_where);
  r.ranged("position_noise", c.position_noise, sensorKey("mocap.position_noise"));
  r.ranged("attitude_noise", c.attitude_noise, sensorKey("mocap.attitude_noise"));
  r.ranged("dropout_probability", c.dropout_probability, sensorKey("mocap.dropout_probability"));
}

void readForceTorque(MapReader& r, ForceTorqueConfig& c) {
  readCommon(r, "force_torque", c);
  r.ranged("force_noise", c.force_noise, sensorKey("force_torque.force_noise"));
  r.ranged("torque_noise", c.torque_noise, sensorKey("force_torque.torque_noise"));
  readVector6(r, "bias", "force_torque.bias", c.bias);
}

void readEncoders(MapReader& r, EncoderConfig& c) {
  readCommon(r, "encoders", c);
  r.ranged("resolution", c.resolution, sensorKey("encoders.resolution"));
}

void readRotorSpeed(MapReader& r, RotorSpeedConfig& c) {
  readCommon(r, "rotor_speed", c);
  r.ranged("noise", c.noise, sensorKey("rotor_speed.noise"));
  r.ranged("resolution", c.resolution, sensorKey("rotor_speed.resolution"));
}

template <typename Config, typename Reader>
void readOne(MapReader& parent, SensorKind kind, Config& c, Reader read) {
  const char* name = sensorName(kind);
  YAML::Node n = parent.get(name);
  if (!n) return;
  MapReader r(n, parent.childPath(name), parent.source());
  read(r, c);
  r.finish();
}

void readSensorMaps(MapReader& r, SensorsConfig& c) {
  readOne(r, SensorKind::kImu, c.imu, readImu);
  readOne(r, SensorKind::kMagnetometer, c.magnetometer, readMagnetometer);
  readOne(r, SensorKind::kBarometer, c.barometer, readBarometer);
  readOne(r, SensorKind::kGnss, c.gnss, readGnss);
  readOne(r, SensorKind::kMocap, c.mocap, readMocap);
  readOne(r, SensorKind::kForceTorque, c.force_torque, readForceTorque);
  readOne(r, SensorKind::kEncoders, c.encoders, readEncoders);
  readOne(r, SensorKind::kRotorSpeed, c.rotor_speed, readRotorSpeed);
}

bool wholeRatio(double num, double den, long& out) {
  const double r = num / den;
  out = std::lround(r);
  return std::abs(r - std::round(r)) <= kIntegerTol * std::max(1.0, std::abs(r));
}

void resolveLatency(const Scenario& s, const std::string& name, double latency, const std::string& where, long& ticks) {
  if (!wholeRatio(latency * s.control_rate, 1.0, ticks)) {
    throw InputError(where + ": 'sensors." + name + ".latency': expected a whole number of control periods (1 / " +
                     formatNumber(s.control_rate) + " s), got " + formatNumber(latency) + " s");
  }
}

}  // namespace

void readVehicleSensors(MapReader& vehicle, Scenario& s) {
  YAML::Node n = vehicle.get("sensors");
  if (!n) return;
  MapReader r(n, vehicle.childPath("sensors"), vehicle.source());
  readSensorMaps(r, s.sensors);
  r.finish();
}

void readScenarioSensors(MapReader& top, Scenario& s) {
  YAML::Node n = top.get("sensors");
  if (!n) return;
  MapReader r(n, "sensors", top.source());
  r.boolean("enabled", s.sensors.enabled);
  if (YAML::Node sd = r.get("seed")) {
    s.sensors.seed = readUnsigned(sd, "sensors.seed", r.source());
    s.sensors.seed_given = true;
  }
  readSensorMaps(r, s.sensors);
  r.finish();
}

void resolveSensors(Scenario& s) {
  SensorsConfig& c = s.sensors;
  if (!c.seed_given) c.seed = s.seed;
  for (int i = 0; i < kNumSensorKinds; ++i) {
    const SensorKind kind = static_cast<SensorKind>(i);
    SensorCommon& sc = c.common(kind);
    if (!sc.present) continue;
    const std::string name = sensorName(kind);
    if (!(sc.rate > 0.0)) {
      throw InputError(sc.where + ": 'sensors." + name + "': `rate` (Hz, dividing controller.rate = " +
                       formatNumber(s.control_rate) + " Hz) is required");
    }
    if (sc.rate > s.control_rate * (1 + kIntegerTol) || !wholeRatio(s.control_rate, sc.rate, sc.period_ticks) ||
        sc.period_ticks < 1) {
      throw InputError(sc.rate_where + ": 'sensors." + name + ".rate': expected a rate that divides controller.rate = " +
                       formatNumber(s.control_rate) + " Hz a whole number of times, got " + formatNumber(sc.rate) +
                       " Hz");
    }
    sc.R_BS = rotationFromRpy(sc.rpy);
  }
  if (c.gnss.present) resolveLatency(s, "gnss", c.gnss.latency, c.gnss.latency_where, c.gnss.latency_ticks);
  if (c.mocap.present) resolveLatency(s, "mocap", c.mocap.latency, c.mocap.latency_where, c.mocap.latency_ticks);
  if (c.force_torque.present && !s.vehicle.tool.contact.enabled) {
    throw InputError(c.force_torque.where +
                     ": 'sensors.force_torque': the force/torque sensor measures the tool's contact, and the vehicle "
                     "has no tool (`tool.enabled: true`)");
  }
}

namespace {

using K = KeySpec::Kind;

void addCommon(std::vector<KeySpec>& keys, const std::string& name, const std::string& what) {
  using namespace schema;
  keys.push_back(plain(K::kMap, "sensors." + name, "map", "none", what));
  keys.push_back(required(openBelow(number("sensors." + name + ".rate", 0.0, 1e6, "Hz", 0.0,
                                           "samples per second; must divide controller.rate"))));
  keys.push_back(vector("sensors." + name + ".position", "[3] numbers", -1.0, 1.0, "m", "[0, 0, 0]",
                        "mount p_BS in B (within 1 m of the centre of mass)"));
  keys.push_back(vector("sensors." + name + ".rpy", "[3] numbers", -M_PI, M_PI, "rad", "[0, 0, 0]",
                        "mount roll, pitch, yaw: R_BS = R_z(yaw) R_y(pitch) R_x(roll)"));
}

void addInertial(std::vector<KeySpec>& keys, const std::string& which, const std::string& u, double range_hi) {
  using namespace schema;
  const std::string p = "sensors.imu." + which;
  keys.push_back(plain(K::kMap, p, "map", "error free", "the " + which + "'s errors"));
  keys.push_back(number(p + ".noise_density", 0.0, 10.0, u + "/sqrt(Hz)", 0.0,
                        "white noise density N: sigma per sample N sqrt(rate); the Allan deviation's -1/2 slope at 1 s"));
  keys.push_back(number(p + ".bias_random_walk", 0.0, 10.0, u + "/sqrt(s)", 0.0,
                        "bias random walk K: the Allan deviation's +1/2 slope line at 3 s"));
  keys.push_back(number(p + ".turn_on_bias", 0.0, 100.0, u, 0.0, "sigma of the constant bias drawn at the start"));
  keys.push_back(vector(p + ".scale", "[3] numbers", -0.5, 0.5, "", "[0, 0, 0]", "scale-factor errors per axis"));
  keys.push_back(vector(p + ".misalignment", "[6] numbers", -0.5, 0.5, "", "[0, 0, 0, 0, 0, 0]",
                        "cross-axis terms M_xy, M_xz, M_yx, M_yz, M_zx, M_zy: y = (I + diag(scale) + M) f + ..."));
  keys.push_back(orZero(openBelow(number(p + ".range", 0.0, range_hi, u, 0.0, "saturation |y| <= range (0: none)"))));
  keys.push_back(number(p + ".resolution", 0.0, 1.0, u, 0.0, "quantisation step (0: none)"));
}

}  // namespace

std::vector<KeySpec> sensorKeys() {
  using namespace schema;
  std::vector<KeySpec> k;
  k.push_back(plain(K::kMap, "sensors", "map", "the vehicle's sensors",
                    "enable the vehicle file's `sensors` and override their keys (the same maps as below); README "
                    "\"Sensors\", docs/sensors.md. Each present sensor writes sensor_NAME.csv"));
  k.push_back(plain(K::kBool, "sensors.enabled", "bool", "true", "false: no sensor is sampled (as without sensors)"));
  k.push_back(note(integer("sensors.seed", 0.0, 18446744073709551615.0, 0.0,
                           "seed of the sensors' draws (default: the scenario's `seed`)"),
                   "[0, 2^64 - 1]"));
  addCommon(k, "imu", "accelerometer (specific force at the mount, S frame) and gyroscope");
  addInertial(k, "accelerometer", "m/s^2", 1e4);
  addInertial(k, "gyroscope", "rad/s", 1e3);
  k.push_back(number("sensors.imu.filter_cutoff", 0.0, 1e5, "Hz", 0.0,
                     "first-order anti-alias filter on the true signals at the control rate (0: none)"));
  addCommon(k, "magnetometer", "the world field in S, hard and soft iron");
  k.push_back(vector("sensors.magnetometer.field", "[3] numbers", -1e-3, 1e-3, "T", "[2e-05, 0, -4.5e-05]",
                     "the world's magnetic field in W"));
  k.push_back(number("sensors.magnetometer.noise", 0.0, 1e-3, "T", 0.0, "white noise sigma per axis"));
  k.push_back(vector("sensors.magnetometer.hard_iron", "[3] numbers", -1e-3, 1e-3, "T", "[0, 0, 0]", "offset added in S"));
  k.push_back(plain(K::kMatrix, "sensors.magnetometer.soft_iron", "3x3 or [3] diagonal", "identity",
                    "A in m = A R_SW field + hard_iron; |A - I| <= 1"));
  addCommon(k, "barometer", "ISA static pressure at the mount's altitude");
  k.push_back(number("sensors.barometer.reference_altitude", -500.0, 10000.0, "m", 0.0, "altitude of z_W = 0"));
  k.push_back(number("sensors.barometer.noise", 0.0, 1e4, "Pa", 0.0, "white noise sigma"));
  k.push_back(number("sensors.barometer.drift", 0.0, 1e3, "Pa/sqrt(s)", 0.0, "random walk of the offset"));
  addCommon(k, "gnss", "antenna position and velocity in W, delayed");
  k.push_back(number("sensors.gnss.latency", 0.0, 10.0, "s", 0.0, "a whole number of control periods"));
  k.push_back(vector("sensors.gnss.position_sigma", "[3] numbers", 0.0, 100.0, "m", "[0, 0, 0]",
                     "first-order Gauss-Markov position error, stationary sigma per W axis"));
  k.push_back(openBelow(number("sensors.gnss.time_constant", 0.0, 1e6, "s", 100.0, "its correlation time")));
  k.push_back(vector("sensors.gnss.velocity_sigma", "[3] numbers", 0.0, 100.0, "m/s", "[0, 0, 0]", "white"));
  k.push_back(number("sensors.gnss.outage_probability", 0.0, 1.0, "", 0.0, "per sample: no fix (values NaN)"));
  addCommon(k, "mocap", "motion capture: the mount frame's pose in W, delayed");
  k.push_back(number("sensors.mocap.latency", 0.0, 10.0, "s", 0.0, "a whole number of control periods"));
  k.push_back(number("sensors.mocap.position_noise", 0.0, 10.0, "m", 0.0, "white sigma per axis"));
  k.push_back(number("sensors.mocap.attitude_noise", 0.0, 1.0, "rad", 0.0, "white rotation-vector sigma per axis"));
  k.push_back(number("sensors.mocap.dropout_probability", 0.0, 1.0, "", 0.0, "per sample: no pose (values NaN)"));
  addCommon(k, "force_torque", "the tool's contact wrench at the mount S (needs the tool)");
  k.push_back(number("sensors.force_torque.force_noise", 0.0, 1e4, "N", 0.0, "white sigma per axis"));
  k.push_back(number("sensors.force_torque.torque_noise", 0.0, 1e4, "N m", 0.0, "white sigma per axis"));
  k.push_back(vector("sensors.force_torque.bias", "[6] numbers", -1e4, 1e4, "N, N m", "[0, 0, 0, 0, 0, 0]",
                     "constant offset of fx fy fz tx ty tz"));
  addCommon(k, "encoders", "servo angles alpha, beta (position and rpy unused)");
  k.push_back(number("sensors.encoders.resolution", 0.0, 1.0, "rad", 0.0, "quantisation step (0: none)"));
  addCommon(k, "rotor_speed", "rotor speed telemetry (position and rpy unused)");
  k.push_back(number("sensors.rotor_speed.noise", 0.0, 1e3, "rad/s", 0.0, "white sigma"));
  k.push_back(number("sensors.rotor_speed.resolution", 0.0, 1e3, "rad/s", 0.0, "quantisation step (0: none)"));
  return k;
}

}  // namespace morpheus
