// The PX4 link (lib/morpheus/link, sim/px4_link.hpp, `morpheus-sim px4`; docs/px4.md): the parser
// on damaged streams, the frame and unit conversions, the closed loop through the socket against
// the same autopilot in process (bit for bit) and against the built-in controller (a bound derived
// from the messages' resolution), lockstep timeout, disconnect, real time, the command line.
// The byte-for-byte equality with node-mavlink is tests/link/test_codec.mjs (MavlinkCodecNode).
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstring>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "cli_util.hpp"
#include "link/px4_peer.hpp"
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/link/mavlink.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/px4_link.hpp"
#include "morpheus/sim/px4_messages.hpp"
#include "morpheus/sim/run.hpp"

namespace {

namespace mv = morpheus::mavlink;
using morpheus::test::TempDir;
using morpheus::test::readFile;

const std::string kSource = MORPHEUS_SOURCE_DIR;

std::vector<std::uint8_t> frameOf(const mv::HilActuatorControls& m, std::uint8_t seq = 0) {
  std::vector<std::uint8_t> b(mv::kMaxFrame);
  b.resize(mv::encode(m, mv::Header{seq, 1, 1, 0, 0, 0}, b.data()));
  return b;
}

// ---- the parser ----

TEST(MavlinkParser, FramesSplitAnywhereAreReassembled) {
  mv::HilActuatorControls a;
  a.time_usec = 123456789;
  for (int i = 0; i < 16; ++i) a.controls[i] = 0.1f * float(i);
  a.mode = 128;
  std::vector<std::uint8_t> stream;
  for (int k = 0; k < 3; ++k) {
    const auto f = frameOf(a, std::uint8_t(k));
    stream.insert(stream.end(), f.begin(), f.end());
  }
  mv::Parser p;
  mv::Frame f;
  int got = 0;
  for (std::uint8_t byte : stream) {  // one byte at a time
    ASSERT_EQ(p.push(&byte, 1), 1u);
    while (p.next(f)) {
      mv::HilActuatorControls b;
      ASSERT_TRUE(f.as(b));
      EXPECT_EQ(f.header.seq, got);
      EXPECT_EQ(b.time_usec, a.time_usec);
      EXPECT_EQ(std::memcmp(b.controls.data(), a.controls.data(), sizeof a.controls), 0);
      ++got;
    }
  }
  EXPECT_EQ(got, 3);
  EXPECT_EQ(p.stats().skipped(), 0);
  EXPECT_EQ(p.stats().garbage_bytes, 0);
}

TEST(MavlinkParser, DamagedUnknownSignedAndMavlink1FramesAreCountedAndSkipped) {
  mv::HilActuatorControls a;
  a.controls[0] = 0.5f;
  const auto good = frameOf(a);
  std::vector<std::uint8_t> s = {'x', 'y'};  // garbage
  auto bad = good;
  bad[12] ^= 0x40;  // a payload bit: the CRC no longer holds
  s.insert(s.end(), bad.begin(), bad.end());
  const std::vector<std::uint8_t> unknown = {0xFD, 1, 0, 0, 0, 1, 1, 0x2A, 0, 0, 9, 0x11, 0x22};
  s.insert(s.end(), unknown.begin(), unknown.end());
  auto signed_frame = good;  // flag 0x01 with a 13-byte signature; its CRC recomputed so that only the flag is wrong for us
  signed_frame[2] = 0x01;
  std::uint16_t crc = mv::crcAccumulate(signed_frame.data() + 1, signed_frame.size() - 3);
  crc = mv::crcAccumulate(&mv::hilActuatorControlsDef().crc_extra, 1, crc);
  signed_frame[signed_frame.size() - 2] = std::uint8_t(crc & 0xFF);
  signed_frame[signed_frame.size() - 1] = std::uint8_t(crc >> 8);
  signed_frame.insert(signed_frame.end(), 13, 0x33);
  s.insert(s.end(), signed_frame.begin(), signed_frame.end());
  const std::vector<std::uint8_t> flags = {0xFD, 1, 0x80, 0};  // an incompat flag we do not know
  s.insert(s.end(), flags.begin(), flags.end());
  s.insert(s.end(), good.begin(), good.end());
  mv::Parser p;
  ASSERT_EQ(p.push(s.data(), s.size()), s.size());
  mv::Frame f;
  int got = 0;
  while (p.next(f)) ++got;
  EXPECT_EQ(got, 1);  // only the last, intact frame
  EXPECT_EQ(p.stats().bad_crc, 1);
  EXPECT_EQ(p.stats().unknown_id, 1);
  EXPECT_EQ(p.stats().signed_frames, 1);
  EXPECT_EQ(p.stats().bad_flags, 1);
}

TEST(MavlinkParser, TrimmedPayloadsAreZeroExtended) {
  mv::HilActuatorControls a;  // all controls zero: the payload ends after flags' low bytes
  a.time_usec = 5;
  a.flags = 1;
  const auto f = frameOf(a);
  EXPECT_EQ(f[1], 9);  // time_usec (8 bytes) and the first byte of flags; the rest was zeros
  mv::Parser p;
  p.push(f.data(), f.size());
  mv::Frame fr;
  ASSERT_TRUE(p.next(fr));
  mv::HilActuatorControls b;
  b.controls.fill(7.0f);
  b.mode = 9;
  ASSERT_TRUE(fr.as(b));
  EXPECT_EQ(b.time_usec, 5u);
  EXPECT_EQ(b.flags, 1u);
  EXPECT_EQ(b.mode, 0);
  for (float c : b.controls) EXPECT_EQ(c, 0.0f);
}

// ---- frames and units ----

// A yaw of psi about z up (NWU) is a yaw of -psi about z down (NED); roll and pitch likewise
// change sign for pitch and yaw only (P = diag(1, -1, -1) conjugation).
TEST(Px4Frames, AttitudeIsFrdToNed) {
  const double roll = 0.3, pitch = -0.2, yaw = 1.1;
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  morpheus::StateVector x = morpheus::StateVector::Zero();
  x.segment<4>(morpheus::idx::kQ) << q.w(), q.x(), q.y(), q.z();
  const mv::HilStateQuaternion m = morpheus::stateMessage(x, 0, {}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const auto& a = m.attitude_quaternion;
  const Eigen::Matrix3d R = Eigen::Quaterniond(a[0], a[1], a[2], a[3]).toRotationMatrix();  // R_NED_FRD
  // PX4's ZYX Euler angles of R_NED_FRD.
  EXPECT_NEAR(std::atan2(R(2, 1), R(2, 2)), roll, 1e-6);
  EXPECT_NEAR(-std::asin(R(2, 0)), -pitch, 1e-6);
  EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), -yaw, 1e-6);
  // The body's forward axis in NED: north/east/down of the FLU forward axis in NWU.
  const Eigen::Vector3d fwd_W = q * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d fwd_NED = R * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(fwd_NED.x(), fwd_W.x(), 1e-6);
  EXPECT_NEAR(fwd_NED.y(), -fwd_W.y(), 1e-6);
  EXPECT_NEAR(fwd_NED.z(), -fwd_W.z(), 1e-6);
}

