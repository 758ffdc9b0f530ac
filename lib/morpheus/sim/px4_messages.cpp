// State, sensors and actuator controls in PX4's units and frames (sim/px4_messages.hpp).
#include "morpheus/sim/px4_messages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace morpheus {

namespace mv = mavlink;

namespace {

constexpr double kDeg = M_PI / 180.0;

// P = diag(1, -1, -1): NWU <-> NED, FLU <-> FRD.
Eigen::Vector3d flip(const Eigen::Vector3d& v) { return {v.x(), -v.y(), -v.z()}; }

template <class I>
I saturate(double v) {
  if (!std::isfinite(v)) return 0;
  const double r = std::nearbyint(v);
  if (r <= static_cast<double>(std::numeric_limits<I>::min())) return std::numeric_limits<I>::min();
  if (r >= static_cast<double>(std::numeric_limits<I>::max())) return std::numeric_limits<I>::max();
  return static_cast<I>(r);
}

// ISA troposphere inverse of isaPressure (sensors/sensors.hpp): h = T0 / L (1 - (p / p0)^(R L / (g0 M))).
double isaAltitude(double p) {
  constexpr double p0 = 101325.0, T0 = 288.15, L = 0.0065, g0 = 9.80665, M = 0.0289644, R = 8.3144598;
  return T0 / L * (1.0 - std::pow(p / p0, R * L / (g0 * M)));
}

float f32(double v) { return static_cast<float>(v); }

}  // namespace

void worldToGeodetic(const GeodeticHome& home, const Eigen::Vector3d& p_W, std::int32_t& lat_e7, std::int32_t& lon_e7,
                     std::int32_t& alt_mm) {
  const double north = p_W.x(), east = -p_W.y(), up = p_W.z();
  const double lat = home.lat_deg + north / kEarthRadius / kDeg;
  const double lon = home.lon_deg + east / (kEarthRadius * std::cos(home.lat_deg * kDeg)) / kDeg;
  lat_e7 = saturate<std::int32_t>(lat * 1e7);
  lon_e7 = saturate<std::int32_t>(lon * 1e7);
  alt_mm = saturate<std::int32_t>((home.alt_m + up) * 1000.0);
}

Eigen::Vector3d geodeticToWorld(const GeodeticHome& home, std::int32_t lat_e7, std::int32_t lon_e7, std::int32_t alt_mm) {
  const double north = (lat_e7 * 1e-7 - home.lat_deg) * kDeg * kEarthRadius;
  const double east = (lon_e7 * 1e-7 - home.lon_deg) * kDeg * kEarthRadius * std::cos(home.lat_deg * kDeg);
  return {north, -east, alt_mm * 1e-3 - home.alt_m};
}

mv::HilStateQuaternion stateMessage(const StateVector& x, std::uint64_t t_us, const GeodeticHome& home,
                                    const Eigen::Vector3d& wind_W, const Eigen::Vector3d& f_B) {
  mv::HilStateQuaternion m;
  m.time_usec = t_us;
  m.attitude_quaternion = {f32(x[idx::kQ]), f32(x[idx::kQ + 1]), f32(-x[idx::kQ + 2]), f32(-x[idx::kQ + 3])};
  const Eigen::Vector3d w = flip(x.segment<3>(idx::kW));
  m.rollspeed = f32(w.x());
  m.pitchspeed = f32(w.y());
  m.yawspeed = f32(w.z());
  worldToGeodetic(home, x.segment<3>(idx::kP), m.lat, m.lon, m.alt);
  const Eigen::Vector3d v = flip(x.segment<3>(idx::kV)) * 100.0;
  m.vx = saturate<std::int16_t>(v.x());
  m.vy = saturate<std::int16_t>(v.y());
  m.vz = saturate<std::int16_t>(v.z());
  const double air = (x.segment<3>(idx::kV) - wind_W).norm() * 100.0;
  m.ind_airspeed = m.true_airspeed = saturate<std::uint16_t>(air);
  const Eigen::Vector3d a = flip(f_B) / kStandardGravity * 1000.0;
  m.xacc = saturate<std::int16_t>(a.x());
  m.yacc = saturate<std::int16_t>(a.y());
  m.zacc = saturate<std::int16_t>(a.z());
  return m;
}

void stateFromMessage(const mv::HilStateQuaternion& m, const GeodeticHome& home, StateVector& x) {
  x.segment<3>(idx::kP) = geodeticToWorld(home, m.lat, m.lon, m.alt);
  x.segment<3>(idx::kV) = flip(Eigen::Vector3d(m.vx, m.vy, m.vz) * 0.01);
  const auto& q = m.attitude_quaternion;
  Eigen::Vector4d qw(q[0], q[1], -double(q[2]), -double(q[3]));
  x.segment<4>(idx::kQ) = qw / qw.norm();
  x.segment<3>(idx::kW) = flip(Eigen::Vector3d(m.rollspeed, m.pitchspeed, m.yawspeed));
}

