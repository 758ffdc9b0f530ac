// The PX4 link's server loop (sim/px4_link.hpp): a POSIX TCP socket, the messages of each tick, the
// lockstep wait. Per tick nothing allocates or formats: frames are encoded on the stack and the
// parser's buffer is fixed.
#include "morpheus/sim/px4_link.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace morpheus {

namespace mv = mavlink;

namespace {

using Clock = std::chrono::steady_clock;

struct Fd {
  int fd = -1;
  Fd() = default;
  explicit Fd(int f) : fd(f) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// Listening socket on bind:port (SO_REUSEADDR; one pending connection). Returns the port bound.
int listenOn(Fd& s, const std::string& bind, int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, bind.c_str(), &a.sin_addr) != 1) {
    throw LinkError("--bind '" + bind + "' is not an IPv4 address (expected the form 127.0.0.1)");
  }
  if (port < 0 || port > 65535) throw LinkError(fmt::format("--port {} is outside [0, 65535]", port));
  s.fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (s.fd < 0) throw LinkError(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(s.fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(s.fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(s.fd, 1) != 0) {
    throw LinkError(fmt::format("cannot listen on {}:{}: {}", bind, port, std::strerror(errno)));
  }
  socklen_t len = sizeof a;
  ::getsockname(s.fd, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

bool stopRequested(const RunOptions& o) { return o.stop_signal && *o.stop_signal != 0; }

// Waits for the autopilot's connection; -1 on timeout or stop request.
int acceptClient(int listen_fd, double timeout, const RunOptions& o) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout);
  while (Clock::now() < deadline && !stopRequested(o)) {
    pollfd p{listen_fd, POLLIN, 0};
    if (::poll(&p, 1, 100) > 0) {
      const int c = ::accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
      if (c >= 0) {
        const int one = 1;
        ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        return c;
      }
    }
  }
  return -1;
}

class Link {
 public:
  Link(Run& run, const Px4LinkOptions& o, const RunOptions& ro, int fd, Px4Mapping map)
      : run_(run), o_(o), ro_(ro), fd_(fd), map_(map), cmd_(run.simulation().command()) {
    const double rate = run.scenario().control_rate;
    heartbeat_every_ = std::max(1L, std::lround(rate));
  }
  LinkEnd fly();
  Px4LinkStats stats() const {
    Px4LinkStats s = stats_;
    s.parser = parser_.stats();
    return s;
  }

 private:
  bool send(const mv::MessageDef& def, const void* msg, long& counter);
  bool sendTick(std::uint64_t t_us, bool& expects_answer);
  bool receive(int timeout_ms);  // false: disconnected
  void take(const mv::Frame& f, std::uint64_t t_us);
  LinkEnd waitAnswer(std::uint64_t t_us);
  void pace(double t);
  Run& run_;
  const Px4LinkOptions& o_;
  const RunOptions& ro_;
  int fd_;
  Px4Mapping map_;
  ActuatorCommand cmd_;
  long heartbeat_every_;
  std::uint8_t seq_ = 0;
  mv::Parser parser_;
  mv::Frame frame_;
  long answers_ = 0;  // HIL_ACTUATOR_CONTROLS taken
  Px4LinkStats stats_;
  Clock::time_point wall0_ = Clock::now();
};

bool Link::send(const mv::MessageDef& def, const void* msg, long& counter) {
  std::uint8_t buf[mv::kMaxFrame];
  const std::size_t n = mv::encodeFrame(def, msg, mv::Header{seq_++, o_.sysid, o_.compid, 0, 0, def.id}, buf);
  for (std::size_t at = 0; at < n;) {
    const ssize_t w = ::send(fd_, buf + at, n - at, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    at += static_cast<std::size_t>(w);
  }
  ++counter;
  return true;
}

// The messages of the tick (header comment of px4_link.hpp).
bool Link::sendTick(std::uint64_t t_us, bool& expects_answer) {
  const Simulation& sim = run_.simulation();
  expects_answer = false;
  if (sim.tick() % heartbeat_every_ == 0) {
    mv::Heartbeat hb;
    hb.type = 2;  // MAV_TYPE_QUADROTOR
    hb.autopilot = 8;  // MAV_AUTOPILOT_INVALID: not an autopilot
    if (!send(mv::heartbeatDef(), &hb, stats_.sent_heartbeat)) return false;
  }
  if (o_.ground_truth) {
    const mv::HilStateQuaternion m = stateMessage(sim.state(), t_us, o_.home, sim.wind(), Eigen::Vector3d::Zero());
    if (!send(mv::hilStateQuaternionDef(), &m, stats_.sent_state)) return false;
    expects_answer = true;
  }
  const SensorSuite* s = sim.sensors();
  if (!s || sim.tick() == 0) return true;
  const unsigned fresh = s->fresh();
  const unsigned hil = (1u << int(SensorKind::kImu)) | (1u << int(SensorKind::kMagnetometer)) | (1u << int(SensorKind::kBarometer));
  const auto sample_us = static_cast<std::uint64_t>(std::llround(sim.timeOfTick(sim.tick() - 1) * 1e6));
  if (fresh & hil) {
    const mv::HilSensor m = sensorMessage(*s, fresh, sample_us);
    if (!send(mv::hilSensorDef(), &m, stats_.sent_sensor)) return false;
    expects_answer = true;
  }
  if (fresh & (1u << int(SensorKind::kGnss))) {
    const mv::HilGps m = gpsMessage(*s, sample_us, o_.home);
    if (!send(mv::hilGpsDef(), &m, stats_.sent_gps)) return false;
  }
  return true;
}

void Link::take(const mv::Frame& f, std::uint64_t t_us) {
  mv::HilActuatorControls a;
  mv::Heartbeat hb;
  if (f.as(a)) {
    ++stats_.received_actuator;
    ++answers_;
    if (a.time_usec != t_us) ++stats_.answers_off_time;
    int clamped = 0, invalid = 0;
    cmd_ = commandFromControls(map_, a.controls, cmd_, clamped, invalid);
    stats_.clamped_outputs += clamped;
    stats_.invalid_outputs += invalid;
  } else if (f.as(hb)) {
    ++stats_.received_heartbeat;
  } else {
    ++stats_.received_other;
  }
}

bool Link::receive(int timeout_ms) {
  pollfd p{fd_, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r <= 0) return true;  // nothing (or EINTR: the caller looks at the stop flag)
  if (parser_.room() == 0) return true;  // the caller drains the parser first (next() compacts)
  const ssize_t n = ::recv(fd_, parser_.space(), parser_.room(), 0);
  if (n == 0 || (n < 0 && errno != EINTR && errno != EAGAIN)) return false;
  if (n > 0) parser_.commit(static_cast<std::size_t>(n));
  return true;
}

LinkEnd Link::waitAnswer(std::uint64_t t_us) {
  const long before = answers_;
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration<double>(o_.answer_timeout);
  while (answers_ == before) {
    while (answers_ == before && parser_.next(frame_)) take(frame_, t_us);
    if (answers_ != before || stopRequested(ro_)) break;
    const auto now = Clock::now();
    if (now >= deadline) return LinkEnd::kTimeout;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count();
    if (!receive(static_cast<int>(std::min<long>(100, left + 1)))) return LinkEnd::kDisconnected;
  }
  stats_.max_wait = std::max(stats_.max_wait, std::chrono::duration<double>(Clock::now() - start).count());
  return LinkEnd::kCompleted;
}

// Real time: everything received so far taken, then sleep until t (s) after the start.
void Link::pace(double t) {
  std::this_thread::sleep_until(wall0_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t)));
}

LinkEnd Link::fly() {
  wall0_ = Clock::now();
  while (!run_.done()) {
    const double t = run_.simulation().time();
    const auto t_us = static_cast<std::uint64_t>(std::llround(t * 1e6));
    bool expects = false;
    if (!sendTick(t_us, expects)) return LinkEnd::kDisconnected;
    if (!o_.realtime && expects) {
      const LinkEnd e = waitAnswer(t_us);
      if (e != LinkEnd::kCompleted) return e;
    } else if (o_.realtime) {
      pace(t);
      const long before = answers_;
      if (!receive(0)) return LinkEnd::kDisconnected;
      while (parser_.next(frame_)) take(frame_, t_us);
      if (expects && answers_ == before) ++stats_.missing_answers;
    }
    run_.step(cmd_);
  }
  return LinkEnd::kRunEnded;
}

nlohmann::json statsJson(const Px4LinkStats& s, const Px4LinkOptions& o, int port, LinkEnd end) {
  const mv::ParserStats& p = s.parser;
  return {{"end", linkEndName(end)},
          {"bind", o.bind},
          {"port", port},
          {"mode", o.realtime ? "realtime" : "lockstep"},
          {"ground_truth", o.ground_truth},
          {"answer_timeout", o.answer_timeout},
          {"home", {{"lat_deg", o.home.lat_deg}, {"lon_deg", o.home.lon_deg}, {"alt_m", o.home.alt_m}}},
          {"sent", {{"HEARTBEAT", s.sent_heartbeat}, {"HIL_SENSOR", s.sent_sensor}, {"HIL_GPS", s.sent_gps},
                    {"HIL_STATE_QUATERNION", s.sent_state}}},
          {"received", {{"HIL_ACTUATOR_CONTROLS", s.received_actuator}, {"HEARTBEAT", s.received_heartbeat},
                        {"other_known", s.received_other}}},
          {"answers_off_time", s.answers_off_time},
          {"missing_answers", s.missing_answers},
          {"clamped_outputs", s.clamped_outputs},
          {"invalid_outputs", s.invalid_outputs},
          {"max_wait", s.max_wait},
          {"skipped", {{"bad_crc", p.bad_crc}, {"unknown_id", p.unknown_id}, {"mavlink1", p.mavlink1},
                       {"signed", p.signed_frames}, {"bad_flags", p.bad_flags}, {"garbage_bytes", p.garbage_bytes}}}};
}

}  // namespace