// Position and velocity: north = x_W, east = -y_W, down = -z_W; degE7 about home on the sphere
// of radius 6371 km, back to W within half a unit of each field (0.56 cm north, 0.56 cos(lat0)
// cm east, 0.5 mm up, 0.5 cm/s).
TEST(Px4Frames, PositionAndVelocityRoundTripWithinTheirResolution) {
  const morpheus::GeodeticHome home;
  morpheus::StateVector x = morpheus::StateVector::Zero();
  x[morpheus::idx::kQ] = 1.0;
  const double step = 1e-7 * M_PI / 180.0 * morpheus::kEarthRadius;  // m per 1e-7 degree of latitude
  for (int i = 0; i < 200; ++i) {
    x.segment<3>(morpheus::idx::kP) << 37.1 * std::sin(i), -12.3 * std::cos(3.0 * i), 0.01 * i;
    x.segment<3>(morpheus::idx::kV) << 1.234 * std::sin(2.0 * i), -0.77, 0.4 * std::cos(i);
    const mv::HilStateQuaternion m = morpheus::stateMessage(x, 0, home, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    morpheus::StateVector y = x;
    morpheus::stateFromMessage(m, home, y);
    const Eigen::Vector3d dp = y.segment<3>(morpheus::idx::kP) - x.segment<3>(morpheus::idx::kP);
    EXPECT_LE(std::abs(dp.x()), 0.5 * step + 1e-9);
    EXPECT_LE(std::abs(dp.y()), 0.5 * step * std::cos(home.lat_deg * M_PI / 180.0) + 1e-9);
    EXPECT_LE(std::abs(dp.z()), 0.0005 + 1e-9);
    EXPECT_LE((y.segment<3>(morpheus::idx::kV) - x.segment<3>(morpheus::idx::kV)).cwiseAbs().maxCoeff(), 0.005 + 1e-12);
    EXPECT_EQ(m.vx, std::lround(x[morpheus::idx::kV] * 100.0));     // north
    EXPECT_EQ(m.vy, std::lround(-x[morpheus::idx::kV + 1] * 100.0));  // east = -y_W
    EXPECT_EQ(m.vz, std::lround(-x[morpheus::idx::kV + 2] * 100.0));  // down = -z_W
  }
}

// At rest, level, facing north: the accelerometer reads -g on z (FRD), the magnetometer the field
// north and down in gauss, the barometer the ISA pressure at the home altitude.
TEST(Px4Frames, SensorsAtRestReadAsPx4Expects) {
  morpheus::SensorsConfig c;
  c.imu.present = c.magnetometer.present = c.barometer.present = true;
  c.imu.rate = c.magnetometer.rate = c.barometer.rate = 100;
  c.imu.period_ticks = c.magnetometer.period_ticks = c.barometer.period_ticks = 1;
  c.barometer.reference_altitude = 488.0;
  const Eigen::Vector3d g(0, 0, -9.81);
  morpheus::SensorSuite suite(c, g, 100.0);
  morpheus::StateVector x = morpheus::StateVector::Zero();
  x[morpheus::idx::kQ] = 1.0;
  morpheus::SensorInput in;
  in.x = &x;
  in.a_W.setZero();
  const unsigned fresh = suite.update(in);
  const mv::HilSensor m = morpheus::sensorMessage(suite, fresh, 0);
  EXPECT_NEAR(m.zacc, -9.81, 1e-5);
  EXPECT_NEAR(m.xacc, 0.0, 1e-6);
  EXPECT_NEAR(m.xmag, 0.2, 1e-6);   // 2e-5 T north
  EXPECT_NEAR(m.zmag, 0.45, 1e-6);  // 4.5e-5 T down
  EXPECT_NEAR(m.abs_pressure, morpheus::isaPressure(488.0) / 100.0, 1e-3);
  EXPECT_NEAR(m.pressure_alt, 488.0, 1e-2);
  EXPECT_EQ(m.fields_updated, morpheus::kAccelBits | morpheus::kGyroBits | morpheus::kMagBits | morpheus::kBaroBits);
}

// The default mapping's round trip: a command through float32 controls comes back within the
// float32 rounding of each output (half an ulp of u, times the output's scale).
TEST(Px4Mapping, DefaultMappingRoundTripsWithinFloat32) {
  const morpheus::Scenario s = morpheus::loadScenario(kSource + "/scenarios/hover.yaml");
  const morpheus::Px4Mapping map = morpheus::px4Mapping(s.vehicle);
  morpheus::ActuatorCommand cmd;
  for (int i = 0; i < 4; ++i) {
    cmd.alpha[i] = 0.3 * (i - 1.5);
    cmd.beta[i] = -0.2 * i;
    cmd.omega[2 * i] = cmd.omega[2 * i + 1] = s.vehicle.rotor.speed_min + 0.1 * (i + 1) * (s.vehicle.rotor.speed_max - s.vehicle.rotor.speed_min);
  }
  const std::array<float, 16> u = morpheus::controlsFromCommand(map, cmd);
  int clamped = 0, invalid = 0;
  const morpheus::ActuatorCommand back = morpheus::commandFromControls(map, u, morpheus::ActuatorCommand{}, clamped, invalid);
  const double eps = std::ldexp(1.0, -24);  // half an ulp of a float in [0.5, 1), relative
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(back.alpha[i], cmd.alpha[i], map.outputs[4 + i].scale * eps * 2);
    EXPECT_NEAR(back.beta[i], cmd.beta[i], map.outputs[8 + i].scale * eps * 2);
    EXPECT_NEAR(back.omega[2 * i], cmd.omega[2 * i], map.outputs[i].scale * eps * 2);
    EXPECT_EQ(back.omega[2 * i], back.omega[2 * i + 1]);
  }
  EXPECT_EQ(clamped, 0);
  std::array<float, 16> wild = u;
  wild[0] = 2.0f;
  wild[4] = std::nanf("");
  const morpheus::ActuatorCommand held = morpheus::commandFromControls(map, wild, back, clamped, invalid);
  EXPECT_EQ(clamped, 1);
  EXPECT_EQ(invalid, 1);
  EXPECT_EQ(held.omega[0], s.vehicle.rotor.speed_max);
  EXPECT_EQ(held.alpha[0], back.alpha[0]);  // not finite: held
}

