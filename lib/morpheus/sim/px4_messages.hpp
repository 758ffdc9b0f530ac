// The simulator's state and sensors as PX4's simulator messages, and HIL_ACTUATOR_CONTROLS as
// actuator commands (docs/px4.md; README, "The PX4 link").
//
// Frames: our W is x north, y west, z up (NWU; docs/sensors.md) and B is x forward, y left, z up
// (FLU). PX4 wants NED and FRD. Both changes are the rotation P = diag(1, -1, -1) (pi about x):
//   p_NED = P p_W,  v_NED = P v_W,  w_FRD = P w_B,  f_FRD = P f_B (and for each sensor frame S),
//   R_NED_FRD = P R_WB P, so q_NED_FRD = (qw, qx, -qy, -qz) of q_WB.
// Position as geodetic coordinates about a home point (lat0, lon0 in degrees, alt0 m above mean sea
// level at z_W = 0), on a sphere of radius kEarthRadius (PX4's CONSTANTS_RADIUS_OF_EARTH), locally
// equirectangular:  lat = lat0 + n / R,  lon = lon0 + e / (R cos lat0),  alt = alt0 + u  (rad, m).
// Integer fields are rounded to nearest (degE7, mm, cm/s, cdeg, mG) and saturated to their type.
// Nothing here allocates.
#pragma once

#include <array>
#include <cstdint>

#include "morpheus/link/mavlink.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/model/vehicle.hpp"
#include "morpheus/sensors/sensors.hpp"

namespace morpheus {

constexpr double kEarthRadius = 6371000.0;  // m
constexpr double kStandardGravity = 9.80665;  // m/s^2 (mG)

struct GeodeticHome {
  double lat_deg = 47.397742;  // PX4 SITL's default home (Zurich)
  double lon_deg = 8.545594;
  double alt_m = 488.0;        // m above mean sea level at z_W = 0
};

// Geodetic coordinates of a world point, and back (equirectangular about home; above).
void worldToGeodetic(const GeodeticHome& home, const Eigen::Vector3d& p_W, std::int32_t& lat_e7, std::int32_t& lon_e7,
                     std::int32_t& alt_mm);
Eigen::Vector3d geodeticToWorld(const GeodeticHome& home, std::int32_t lat_e7, std::int32_t lon_e7, std::int32_t alt_mm);

// Ground truth at time t (us): attitude, body rates, position, velocity, airspeed |v_W - wind_W|,
// specific force (mG, FRD) f_B (zero when not known).
mavlink::HilStateQuaternion stateMessage(const StateVector& x, std::uint64_t t_us, const GeodeticHome& home,
                                         const Eigen::Vector3d& wind_W, const Eigen::Vector3d& f_B);
// The inverse for a test autopilot: p_W, v_W, q_WB, w_B into x (the other entries untouched).
void stateFromMessage(const mavlink::HilStateQuaternion& m, const GeodeticHome& home, StateVector& x);

// HIL_SENSOR from the latest IMU, magnetometer and barometer samples; fields_updated has the bits
// of those in `fresh` (SensorSuite::fresh()). Pressure hPa, pressure altitude m (ISA inverse),
// temperature degC (ISA at that altitude), diff_pressure 0; magnetic field gauss.
mavlink::HilSensor sensorMessage(const SensorSuite& sensors, unsigned fresh, std::uint64_t t_us);
// HIL_GPS from the latest GNSS sample (fix 3 with 10 satellites, 0 without a fix).
mavlink::HilGps gpsMessage(const SensorSuite& sensors, std::uint64_t t_us, const GeodeticHome& home);
// HIL_SENSOR_UPDATED_FLAGS bits.
constexpr std::uint32_t kAccelBits = 0x7, kGyroBits = 0x38, kMagBits = 0x1C0, kBaroBits = 0x200 | 0x800 | 0x1000;

// Which actuator an output index drives: value = offset + scale * u with u clamped to [u_min, u_max].
enum class OutputTarget { kNone, kRotorPair, kAlpha, kBeta };
struct OutputMap {
  OutputTarget target = OutputTarget::kNone;
  int arm = 0;  // 0..3
  double u_min = -1.0, u_max = 1.0;
  double offset = 0.0, scale = 0.0;  // rad/s or rad
  double value_min = 0.0, value_max = 0.0;  // the actuator's range (the value is clamped into it: rounding)
};
struct Px4Mapping {
  std::array<OutputMap, 16> outputs;
};
// The vehicle's mapping (vehicle file `px4.outputs`, model/vehicle.hpp): a rotor pair's u in [0, 1]
// over [min, max], a servo's u in [-1, 1] over [min, max]. MorphEUS's default: outputs 0..3 the
// rotor pairs of arms 1..4 over [speed_min, speed_max], 4..7 alpha and 8..11 beta of arms 1..4
// over the servo's range, 12..15 unused.
Px4Mapping px4Mapping(const VehicleParams& v);
// The command of the controls: each driven actuator from its output, the others (and any output
// not finite) from `hold`. `clamped`, `invalid`: outputs clamped to their range, not finite.
ActuatorCommand commandFromControls(const Px4Mapping& map, const std::array<float, 16>& u, const ActuatorCommand& hold,
                                    int& clamped, int& invalid);
// The controls of a command (a test autopilot's inverse; float32-rounded as sent).
std::array<float, 16> controlsFromCommand(const Px4Mapping& map, const ActuatorCommand& cmd);

}  // namespace morpheus
