// A test autopilot for the PX4 link (tests/test_px4_link.cpp, tests/link/px4_test_autopilot.cpp):
// our geometric controller and allocator, computed from HIL_STATE_QUATERNION as received (position
// from degE7 and mm, velocity from cm/s, attitude and rates float32), sending HIL_ACTUATOR_CONTROLS
// through the default MorphEUS mapping (float32, as sent). The servo angles and rotor speeds it
// puts in its state are those of the command it last sent (what ideal actuators hold).
//
// PeerController::controls() is all of the autopilot's computation; PeerClient is it over TCP.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "morpheus/control/allocation.hpp"
#include "morpheus/control/controller.hpp"
#include "morpheus/control/seam.hpp"
#include "morpheus/link/mavlink.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/px4_messages.hpp"
#include "morpheus/sim/simulation.hpp"

namespace px4_peer {

namespace mv = morpheus::mavlink;

class PeerController {
 public:
  explicit PeerController(const morpheus::Scenario& s)
      : s_(s), model_(s.vehicle, s.ideal_actuators, s.gravity_W), allocator_(model_, s.allocator),
        map_(morpheus::px4Mapping(s.vehicle)) {
    const morpheus::Simulation start(s);  // the actuators as a run starts them
    x_ = start.state();
    last_ = start.command();
  }

  // The controls for the state in m at time t (s).
  std::array<float, 16> controls(const mv::HilStateQuaternion& m, double t) {
    morpheus::stateFromMessage(m, home_, x_);
    const morpheus::DesiredState d = s_.trajectory.at(t);
    const morpheus::WrenchCommand w = morpheus::geometricControl(model_, s_.gains, x_, d);
    morpheus::Vector6 w6;
    w6 << w.f_B, w.tau_B;
    seam_ = morpheus::seamStep(seam_, alloc_.seam, x_, &last_, model_, allocator_.config());
    const Eigen::Vector3d rate_B = morpheus::rotationWB(x_).transpose() * (d.R_WD * d.w_D);
    alloc_ = allocator_.allocate(w6, x_, &last_, &seam_, &rate_B);
    const std::array<float, 16> u = morpheus::controlsFromCommand(map_, alloc_.cmd);
    int clamped = 0, invalid = 0;
    last_ = morpheus::commandFromControls(map_, u, last_, clamped, invalid);
    morpheus::setActuatorsToCommand(last_, x_);
    return u;
  }
  const morpheus::Px4Mapping& mapping() const { return map_; }
  const morpheus::ActuatorCommand& lastCommand() const { return last_; }

 private:
  const morpheus::Scenario& s_;
  morpheus::Model model_;
  morpheus::Allocator allocator_;
  morpheus::Px4Mapping map_;
  morpheus::GeodeticHome home_;
  morpheus::StateVector x_;
  morpheus::ActuatorCommand last_;
  morpheus::SeamState seam_;
  morpheus::AllocationResult alloc_;
};

// What the client does besides answering (the link's failure tests).
struct PeerScript {
  long answer_limit = -1;      // stop answering after this many answers (-1: never)
  long disconnect_after = -1;  // close the connection after this many answers (-1: never)
  bool inject_junk = false;    // before each 100th answer: garbage, a bad CRC, an unknown id, a MAVLink 1 frame
  void (*on_answer)(long answers) = nullptr;  // after each answer sent (the allocation test's window)
};

struct PeerCounts {
  long answers = 0, states = 0, sensors = 0, gps = 0, heartbeats = 0;
  long junk_garbage_bytes = 0, junk_bad_crc = 0, junk_unknown = 0, junk_v1 = 0;
};

class PeerClient {
 public:
  PeerClient(const morpheus::Scenario& s, PeerScript script = {}) : s_(s), ctl_(s), script_(script) {}

  // Connects to 127.0.0.1:port and answers until the server closes (or the script ends it).
  PeerCounts run(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return counts_;
    const int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    while (serve()) {
    }
    ::close(fd_);
    return counts_;
  }

 private:
  bool serve() {
    const ssize_t n = ::recv(fd_, parser_.space(), parser_.room(), 0);
    if (n <= 0) return false;
    parser_.commit(static_cast<std::size_t>(n));
    mv::Frame f;
    while (parser_.next(f)) {
      if (!onFrame(f)) return false;
    }
    return true;
  }