// The vehicle file's px4.outputs: a custom order and ranges, read; mistakes named at their key.
TEST(Px4Mapping, VehicleFileOutputsAreReadAndChecked) {
  const TempDir tmp("px4_map");
  auto scenario = [&](const std::string& outputs) {
    const auto path = tmp.path() / "s.yaml";
    std::ofstream(path) << "name: m\nduration: 0.01\nvehicle:\n  file: " << kSource
                        << "/scenarios/vehicles/morpheus.yaml\n  px4:\n    outputs: " << outputs
                        << "\ncontroller: {type: geometric, rate: 1000}\n"
                           "trajectory: {type: setpoints, points: [{t: 0, position: [0, 0, 1]}]}\n";
    return path.string();
  };
  const morpheus::Scenario s = morpheus::loadScenario(
      scenario("[{actuator: none}, {actuator: alpha, arm: 2, min: 1.0, max: -1.0}, {actuator: rotor_pair, arm: 4, max: 500}]"));
  const morpheus::Px4Mapping map = morpheus::px4Mapping(s.vehicle);
  EXPECT_EQ(map.outputs[0].target, morpheus::OutputTarget::kNone);
  EXPECT_EQ(map.outputs[3].target, morpheus::OutputTarget::kNone);  // beyond the list
  std::array<float, 16> u{};
  u[1] = 1.0f;  // alpha of arm 2 at its `max` end: -1 rad (reversed)
  u[2] = 1.0f;  // rotor pair 4 at 500 rad/s
  int clamped = 0, invalid = 0;
  const morpheus::ActuatorCommand c = morpheus::commandFromControls(map, u, morpheus::ActuatorCommand{}, clamped, invalid);
  EXPECT_DOUBLE_EQ(c.alpha[1], -1.0);
  EXPECT_DOUBLE_EQ(c.omega[6], 500.0);
  EXPECT_DOUBLE_EQ(c.omega[7], 500.0);
  EXPECT_DOUBLE_EQ(c.alpha[0], 0.0);
  const std::pair<std::string, std::string> bad[] = {
      {"[{actuator: flaps, arm: 1}]", "outputs[0].actuator"},
      {"[{actuator: beta, arm: 5}]", "outputs[0].arm"},
      {"[{actuator: beta, arm: 1, max: 2.0}]", "outputs[0].max"},
      {"[{actuator: alpha}]", "outputs[0]"},
      {"[]", "outputs"}};
  for (const auto& [outputs, where] : bad) {
    try {
      morpheus::loadScenario(scenario(outputs));
      ADD_FAILURE() << outputs << " was accepted";
    } catch (const morpheus::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("s.yaml:"), std::string::npos) << e.what();
    }
  }
}

