// The PX4 link: a scenario flown with the actuator commands of an autopilot over PX4's simulator
// MAVLink interface (README, "The PX4 link"; docs/px4.md).
//
// The simulator is a TCP server (default 127.0.0.1:4560; port 0: the system picks one, reported
// through on_listening), PX4 connects as the client. After the connection, at each control tick k
// (time t_k), before the tick's command is taken:
//   - HIL_STATE_QUATERNION, the state at t_k (ground_truth, the default),
//   - HIL_SENSOR when the IMU, magnetometer or barometer took a sample at tick k - 1 (a sample needs
//     the tick's command: the accelerometer reads the accelerations it causes, so the sample of
//     tick k - 1 is the newest before the command of tick k; time_usec is its time),
//   - HIL_GPS when the GNSS published one at tick k - 1,
//   - HEARTBEAT once per simulated second.
// Lockstep (default): when a tick sent HIL_STATE_QUATERNION or HIL_SENSOR, the simulator waits for
// one HIL_ACTUATOR_CONTROLS (at most answer_timeout of wall time) and flies tick k with it; other
// ticks hold the last command. Real time (realtime): ticks are paced to the wall clock and take the
// newest HIL_ACTUATOR_CONTROLS received, if any (missing answers are counted).
// The run ends at the scenario's duration, or earlier, with outputs flushed and marked partial:
// an answer timeout, the autopilot closing the connection, a stop signal.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

#include "morpheus/link/mavlink.hpp"
#include "morpheus/sim/px4_messages.hpp"
#include "morpheus/sim/run.hpp"

namespace morpheus {

// The socket could not be opened (address, port in use).
struct LinkError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Px4LinkOptions {
  std::string bind = "127.0.0.1";  // IPv4 address to listen on
  int port = 4560;                 // 0: any free port
  bool realtime = false;
  bool ground_truth = true;        // send HIL_STATE_QUATERNION
  double connect_timeout = 120.0;  // s (wall), waiting for the autopilot
  double answer_timeout = 10.0;    // s (wall), lockstep
  GeodeticHome home;
  std::uint8_t sysid = 1, compid = 1;  // of our messages
  std::function<void(int port)> on_listening;  // called once listening (the bound port)
  std::function<Px4Mapping(const Scenario&)> mapping;  // default: px4Mapping of the vehicle
};

struct Px4LinkStats {
  long sent_heartbeat = 0, sent_sensor = 0, sent_gps = 0, sent_state = 0;
  long received_actuator = 0, received_heartbeat = 0, received_other = 0;
  long answers_off_time = 0;  // HIL_ACTUATOR_CONTROLS whose time_usec is not the tick's
  long missing_answers = 0;   // real time: ticks that expected one and had none new
  long clamped_outputs = 0, invalid_outputs = 0;
  double max_wait = 0.0;      // s (wall), longest lockstep wait
  mavlink::ParserStats parser;
};

enum class LinkEnd { kCompleted, kNoConnection, kTimeout, kDisconnected, kStopped, kRunEnded };
// "completed", "no_connection", "timeout", "disconnected", "stopped" (a stop signal), "run_ended"
const char* linkEndName(LinkEnd end);

struct Px4LinkResult {
  RunResult run;        // the flight (summary.json with its "link" section)
  Px4LinkStats stats;
  LinkEnd end = LinkEnd::kCompleted;
  int port = 0;
  int exit_code = 0;    // the run's, or 5 when the link ended it (timeout, disconnect, no connection)
  std::string message;  // how the link ended, when it did
};

constexpr int kExitLinkFailed = 5;

// Listens, waits for the autopilot, flies the scenario. Throws LinkError when the socket cannot
// be opened, OutputError as runScenario.
Px4LinkResult runPx4Link(const Scenario& scenario, const RunOptions& options, const Px4LinkOptions& link);

}  // namespace morpheus