  bool onFrame(const mv::Frame& f) {
    mv::HilStateQuaternion q;
    if (f.def == &mv::hilSensorDef()) ++counts_.sensors;
    if (f.def == &mv::hilGpsDef()) ++counts_.gps;
    if (f.def == &mv::heartbeatDef()) ++counts_.heartbeats;
    if (!f.as(q)) return true;
    ++counts_.states;
    if (script_.answer_limit >= 0 && counts_.answers >= script_.answer_limit) return true;
    if (script_.disconnect_after >= 0 && counts_.answers >= script_.disconnect_after) return false;
    const double t = static_cast<double>(q.time_usec) * 1e-6;
    const long k = std::lround(t * s_.control_rate);  // the tick, and its time as the simulation has it
    mv::HilActuatorControls a;
    a.time_usec = q.time_usec;
    a.controls = ctl_.controls(q, static_cast<double>(k) / s_.control_rate);
    a.mode = 128 | 8;  // MAV_MODE_FLAG_SAFETY_ARMED | MAV_MODE_FLAG_GUIDED_ENABLED
    a.flags = 1;       // lockstep
    if (script_.inject_junk && counts_.answers % 100 == 0) sendJunk();
    sendMessage(a);
    ++counts_.answers;
    if (script_.on_answer) script_.on_answer(counts_.answers);
    return true;
  }

  template <class M>
  void sendMessage(const M& m) {
    std::uint8_t buf[mv::kMaxFrame];
    const std::size_t n = mv::encode(m, mv::Header{seq_++, 1, 1, 0, 0, 0}, buf);
    sendBytes(buf, n);
  }
  void sendBytes(const std::uint8_t* b, std::size_t n) {
    for (std::size_t at = 0; at < n;) {
      const ssize_t w = ::send(fd_, b + at, n - at, MSG_NOSIGNAL);
      if (w <= 0) return;
      at += static_cast<std::size_t>(w);
    }
  }
  // Garbage (6 bytes, no STX in it), a heartbeat with its CRC broken (21 bytes, none an STX: the
  // parser skips them all as garbage after counting the bad CRC), an unknown id (42 with a
  // payload), a MAVLink 1 heartbeat.
  void sendJunk() {
    const std::uint8_t garbage[] = {'j', 'u', 'n', 'k', 0x00, 0x11};
    sendBytes(garbage, sizeof garbage);
    counts_.junk_garbage_bytes += sizeof garbage;
    std::uint8_t buf[mv::kMaxFrame];
    mv::Heartbeat hb;
    hb.type = 2;
    const std::size_t n = mv::encode(hb, mv::Header{0x10, 1, 1, 0, 0, 0}, buf);
    buf[n - 2] = buf[n - 2] == 0x01 ? 0x02 : 0x01;  // the CRC's low byte wrong, neither byte an STX
    if (buf[n - 1] >= 0xFD) buf[n - 1] = 0x03;
    sendBytes(buf, n);
    ++counts_.junk_bad_crc;
    const std::uint8_t unknown[] = {0xFD, 2, 0, 0, 0, 1, 1, 42, 0, 0, 7, 7, 0x12, 0x34};
    sendBytes(unknown, sizeof unknown);
    ++counts_.junk_unknown;
    // MAVLink 1: FE len seq sys comp msgid payload crc (CRC over len..payload, then CRC_EXTRA).
    std::uint8_t v1[6 + 9 + 2] = {0xFE, 9, 0, 1, 1, 0};
    mv::packPayload(mv::heartbeatDef(), &hb, v1 + 6);
    std::uint16_t crc = mv::crcAccumulate(v1 + 1, 5 + 9);
    crc = mv::crcAccumulate(&mv::heartbeatDef().crc_extra, 1, crc);
    v1[15] = static_cast<std::uint8_t>(crc & 0xFF);
    v1[16] = static_cast<std::uint8_t>(crc >> 8);
    sendBytes(v1, sizeof v1);
    ++counts_.junk_v1;
  }

  const morpheus::Scenario& s_;
  PeerController ctl_;
  PeerScript script_;
  int fd_ = -1;
  std::uint8_t seq_ = 0;
  mv::Parser parser_;
  PeerCounts counts_;
};

}  // namespace px4_peer