// ---- the closed loop ----

morpheus::Scenario testScenario(double duration, const std::vector<std::string>& extra = {}) {
  std::vector<std::string> sets = {"duration=" + std::to_string(duration), "actuators.ideal=true"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  morpheus::Scenario s = morpheus::loadScenario(kSource + "/scenarios/hover.yaml", sets);
  s.expect.clear();
  return s;
}

// The same autopilot in process: each tick the state message the link would send, the peer's
// controls, the command the link would make of them.
std::vector<double> inProcessRows(const morpheus::Scenario& s) {
  std::vector<double> rows;
  morpheus::RunOptions opt;
  opt.rows = &rows;
  morpheus::Run run(s, opt);
  px4_peer::PeerController peer(s);
  morpheus::ActuatorCommand cmd = run.simulation().command();
  const morpheus::Px4Mapping map = morpheus::px4Mapping(s.vehicle);
  while (!run.done()) {
    const morpheus::Simulation& sim = run.simulation();
    const auto t_us = static_cast<std::uint64_t>(std::llround(sim.time() * 1e6));
    const mv::HilStateQuaternion m = morpheus::stateMessage(sim.state(), t_us, {}, sim.wind(), Eigen::Vector3d::Zero());
    int clamped = 0, invalid = 0;
    cmd = morpheus::commandFromControls(map, peer.controls(m, sim.time()), cmd, clamped, invalid);
    run.step(cmd);
  }
  run.finish();
  return rows;
}

struct LinkRun {
  morpheus::Px4LinkResult result;
  px4_peer::PeerCounts peer;
  std::vector<double> rows;
  nlohmann::json summary;
};

LinkRun linkRun(const morpheus::Scenario& s, px4_peer::PeerScript script = {}, morpheus::Px4LinkOptions o = {},
                const std::string& out_dir = "") {
  LinkRun r;
  std::promise<int> port;
  o.port = 0;
  o.connect_timeout = 30;
  o.on_listening = [&](int p) { port.set_value(p); };
  morpheus::RunOptions opt;
  opt.rows = &r.rows;
  opt.out_dir = out_dir;
  std::thread server([&] { r.result = morpheus::runPx4Link(s, opt, o); });
  px4_peer::PeerClient client(s, script);
  r.peer = client.run(port.get_future().get());
  server.join();
  r.summary = nlohmann::json::parse(r.result.run.summary);
  return r;
}

void expectSameRows(const std::vector<double>& a, const std::vector<double>& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0) << "rows differ";
}