mv::HilSensor sensorMessage(const SensorSuite& s, unsigned fresh, std::uint64_t t_us) {
  mv::HilSensor m;
  m.time_usec = t_us;
  auto bit = [fresh](SensorKind k) { return (fresh >> static_cast<unsigned>(k)) & 1u; };
  if (s.config().imu.present && std::isfinite(s.imu().t)) {
    const Eigen::Vector3d a = flip(s.imu().accel_S), g = flip(s.imu().gyro_S);
    m.xacc = f32(a.x()), m.yacc = f32(a.y()), m.zacc = f32(a.z());
    m.xgyro = f32(g.x()), m.ygyro = f32(g.y()), m.zgyro = f32(g.z());
    if (bit(SensorKind::kImu)) m.fields_updated |= kAccelBits | kGyroBits;
  }
  if (s.config().magnetometer.present && std::isfinite(s.magnetometer().t)) {
    const Eigen::Vector3d b = flip(s.magnetometer().field_S) * 1e4;  // T -> gauss
    m.xmag = f32(b.x()), m.ymag = f32(b.y()), m.zmag = f32(b.z());
    if (bit(SensorKind::kMagnetometer)) m.fields_updated |= kMagBits;
  }
  if (s.config().barometer.present && std::isfinite(s.barometer().t)) {
    const double p = s.barometer().pressure, h = isaAltitude(p);
    m.abs_pressure = f32(p * 0.01);
    m.pressure_alt = f32(h);
    m.temperature = f32(15.0 - 0.0065 * h);
    if (bit(SensorKind::kBarometer)) m.fields_updated |= kBaroBits;
  }
  return m;
}

mv::HilGps gpsMessage(const SensorSuite& s, std::uint64_t t_us, const GeodeticHome& home) {
  mv::HilGps m;
  m.time_usec = t_us;
  const GnssSample& g = s.gnss();
  if (!g.valid) {
    m.fix_type = 0;
    m.satellites_visible = 0;
    return m;
  }
  m.fix_type = 3;
  m.satellites_visible = 10;
  worldToGeodetic(home, g.p_W, m.lat, m.lon, m.alt);
  const GnssConfig& c = s.config().gnss;
  m.eph = saturate<std::uint16_t>(std::max(std::hypot(c.position_sigma.x(), c.position_sigma.y()), 0.01) * 100.0);
  m.epv = saturate<std::uint16_t>(std::max(c.position_sigma.z(), 0.01) * 100.0);
  const Eigen::Vector3d v = flip(g.v_W) * 100.0;
  m.vn = saturate<std::int16_t>(v.x());
  m.ve = saturate<std::int16_t>(v.y());
  m.vd = saturate<std::int16_t>(v.z());
  const double ground = std::hypot(v.x(), v.y());
  m.vel = saturate<std::uint16_t>(ground);
  double cog = std::atan2(v.y(), v.x()) / kDeg;
  if (cog < 0) cog += 360.0;
  m.cog = ground > 0 ? static_cast<std::uint16_t>(saturate<std::uint16_t>(cog * 100.0) % 36000) : 0xFFFF;
  return m;
}

Px4Mapping px4Mapping(const VehicleParams& v) {
  Px4Mapping map;
  const std::array<Px4OutputSpec, 16> specs = px4Outputs(v);
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const Px4OutputSpec& o = specs[k];
    OutputMap& m = map.outputs[k];
    m.arm = o.arm;
    if (o.actuator == Px4Actuator::kRotorPair) {
      m = {OutputTarget::kRotorPair, o.arm, 0.0, 1.0, o.min, o.max - o.min, v.rotor.speed_min, v.rotor.speed_max};
    } else if (o.actuator == Px4Actuator::kAlpha) {
      m = {OutputTarget::kAlpha, o.arm, -1.0, 1.0, 0.5 * (o.min + o.max), 0.5 * (o.max - o.min), v.servo.alpha_min, v.servo.alpha_max};
    } else if (o.actuator == Px4Actuator::kBeta) {
      m = {OutputTarget::kBeta, o.arm, -1.0, 1.0, 0.5 * (o.min + o.max), 0.5 * (o.max - o.min), v.servo.beta_min, v.servo.beta_max};
    }
  }
  return map;
}

ActuatorCommand commandFromControls(const Px4Mapping& map, const std::array<float, 16>& u, const ActuatorCommand& hold,
                                    int& clamped, int& invalid) {
  ActuatorCommand cmd = hold;
  for (std::size_t k = 0; k < map.outputs.size(); ++k) {
    const OutputMap& o = map.outputs[k];
    if (o.target == OutputTarget::kNone) continue;
    double uk = u[k];
    if (!std::isfinite(uk)) {
      ++invalid;
      continue;
    }
    if (uk < o.u_min || uk > o.u_max) ++clamped;
    uk = std::clamp(uk, o.u_min, o.u_max);
    const double value = std::clamp(o.offset + o.scale * uk, o.value_min, o.value_max);
    if (o.target == OutputTarget::kRotorPair) {
      cmd.omega[2 * o.arm] = cmd.omega[2 * o.arm + 1] = value;
    } else if (o.target == OutputTarget::kAlpha) {
      cmd.alpha[o.arm] = value;
    } else {
      cmd.beta[o.arm] = value;
    }
  }
  return cmd;
}

std::array<float, 16> controlsFromCommand(const Px4Mapping& map, const ActuatorCommand& cmd) {
  std::array<float, 16> u{};
  for (std::size_t k = 0; k < map.outputs.size(); ++k) {
    const OutputMap& o = map.outputs[k];
    if (o.target == OutputTarget::kNone || o.scale == 0.0) continue;
    const double value = o.target == OutputTarget::kRotorPair ? cmd.omega[2 * o.arm]
                         : o.target == OutputTarget::kAlpha   ? cmd.alpha[o.arm]
                                                              : cmd.beta[o.arm];
    u[k] = f32(std::clamp((value - o.offset) / o.scale, o.u_min, o.u_max));
  }
  return u;
}

}  // namespace morpheus
