// MAVLink 2 framing and the messages of PX4's simulator interface (docs/px4.md), written from the
// official definitions (message_definitions/v1.0/common.xml and minimal.xml):
//
//   frame  = 0xFD len incompat_flags compat_flags seq sysid compid msgid(3, LE) payload[len] crc(2, LE)
//   crc    = CRC-16/MCRF4XX (X.25: poly 0x1021 reflected, init 0xFFFF) over the frame from len to the
//            end of the payload, then over the message's CRC_EXTRA byte
//   payload: the fields sorted by the size of their type (stable: equal sizes keep the XML order;
//            extension fields last, in XML order), little-endian, with trailing zero bytes trimmed
//            (the first byte always kept)
//   CRC_EXTRA: the CRC of "NAME " and, for each non-extension field in wire order, "type name "
//            and, for an array, its length as one byte; its low byte xor its high byte.
//
// Received frames: MAVLink 2 only. A MAVLink 1 frame (0xFE) is recognised (its CRC checked), counted
// and skipped; so is a signed frame (incompat flag 0x01: we hold no key to verify it) and a frame of
// an unknown message id; a frame with a bad CRC or unknown incompat flags is counted and the parser
// resynchronises one byte after its start. Nothing here allocates or throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace morpheus::mavlink {

enum class FieldType : std::uint8_t { kU8, kI8, kU16, kI16, kU32, kI32, kU64, kI64, kF32, kF64 };

struct FieldDef {
  const char* type_name;  // as in the XML ("uint8_t_mavlink_version" counts as "uint8_t")
  const char* name;
  FieldType type;
  std::uint8_t array_length;  // 0: a scalar
  bool extension;
  std::size_t offset;  // into the message struct
};

struct MessageDef {
  std::uint32_t id;
  const char* name;
  const FieldDef* fields;  // XML order
  int n_fields;
  std::uint8_t crc_extra;       // computed from the fields (crcExtra) and checked at start-up by tests
  std::uint8_t payload_length;  // with extensions
  std::array<std::uint8_t, 32> wire_order;  // field indices, sorted as MAVLink requires
};

// The messages (common.xml / minimal.xml), field names as there; units in comments.
struct Heartbeat {  // 0
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
};
struct HilActuatorControls {  // 93
  std::uint64_t time_usec = 0;  // us
  std::array<float, 16> controls{};  // -1 .. 1
  std::uint8_t mode = 0;        // MAV_MODE_FLAG bits (128: armed)
  std::uint64_t flags = 0;      // bit 0: lockstep
};
struct HilSensor {  // 107
  std::uint64_t time_usec = 0;      // us
  float xacc = 0, yacc = 0, zacc = 0;     // m/s^2, FRD
  float xgyro = 0, ygyro = 0, zgyro = 0;  // rad/s, FRD
  float xmag = 0, ymag = 0, zmag = 0;     // gauss, FRD
  float abs_pressure = 0;   // hPa
  float diff_pressure = 0;  // hPa
  float pressure_alt = 0;   // m
  float temperature = 0;    // degC
  std::uint32_t fields_updated = 0;  // HIL_SENSOR_UPDATED_FLAGS bits
  std::uint8_t id = 0;      // extension
};
struct HilGps {  // 113
  std::uint64_t time_usec = 0;  // us
  std::uint8_t fix_type = 0;    // 0-1 no fix, 3 3D fix
  std::int32_t lat = 0, lon = 0;  // degE7
  std::int32_t alt = 0;         // mm above MSL
  std::uint16_t eph = 0xFFFF, epv = 0xFFFF;  // cm (UINT16_MAX: unknown)
  std::uint16_t vel = 0xFFFF;   // cm/s ground speed
  std::int16_t vn = 0, ve = 0, vd = 0;  // cm/s, NED
  std::uint16_t cog = 0xFFFF;   // cdeg
  std::uint8_t satellites_visible = 0xFF;
  std::uint8_t id = 0;          // extension
  std::uint16_t yaw = 0;        // extension, cdeg (0: not available)
};
struct HilStateQuaternion {  // 115
  std::uint64_t time_usec = 0;  // us
  std::array<float, 4> attitude_quaternion{1, 0, 0, 0};  // w x y z, body FRD to NED
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // rad/s, FRD
  std::int32_t lat = 0, lon = 0;  // degE7
  std::int32_t alt = 0;           // mm
  std::int16_t vx = 0, vy = 0, vz = 0;  // cm/s, NED
  std::uint16_t ind_airspeed = 0, true_airspeed = 0;  // cm/s
  std::int16_t xacc = 0, yacc = 0, zacc = 0;  // mG, FRD
};