int column(const morpheus::Scenario& s, const std::string& name) {
  const auto cols = morpheus::csvColumns(s);
  return static_cast<int>(std::find(cols.begin(), cols.end(), name) - cols.begin());
}

// The link against the built-in controller: the autopilot sees p and v rounded to the messages'
// units (|dp| <= 0.56 cm north, 0.38 cm east, 0.05 cm up; |dv| <= 0.5 cm/s per axis). The
// position loop m e'' + K_v e' + K_p e = K_p dp + K_v dv (per axis) has the static gain 1 / K_p
// and, with K_p = 12, K_v = 8 and m = 3 kg (damping ratio zeta = K_v / (2 sqrt(K_p m)) = 0.67), an
// impulse response of L1 norm (1 + e^-x) / (1 - e^-x) = 1.13 times it, x = pi zeta / sqrt(1 - zeta^2):
// within a factor 2, so |p_link - p_builtin| <= 2 (dp + K_v / K_p dv).
void expectNearBuiltIn(const morpheus::Scenario& s, const std::vector<double>& link_rows) {
  std::vector<double> builtin;
  morpheus::RunOptions opt;
  opt.rows = &builtin;
  morpheus::runScenario(s, opt);
  ASSERT_EQ(builtin.size(), link_rows.size());
  ASSERT_NEAR(s.vehicle.mass, 3.0, 1e-12);  // the bound's damping ratio
  const double dp = 0.5 * 1e-7 * M_PI / 180.0 * morpheus::kEarthRadius, dv = 0.005;
  const double bound = 2.0 * (dp + s.gains.kv.x() / s.gains.kp.x() * dv);
  const std::size_t n = morpheus::csvColumns(s).size();
  const int px = column(s, "px");
  double worst = 0.0;
  for (std::size_t r = 0; r < builtin.size() / n; ++r) {
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(builtin[r * n + px + a] - link_rows[r * n + px + a]));
  }
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.0);  // the link's rounding is seen (the comparison compares something)
  std::printf("link vs built-in controller: max |dp| = %.5f m (bound %.5f m)\n", worst, bound);
}

