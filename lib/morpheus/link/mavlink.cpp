// MAVLink 2 codec (link/mavlink.hpp): message tables, CRC, packing and the stream parser.
#include "morpheus/link/mavlink.hpp"

#include <cstddef>
#include <cstring>

namespace morpheus::mavlink {

namespace {

std::size_t typeSize(FieldType t) {
  switch (t) {
    case FieldType::kU8:
    case FieldType::kI8: return 1;
    case FieldType::kU16:
    case FieldType::kI16: return 2;
    case FieldType::kU32:
    case FieldType::kI32:
    case FieldType::kF32: return 4;
    default: return 8;
  }
}

std::size_t fieldBytes(const FieldDef& f) { return typeSize(f.type) * (f.array_length ? f.array_length : 1); }

// The wire order: non-extension fields by decreasing type size (stable), then the extensions.
void sortWire(MessageDef& d) {
  int n = 0;
  for (std::size_t size : {8, 4, 2, 1}) {
    for (int i = 0; i < d.n_fields; ++i) {
      if (!d.fields[i].extension && typeSize(d.fields[i].type) == size) d.wire_order[n++] = static_cast<std::uint8_t>(i);
    }
  }
  for (int i = 0; i < d.n_fields; ++i) {
    if (d.fields[i].extension) d.wire_order[n++] = static_cast<std::uint8_t>(i);
  }
}

MessageDef makeDef(std::uint32_t id, const char* name, const FieldDef* fields, int n) {
  MessageDef d{id, name, fields, n, 0, 0, {}};
  sortWire(d);
  std::size_t len = 0;
  for (int i = 0; i < n; ++i) len += fieldBytes(fields[i]);
  d.payload_length = static_cast<std::uint8_t>(len);
  d.crc_extra = crcExtra(d);
  return d;
}

#define MAV_FIELD(S, T, type_name, name, arr, ext) \
  FieldDef { type_name, #name, FieldType::T, arr, ext, offsetof(S, name) }

constexpr FieldDef kHeartbeat[] = {
    MAV_FIELD(Heartbeat, kU8, "uint8_t", type, 0, false),
    MAV_FIELD(Heartbeat, kU8, "uint8_t", autopilot, 0, false),
    MAV_FIELD(Heartbeat, kU8, "uint8_t", base_mode, 0, false),
    MAV_FIELD(Heartbeat, kU32, "uint32_t", custom_mode, 0, false),
    MAV_FIELD(Heartbeat, kU8, "uint8_t", system_status, 0, false),
    MAV_FIELD(Heartbeat, kU8, "uint8_t", mavlink_version, 0, false),
};
constexpr FieldDef kHilActuatorControls[] = {
    MAV_FIELD(HilActuatorControls, kU64, "uint64_t", time_usec, 0, false),
    MAV_FIELD(HilActuatorControls, kF32, "float", controls, 16, false),
    MAV_FIELD(HilActuatorControls, kU8, "uint8_t", mode, 0, false),
    MAV_FIELD(HilActuatorControls, kU64, "uint64_t", flags, 0, false),
};
constexpr FieldDef kHilSensor[] = {
    MAV_FIELD(HilSensor, kU64, "uint64_t", time_usec, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", xacc, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", yacc, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", zacc, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", xgyro, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", ygyro, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", zgyro, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", xmag, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", ymag, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", zmag, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", abs_pressure, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", diff_pressure, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", pressure_alt, 0, false),
    MAV_FIELD(HilSensor, kF32, "float", temperature, 0, false),
    MAV_FIELD(HilSensor, kU32, "uint32_t", fields_updated, 0, false),
    MAV_FIELD(HilSensor, kU8, "uint8_t", id, 0, true),
};
constexpr FieldDef kHilGps[] = {
    MAV_FIELD(HilGps, kU64, "uint64_t", time_usec, 0, false),
    MAV_FIELD(HilGps, kU8, "uint8_t", fix_type, 0, false),
    MAV_FIELD(HilGps, kI32, "int32_t", lat, 0, false),
    MAV_FIELD(HilGps, kI32, "int32_t", lon, 0, false),
    MAV_FIELD(HilGps, kI32, "int32_t", alt, 0, false),
    MAV_FIELD(HilGps, kU16, "uint16_t", eph, 0, false),
    MAV_FIELD(HilGps, kU16, "uint16_t", epv, 0, false),
    MAV_FIELD(HilGps, kU16, "uint16_t", vel, 0, false),
    MAV_FIELD(HilGps, kI16, "int16_t", vn, 0, false),
    MAV_FIELD(HilGps, kI16, "int16_t", ve, 0, false),
    MAV_FIELD(HilGps, kI16, "int16_t", vd, 0, false),
    MAV_FIELD(HilGps, kU16, "uint16_t", cog, 0, false),
    MAV_FIELD(HilGps, kU8, "uint8_t", satellites_visible, 0, false),
    MAV_FIELD(HilGps, kU8, "uint8_t", id, 0, true),
    MAV_FIELD(HilGps, kU16, "uint16_t", yaw, 0, true),
};
constexpr FieldDef kHilStateQuaternion[] = {
    MAV_FIELD(HilStateQuaternion, kU64, "uint64_t", time_usec, 0, false),
    MAV_FIELD(HilStateQuaternion, kF32, "float", attitude_quaternion, 4, false),
    MAV_FIELD(HilStateQuaternion, kF32, "float", rollspeed, 0, false),
    MAV_FIELD(HilStateQuaternion, kF32, "float", pitchspeed, 0, false),
    MAV_FIELD(HilStateQuaternion, kF32, "float", yawspeed, 0, false),
    MAV_FIELD(HilStateQuaternion, kI32, "int32_t", lat, 0, false),
    MAV_FIELD(HilStateQuaternion, kI32, "int32_t", lon, 0, false),
    MAV_FIELD(HilStateQuaternion, kI32, "int32_t", alt, 0, false),
    MAV_FIELD(HilStateQuaternion, kI16, "int16_t", vx, 0, false),
    MAV_FIELD(HilStateQuaternion, kI16, "int16_t", vy, 0, false),
    MAV_FIELD(HilStateQuaternion, kI16, "int16_t", vz, 0, false),
    MAV_FIELD(HilStateQuaternion, kU16, "uint16_t", ind_airspeed, 0, false),
    MAV_FIELD(HilStateQuaternion, kU16, "uint16_t", true_airspeed, 0, false),
    MAV_FIELD(HilStateQuaternion, kI16, "int16_t", xacc, 0, false),
    MAV_FIELD(HilStateQuaternion, kI16, "int16_t", yacc, 0, false),
    MAV_FIELD(HilStateQuaternion, kI16, "int16_t", zacc, 0, false),
};
#undef MAV_FIELD

template <std::size_t N>
int count(const FieldDef (&)[N]) {
  return static_cast<int>(N);
}

// Little-endian copy of one value of `size` bytes (independent of the host's byte order).
void putLE(std::uint8_t* out, const std::uint8_t* value, std::size_t size) {
  const std::uint64_t one = 1;
  const bool little = *reinterpret_cast<const std::uint8_t*>(&one) == 1;
  if (little) {
    std::memcpy(out, value, size);
    return;
  }
  for (std::size_t i = 0; i < size; ++i) out[i] = value[size - 1 - i];
}

void getLE(std::uint8_t* value, const std::uint8_t* in, std::size_t size) {
  const std::uint64_t one = 1;
  const bool little = *reinterpret_cast<const std::uint8_t*>(&one) == 1;
  if (little) {
    std::memcpy(value, in, size);
    return;
  }
  for (std::size_t i = 0; i < size; ++i) value[i] = in[size - 1 - i];
}

std::uint16_t frameCrc(const std::uint8_t* frame, std::size_t header_and_payload, std::uint8_t crc_extra) {
  std::uint16_t crc = crcAccumulate(frame + 1, header_and_payload - 1);
  return crcAccumulate(&crc_extra, 1, crc);
}

}  // namespace

const MessageDef& heartbeatDef() {
  static const MessageDef d = makeDef(0, "HEARTBEAT", kHeartbeat, count(kHeartbeat));
  return d;
}
const MessageDef& hilActuatorControlsDef() {
  static const MessageDef d = makeDef(93, "HIL_ACTUATOR_CONTROLS", kHilActuatorControls, count(kHilActuatorControls));
  return d;
}
const MessageDef& hilSensorDef() {
  static const MessageDef d = makeDef(107, "HIL_SENSOR", kHilSensor, count(kHilSensor));
  return d;
}
const MessageDef& hilGpsDef() {
  static const MessageDef d = makeDef(113, "HIL_GPS", kHilGps, count(kHilGps));
  return d;
}
const MessageDef& hilStateQuaternionDef() {
  static const MessageDef d = makeDef(115, "HIL_STATE_QUATERNION", kHilStateQuaternion, count(kHilStateQuaternion));
  return d;
}

const MessageDef* const* allMessages() {
  static const MessageDef* const all[kNumMessages] = {&heartbeatDef(), &hilActuatorControlsDef(), &hilSensorDef(),
                                                      &hilGpsDef(), &hilStateQuaternionDef()};
  return all;
}

const MessageDef* findMessage(std::uint32_t id) {
  const MessageDef* const* all = allMessages();
  for (int i = 0; i < kNumMessages; ++i) {
    if (all[i]->id == id) return all[i];
  }
  return nullptr;
}

// CRC-16/MCRF4XX as MAVLink's checksum.h states it, one byte at a time.
std::uint16_t crcAccumulate(const std::uint8_t* data, std::size_t n, std::uint16_t crc) {
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t tmp = static_cast<std::uint8_t>(data[i] ^ (crc & 0xFF));
    tmp = static_cast<std::uint8_t>(tmp ^ (tmp << 4));
    crc = static_cast<std::uint16_t>((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4));
  }
  return crc;
}

std::uint8_t crcExtra(const MessageDef& def) {
  auto text = [](const char* s, std::uint16_t crc) {
    crc = crcAccumulate(reinterpret_cast<const std::uint8_t*>(s), std::strlen(s), crc);
    const std::uint8_t space = ' ';
    return crcAccumulate(&space, 1, crc);
  };
  std::uint16_t crc = text(def.name, 0xFFFF);
  for (int k = 0; k < def.n_fields; ++k) {
    const FieldDef& f = def.fields[def.wire_order[k]];
    if (f.extension) continue;
    crc = text(f.type_name, crc);
    crc = text(f.name, crc);
    if (f.array_length) crc = crcAccumulate(&f.array_length, 1, crc);
  }
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

void packPayload(const MessageDef& def, const void* msg, std::uint8_t* out) {
  const auto* base = static_cast<const std::uint8_t*>(msg);
  std::size_t at = 0;
  for (int k = 0; k < def.n_fields; ++k) {
    const FieldDef& f = def.fields[def.wire_order[k]];
    const std::size_t size = typeSize(f.type);
    for (int e = 0; e < (f.array_length ? f.array_length : 1); ++e, at += size) putLE(out + at, base + f.offset + e * size, size);
  }
}

void unpackPayload(const MessageDef& def, const std::uint8_t* payload, std::size_t n, void* msg) {
  std::array<std::uint8_t, kMaxPayload> full{};
  std::memcpy(full.data(), payload, n < def.payload_length ? n : def.payload_length);
  auto* base = static_cast<std::uint8_t*>(msg);
  std::size_t at = 0;
  for (int k = 0; k < def.n_fields; ++k) {
    const FieldDef& f = def.fields[def.wire_order[k]];
    const std::size_t size = typeSize(f.type);
    for (int e = 0; e < (f.array_length ? f.array_length : 1); ++e, at += size) getLE(base + f.offset + e * size, full.data() + at, size);
  }
}

std::size_t encodeFrame(const MessageDef& def, const void* msg, const Header& h, std::uint8_t* out) {
  packPayload(def, msg, out + kHeaderLength);
  std::size_t len = def.payload_length;
  while (len > 1 && out[kHeaderLength + len - 1] == 0) --len;  // the first byte is never trimmed
  out[0] = kStx2;
  out[1] = static_cast<std::uint8_t>(len);
  out[2] = 0;  // incompat flags: unsigned
  out[3] = 0;
  out[4] = h.seq;
  out[5] = h.sysid;
  out[6] = h.compid;
  out[7] = static_cast<std::uint8_t>(def.id & 0xFF);
  out[8] = static_cast<std::uint8_t>((def.id >> 8) & 0xFF);
  out[9] = static_cast<std::uint8_t>((def.id >> 16) & 0xFF);
  const std::uint16_t crc = frameCrc(out, kHeaderLength + len, def.crc_extra);
  out[kHeaderLength + len] = static_cast<std::uint8_t>(crc & 0xFF);
  out[kHeaderLength + len + 1] = static_cast<std::uint8_t>(crc >> 8);
  return kHeaderLength + len + kChecksumLength;
}

std::size_t Parser::push(const std::uint8_t* data, std::size_t n) {
  compact();
  const std::size_t take = n < room() ? n : room();
  std::memcpy(space(), data, take);
  commit(take);
  return take;
}

void Parser::compact() {
  if (begin_ == 0) return;
  std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
  end_ -= begin_;
  begin_ = 0;
}

// A MAVLink 1 frame at `at`: recognised by its CRC (known ids only), never accepted.
Parser::Step Parser::examineV1(std::size_t at, std::size_t& frame_length) {
  if (end_ - at < 6) return Step::kNeedMore;
  frame_length = 6 + buf_[at + 1] + kChecksumLength;
  const MessageDef* def = findMessage(buf_[at + 5]);
  if (!def) return Step::kSkipOne;
  if (end_ - at < frame_length) return Step::kNeedMore;
  const std::uint16_t crc = frameCrc(buf_.data() + at, frame_length - kChecksumLength, def->crc_extra);
  const std::size_t c = at + frame_length - kChecksumLength;
  if (buf_[c] != (crc & 0xFF) || buf_[c + 1] != (crc >> 8)) return Step::kSkipOne;
  ++stats_.mavlink1;
  return Step::kSkipFrame;
}

Parser::Step Parser::examine(std::size_t at, std::size_t& frame_length, Frame& out) {
  if (buf_[at] == kStx1) return examineV1(at, frame_length);
  if (end_ - at < kHeaderLength) return Step::kNeedMore;
  const std::uint8_t len = buf_[at + 1], incompat = buf_[at + 2];
  if (incompat & ~0x01u) {
    ++stats_.bad_flags;
    return Step::kSkipOne;
  }
  frame_length = kHeaderLength + len + kChecksumLength + ((incompat & 0x01u) ? kSignatureLength : 0);
  if (end_ - at < frame_length) return Step::kNeedMore;
  const std::uint8_t* f = buf_.data() + at;
  const std::uint32_t msgid = f[7] | (std::uint32_t(f[8]) << 8) | (std::uint32_t(f[9]) << 16);
  const MessageDef* def = findMessage(msgid);
  if (!def) {
    ++stats_.unknown_id;
    return Step::kSkipFrame;
  }
  const std::uint16_t crc = frameCrc(f, kHeaderLength + len, def->crc_extra);
  if (f[kHeaderLength + len] != (crc & 0xFF) || f[kHeaderLength + len + 1] != (crc >> 8)) {
    ++stats_.bad_crc;
    return Step::kSkipOne;
  }
  if (incompat & 0x01u) {
    ++stats_.signed_frames;
    return Step::kSkipFrame;
  }
  out.header = Header{f[4], f[5], f[6], incompat, f[3], msgid};
  out.def = def;
  out.payload_length = len;
  out.payload.fill(0);
  std::memcpy(out.payload.data(), f + kHeaderLength, len);
  ++stats_.frames;
  return Step::kAccept;
}

bool Parser::next(Frame& out) {
  while (begin_ < end_) {
    if (buf_[begin_] != kStx2 && buf_[begin_] != kStx1) {
      ++stats_.garbage_bytes;
      ++begin_;
      continue;
    }
    std::size_t frame_length = 0;
    switch (examine(begin_, frame_length, out)) {
      case Step::kNeedMore:
        compact();
        return false;
      case Step::kSkipOne:
        ++stats_.garbage_bytes;
        ++begin_;
        break;
      case Step::kSkipFrame: begin_ += frame_length; break;
      case Step::kAccept: begin_ += frame_length; return true;
    }
  }
  begin_ = end_ = 0;
  return false;
}

}  // namespace morpheus::mavlink