template <class M> struct Traits;
const MessageDef& heartbeatDef();
const MessageDef& hilActuatorControlsDef();
const MessageDef& hilSensorDef();
const MessageDef& hilGpsDef();
const MessageDef& hilStateQuaternionDef();
template <> struct Traits<Heartbeat> { static const MessageDef& def() { return heartbeatDef(); } };
template <> struct Traits<HilActuatorControls> { static const MessageDef& def() { return hilActuatorControlsDef(); } };
template <> struct Traits<HilSensor> { static const MessageDef& def() { return hilSensorDef(); } };
template <> struct Traits<HilGps> { static const MessageDef& def() { return hilGpsDef(); } };
template <> struct Traits<HilStateQuaternion> { static const MessageDef& def() { return hilStateQuaternionDef(); } };

// The known messages, and the one of an id (nullptr: unknown).
constexpr int kNumMessages = 5;
const MessageDef* const* allMessages();
const MessageDef* findMessage(std::uint32_t id);

// CRC-16/MCRF4XX, continued from crc (start with 0xFFFF).
std::uint16_t crcAccumulate(const std::uint8_t* data, std::size_t n, std::uint16_t crc = 0xFFFF);
// CRC_EXTRA from the definition's names and types (the value the generators emit).
std::uint8_t crcExtra(const MessageDef& def);

constexpr std::size_t kHeaderLength = 10, kChecksumLength = 2, kSignatureLength = 13;
constexpr std::size_t kMaxPayload = 255;
constexpr std::size_t kMaxFrame = kHeaderLength + kMaxPayload + kChecksumLength + kSignatureLength;
constexpr std::uint8_t kStx2 = 0xFD, kStx1 = 0xFE;

struct Header {
  std::uint8_t seq = 0, sysid = 0, compid = 0;
  std::uint8_t incompat_flags = 0, compat_flags = 0;
  std::uint32_t msgid = 0;
};

// The payload of a message (wire order, untrimmed) into out (def.payload_length bytes).
void packPayload(const MessageDef& def, const void* msg, std::uint8_t* out);
// The message from a payload of n bytes (zero-extended to the full length; bytes beyond it ignored).
void unpackPayload(const MessageDef& def, const std::uint8_t* payload, std::size_t n, void* msg);
// A whole MAVLink 2 frame (trimmed payload) into out (kMaxFrame bytes); returns its length.
std::size_t encodeFrame(const MessageDef& def, const void* msg, const Header& h, std::uint8_t* out);
template <class M>
std::size_t encode(const M& msg, const Header& h, std::uint8_t* out) {
  return encodeFrame(Traits<M>::def(), &msg, h, out);
}

// What a Parser has seen.
struct ParserStats {
  long frames = 0;        // accepted (known id, good CRC, unsigned MAVLink 2)
  long bad_crc = 0;       // framed, known id, CRC wrong (resynchronised)
  long unknown_id = 0;    // MAVLink 2 frames of an id we do not know (skipped whole)
  long mavlink1 = 0;      // MAVLink 1 frames with a good CRC (skipped: not supported)
  long signed_frames = 0; // signed MAVLink 2 frames (skipped: no key to verify)
  long bad_flags = 0;     // unknown incompat flags (resynchronised)
  long garbage_bytes = 0; // bytes outside any frame
  long skipped() const { return bad_crc + unknown_id + mavlink1 + signed_frames + bad_flags; }
};

// A decoded frame: its header and payload (zero-extended to 255 bytes).
struct Frame {
  Header header;
  const MessageDef* def = nullptr;
  std::uint8_t payload_length = 0;
  std::array<std::uint8_t, kMaxPayload> payload{};
  template <class M>
  bool as(M& msg) const {
    if (def != &Traits<M>::def()) return false;
    unpackPayload(*def, payload.data(), payload_length, &msg);
    return true;
  }
};

// A byte-stream parser with a fixed buffer: write received bytes at space() (room() of them), then
// commit(n), then take frames with next() until it returns false.
class Parser {
 public:
  static constexpr std::size_t kCapacity = 4096;
  std::uint8_t* space() { return buf_.data() + end_; }
  std::size_t room() const { return kCapacity - end_; }
  void commit(std::size_t n) { end_ += n; }
  // Copies up to room() bytes; returns how many were taken.
  std::size_t push(const std::uint8_t* data, std::size_t n);
  bool next(Frame& out);
  const ParserStats& stats() const { return stats_; }

 private:
  enum class Step { kNeedMore, kSkipOne, kSkipFrame, kAccept };
  Step examine(std::size_t at, std::size_t& frame_length, Frame& out);
  Step examineV1(std::size_t at, std::size_t& frame_length);
  void compact();
  std::array<std::uint8_t, kCapacity> buf_{};
  std::size_t begin_ = 0, end_ = 0;
  ParserStats stats_;
};

}  // namespace morpheus::mavlink