// Hover (from 0.1 m off the setpoint) with garbage, bad-CRC, unknown and MAVLink 1 frames among the
// answers: the same rows as in process, bit for bit, and every injected frame counted.
TEST(Px4Link, HoverThroughTheLinkEqualsTheSameAutopilotInProcess) {
  const morpheus::Scenario s = testScenario(2.0, {"initial_state.position=[0.1,-0.05,0.95]"});
  px4_peer::PeerScript script;
  script.inject_junk = true;
  const LinkRun r = linkRun(s, script);
  EXPECT_EQ(r.result.exit_code, 0) << r.result.message;
  EXPECT_EQ(r.result.end, morpheus::LinkEnd::kCompleted);
  expectSameRows(inProcessRows(s), r.rows);
  const nlohmann::json& l = r.summary["link"];
  EXPECT_EQ(l["end"], "completed");
  EXPECT_EQ(l["sent"]["HIL_STATE_QUATERNION"], s.numTicks() + 1);
  EXPECT_EQ(l["received"]["HIL_ACTUATOR_CONTROLS"], s.numTicks() + 1);
  EXPECT_EQ(l["answers_off_time"], 0);
  EXPECT_EQ(l["skipped"]["bad_crc"], r.peer.junk_bad_crc);
  EXPECT_EQ(l["skipped"]["unknown_id"], r.peer.junk_unknown);
  EXPECT_EQ(l["skipped"]["mavlink1"], r.peer.junk_v1);
  EXPECT_EQ(l["skipped"]["garbage_bytes"], 27 * r.peer.junk_v1);  // 6 bytes + the 21 of the bad frame
  EXPECT_GT(r.peer.junk_v1, 10);
  EXPECT_EQ(r.peer.heartbeats, 3);  // t = 0, 1, 2 s
  expectNearBuiltIn(s, r.rows);
}

// A step: the setpoint 0.3 m away in x and y, 0.2 m up, yawed 0.5 rad at the start.
TEST(Px4Link, StepResponseThroughTheLinkEqualsInProcessAndTracksTheBuiltInController) {
  const morpheus::Scenario s = testScenario(3.0, {"initial_state.position=[-0.3,0.3,0.8]", "initial_state.rpy=[0,0,0.5]"});
  const LinkRun r = linkRun(s);
  EXPECT_EQ(r.result.exit_code, 0) << r.result.message;
  expectSameRows(inProcessRows(s), r.rows);
  expectNearBuiltIn(s, r.rows);
  const int ep = column(s, "ep");
  const std::size_t n = morpheus::csvColumns(s).size();
  EXPECT_GT(r.rows[ep], 0.4);                  // it started off
  EXPECT_LT(r.rows[r.rows.size() - n + ep], 0.02);  // and arrived
}