const char* linkEndName(LinkEnd end) {
  switch (end) {
    case LinkEnd::kCompleted: return "completed";
    case LinkEnd::kNoConnection: return "no_connection";
    case LinkEnd::kTimeout: return "timeout";
    case LinkEnd::kDisconnected: return "disconnected";
    case LinkEnd::kStopped: return "stopped";
    default: return "run_ended";
  }
}

Px4LinkResult runPx4Link(const Scenario& s, const RunOptions& options, const Px4LinkOptions& o) {
  Px4LinkResult result;
  Fd listener;
  result.port = listenOn(listener, o.bind, o.port);
  if (o.on_listening) o.on_listening(result.port);
  const Fd client(acceptClient(listener.fd, o.connect_timeout, options));
  if (client.fd < 0) {
    result.end = LinkEnd::kNoConnection;
    result.exit_code = stopRequested(options) ? 128 + *options.stop_signal : kExitLinkFailed;
    result.message = fmt::format("no autopilot connected to {}:{} within {} s; nothing was run", o.bind, result.port,
                                 o.connect_timeout);
    return result;
  }
  Run run(s, options);
  Link link(run, o, options, client.fd, o.mapping ? o.mapping(s) : px4Mapping(s.vehicle));
  const LinkEnd end = link.fly();
  result.stats = link.stats();
  result.end = end != LinkEnd::kRunEnded ? end : stopRequested(options) ? LinkEnd::kStopped : LinkEnd::kCompleted;
  run.addSummarySection("link", statsJson(result.stats, o, result.port, result.end).dump());
  result.run = run.finish();
  result.exit_code = result.run.exit_code;
  if (result.end == LinkEnd::kTimeout || result.end == LinkEnd::kDisconnected) {
    result.exit_code = kExitLinkFailed;
    result.message = result.end == LinkEnd::kTimeout
                         ? fmt::format("the autopilot did not answer within {} s at t = {} s; outputs flushed and marked partial",
                                       o.answer_timeout, run.simulation().time())
                         : fmt::format("the autopilot closed the connection at t = {} s; outputs flushed and marked partial",
                                       run.simulation().time());
  }
  return result;
}

}  // namespace morpheus