// The autopilot stops answering: the run ends after the timeout with the ticks flown so far.
TEST(Px4Link, LockstepTimeoutEndsTheRunWithOutputsFlushed) {
  const morpheus::Scenario s = testScenario(1.0);
  const TempDir tmp("px4_timeout");
  px4_peer::PeerScript script;
  script.answer_limit = 50;
  morpheus::Px4LinkOptions o;
  o.answer_timeout = 0.3;
  const LinkRun r = linkRun(s, script, o, tmp.path().string());
  EXPECT_EQ(r.result.end, morpheus::LinkEnd::kTimeout);
  EXPECT_EQ(r.result.exit_code, morpheus::kExitLinkFailed);
  const nlohmann::json summary = nlohmann::json::parse(readFile(tmp.path() / "summary.json"));
  EXPECT_EQ(summary["link"]["end"], "timeout");
  EXPECT_EQ(summary["status"], "interrupted");
  EXPECT_EQ(summary["partial"], true);
  EXPECT_DOUBLE_EQ(summary["simulated_time"].get<double>(), 0.05);  // ticks 0..49 flown
  EXPECT_GE(summary["link"]["max_wait"].get<double>(), 0.0);
  EXPECT_TRUE(morpheus::test::fs::exists(tmp.path() / "trajectory.csv"));
  EXPECT_EQ(summary["csv_rows"], 6);  // t = 0, 0.01, ..., 0.04 and the tick reached
}

TEST(Px4Link, DisconnectMidFlightEndsTheRunWithOutputsFlushed) {
  const morpheus::Scenario s = testScenario(1.0);
  const TempDir tmp("px4_disconnect");
  px4_peer::PeerScript script;
  script.disconnect_after = 30;
  const LinkRun r = linkRun(s, script, {}, tmp.path().string());
  EXPECT_EQ(r.result.end, morpheus::LinkEnd::kDisconnected);
  EXPECT_EQ(r.result.exit_code, morpheus::kExitLinkFailed);
  const nlohmann::json summary = nlohmann::json::parse(readFile(tmp.path() / "summary.json"));
  EXPECT_EQ(summary["link"]["end"], "disconnected");
  EXPECT_EQ(summary["partial"], true);
  EXPECT_DOUBLE_EQ(summary["simulated_time"].get<double>(), 0.03);
  EXPECT_EQ(summary["link"]["received"]["HIL_ACTUATOR_CONTROLS"], 30);
}

// Real time: the ticks are paced to the wall clock (the run takes at least its duration) and fly
// the newest answer received.
TEST(Px4Link, RealtimeRunsAtTheWallClock) {
  const morpheus::Scenario s = testScenario(0.3);
  morpheus::Px4LinkOptions o;
  o.realtime = true;
  const LinkRun r = linkRun(s, {}, o);
  EXPECT_EQ(r.result.end, morpheus::LinkEnd::kCompleted);
  EXPECT_GE(r.result.run.wall_time, 0.3);
  const nlohmann::json& l = r.summary["link"];
  EXPECT_EQ(l["mode"], "realtime");
  EXPECT_GT(l["received"]["HIL_ACTUATOR_CONTROLS"].get<long>(), 0);
  EXPECT_EQ(l["received"]["HIL_ACTUATOR_CONTROLS"].get<long>() + l["missing_answers"].get<long>() >= s.numTicks(), true);
}

// A stop signal while the link flies: the run ends as any run stopped by a signal (128 + N,
// outputs flushed), the link's end says so.
volatile std::sig_atomic_t g_stop = 0;
void stopAt20(long answers) {
  if (answers == 20) g_stop = SIGTERM;
}

TEST(Px4Link, StopSignalEndsTheRunAsAnyRun) {
  const morpheus::Scenario s = testScenario(1.0);
  morpheus::RunOptions opt;
  opt.stop_signal = &g_stop;
  std::promise<int> port;
  morpheus::Px4LinkOptions o;
  o.port = 0;
  o.on_listening = [&](int p) { port.set_value(p); };
  morpheus::Px4LinkResult r;
  std::thread server([&] { r = morpheus::runPx4Link(s, opt, o); });
  px4_peer::PeerScript script;
  script.on_answer = stopAt20;
  px4_peer::PeerClient client(s, script);
  client.run(port.get_future().get());
  server.join();
  EXPECT_EQ(r.exit_code, 128 + SIGTERM);
  EXPECT_EQ(r.end, morpheus::LinkEnd::kStopped);
  const nlohmann::json summary = nlohmann::json::parse(r.run.summary);
  EXPECT_EQ(summary["link"]["end"], "stopped");
  EXPECT_EQ(summary["stopped_by_signal"], SIGTERM);
  EXPECT_LE(summary["simulated_time"].get<double>(), 0.021);
}

// Sensors: HIL_SENSOR whenever the IMU sampled at the tick before, HIL_GPS for each GNSS sample.
TEST(Px4Link, SensorMessagesFollowTheSensorRates) {
  morpheus::Scenario s = testScenario(0.5);
  s.sensors.imu.present = s.sensors.gnss.present = true;
  s.sensors.imu.rate = 250;
  s.sensors.imu.period_ticks = 4;
  s.sensors.gnss.rate = 10;
  s.sensors.gnss.period_ticks = 100;
  const LinkRun r = linkRun(s);
  EXPECT_EQ(r.result.exit_code, 0) << r.result.message;
  EXPECT_EQ(r.summary["link"]["sent"]["HIL_SENSOR"], 125);  // samples at ticks 0, 4, ..., 496 (the one of tick 500 is never sent)
  EXPECT_EQ(r.summary["link"]["sent"]["HIL_GPS"], 5);
  EXPECT_EQ(r.peer.sensors, 125);
}

// ---- the command line ----

TEST(Px4Cli, FliesWithAnAutopilotAndReportsTheLinkInTheSummary) {
  const TempDir tmp("px4_cli");
  const morpheus::Scenario s = testScenario(0.5);
  std::future<morpheus::test::CliResult> cli = std::async(std::launch::async, [&] {
    return morpheus::test::runCommand(MORPHEUS_SIM_EXE, {"px4", kSource + "/scenarios/hover.yaml", "--port", "0", "--set",
                                                         "duration=0.5", "--set", "actuators.ideal=true", "--out",
                                                         (tmp.path() / "out").string()}, tmp);
  });
  int port = 0;
  const std::regex listening("listening on 127\\.0\\.0\\.1:([0-9]+)");
  for (int i = 0; i < 600 && port == 0; ++i) {
    std::smatch m;
    const std::string text = readFile(tmp.path() / "cli_output.txt");
    if (std::regex_search(text, m, listening)) port = std::stoi(m[1]);
    else std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GT(port, 0);
  px4_peer::PeerClient client(s);
  const px4_peer::PeerCounts c = client.run(port);
  const morpheus::test::CliResult r = cli.get();
  EXPECT_EQ(c.answers, 501);
  const nlohmann::json summary = nlohmann::json::parse(readFile(tmp.path() / "out" / "summary.json"));
  EXPECT_EQ(summary["link"]["received"]["HIL_ACTUATOR_CONTROLS"], 501);
  EXPECT_EQ(summary["link"]["port"], port);
  EXPECT_TRUE(morpheus::test::contains(r.output, "px4 link completed")) << r.output;
}

TEST(Px4Cli, NoAutopilotBadBindAndBadPortAreClearErrors) {
  const TempDir tmp("px4_cli_err");
  const std::string hover = kSource + "/scenarios/hover.yaml", out = (tmp.path() / "o").string();
  auto r = morpheus::test::runCommand(MORPHEUS_SIM_EXE, {"px4", hover, "--port", "0", "--connect-timeout", "0.2", "--out", out}, tmp);
  EXPECT_EQ(r.code, 5) << r.output;
  EXPECT_TRUE(morpheus::test::contains(r.output, "no autopilot connected")) << r.output;
  EXPECT_FALSE(morpheus::test::fs::exists(tmp.path() / "o" / "summary.json"));
  r = morpheus::test::runCommand(MORPHEUS_SIM_EXE, {"px4", hover, "--bind", "localhost", "--out", out}, tmp);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(morpheus::test::contains(r.output, "is not an IPv4 address")) << r.output;
  r = morpheus::test::runCommand(MORPHEUS_SIM_EXE, {"px4", hover, "--port", "70000", "--out", out}, tmp);
  EXPECT_EQ(r.code, 2) << r.output;
}

}  // namespace
