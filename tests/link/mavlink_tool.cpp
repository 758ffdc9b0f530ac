// The codec's side of tests/link/test_codec.mjs (node-mavlink, the independent implementation).
//
//   mavlink_tool encode   stdin: value lines -> stdout: one hex frame per line
//   mavlink_tool decode   stdin: hex frames (one per line, concatenated into one byte stream and
//                         fed in chunks of 1..64 bytes) -> stdout: value lines, then "stats ..."
//   mavlink_tool defs     one line per message: id NAME crc_extra payload_length
//   mavlink_tool random N SEED   N random messages of every type: "value line<TAB>hex frame" lines
//
// A value line: "msgid seq sysid compid v..." with the fields in wire order (array elements in
// turn); integers in decimal, floats as the decimal of their IEEE-754 bits (exact, any value).
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "morpheus/link/mavlink.hpp"

namespace mv = morpheus::mavlink;

namespace {

std::size_t typeSize(mv::FieldType t) {
  switch (t) {
    case mv::FieldType::kU8:
    case mv::FieldType::kI8: return 1;
    case mv::FieldType::kU16:
    case mv::FieldType::kI16: return 2;
    case mv::FieldType::kU32:
    case mv::FieldType::kI32:
    case mv::FieldType::kF32: return 4;
    default: return 8;
  }
}

bool isSigned(mv::FieldType t) {
  return t == mv::FieldType::kI8 || t == mv::FieldType::kI16 || t == mv::FieldType::kI32 || t == mv::FieldType::kI64;
}

// Every element of every field in wire order: (field, element address).
template <class F>
void forEachValue(const mv::MessageDef& d, unsigned char* msg, F f) {
  for (int k = 0; k < d.n_fields; ++k) {
    const mv::FieldDef& fd = d.fields[d.wire_order[k]];
    const std::size_t size = typeSize(fd.type);
    for (int e = 0; e < (fd.array_length ? fd.array_length : 1); ++e) f(fd, msg + fd.offset + e * size, size);
  }
}

// A value of `size` bytes as text: signed types sign-extended, everything else (floats: their bits) unsigned.
std::string valueText(const mv::FieldDef& f, const unsigned char* p, std::size_t size) {
  std::uint64_t u = 0;
  std::memcpy(&u, p, size);
  if (isSigned(f.type) && size < 8 && (u >> (8 * size - 1)) & 1u) u |= ~std::uint64_t(0) << (8 * size);
  return isSigned(f.type) ? std::to_string(static_cast<std::int64_t>(u)) : std::to_string(u);
}

void storeValue(const std::string& token, unsigned char* p, std::size_t size) {
  const std::uint64_t u = token[0] == '-' ? static_cast<std::uint64_t>(std::stoll(token)) : std::stoull(token);
  std::memcpy(p, &u, size);
}

// The largest message struct: enough storage for any of them.
union AnyMessage {
  mv::Heartbeat a;
  mv::HilActuatorControls b;
  mv::HilSensor c;
  mv::HilGps d;
  mv::HilStateQuaternion e;
  unsigned char bytes[sizeof(mv::HilActuatorControls) + sizeof(mv::HilSensor)];
};

std::string valueLine(const mv::MessageDef& d, const mv::Header& h, unsigned char* msg) {
  std::string line = std::to_string(d.id) + " " + std::to_string(h.seq) + " " + std::to_string(h.sysid) + " " +
                     std::to_string(h.compid);
  forEachValue(d, msg, [&](const mv::FieldDef& f, unsigned char* p, std::size_t size) { line += " " + valueText(f, p, size); });
  return line;
}

std::string hex(const std::uint8_t* b, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < n; ++i) {
    s += digits[b[i] >> 4];
    s += digits[b[i] & 15];
  }
  return s;
}

std::string encodeLine(const std::string& line) {
  std::istringstream in(line);
  unsigned id = 0, seq = 0, sysid = 0, compid = 0;
  in >> id >> seq >> sysid >> compid;
  const mv::MessageDef* d = mv::findMessage(id);
  if (!d) throw std::runtime_error("unknown message id " + std::to_string(id));
  AnyMessage m{};
  forEachValue(*d, m.bytes, [&](const mv::FieldDef&, unsigned char* p, std::size_t size) {
    std::string token;
    in >> token;
    storeValue(token, p, size);
  });
  std::uint8_t frame[mv::kMaxFrame];
  const mv::Header h{std::uint8_t(seq), std::uint8_t(sysid), std::uint8_t(compid), 0, 0, id};
  return hex(frame, mv::encodeFrame(*d, m.bytes, h, frame));
}

int decodeAll() {
  std::vector<std::uint8_t> stream;
  for (std::string line; std::getline(std::cin, line);) {
    for (std::size_t i = 0; i + 1 < line.size(); i += 2) stream.push_back(std::uint8_t(std::stoul(line.substr(i, 2), nullptr, 16)));
  }
  mv::Parser parser;
  mv::Frame frame;
  std::mt19937 rng(7);
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 64, stream.size() - at);
    at += parser.push(stream.data() + at, n);
    while (parser.next(frame)) {
      AnyMessage m{};
      mv::unpackPayload(*frame.def, frame.payload.data(), frame.payload_length, m.bytes);
      std::cout << valueLine(*frame.def, frame.header, m.bytes) << "\n";
    }
  }
  const mv::ParserStats& s = parser.stats();
  std::cout << "stats frames " << s.frames << " bad_crc " << s.bad_crc << " unknown_id " << s.unknown_id << " mavlink1 "
            << s.mavlink1 << " signed " << s.signed_frames << " bad_flags " << s.bad_flags << " garbage " << s.garbage_bytes
            << "\n";
  return 0;
}

// Random values: each element zero with probability 1/4 (trimming), else random bits (floats: any
// non-NaN pattern, infinities and subnormals included).
int randomAll(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  for (int i = 0; i < mv::kNumMessages; ++i) {
    const mv::MessageDef& d = *mv::allMessages()[i];
    for (int c = 0; c < n; ++c) {
      AnyMessage m{};
      const bool all_zero = c < 3;
      forEachValue(d, m.bytes, [&](const mv::FieldDef& f, unsigned char* p, std::size_t size) {
        std::uint64_t u = rng();
        if (all_zero || rng() % 4 == 0) u = 0;
        if (f.type == mv::FieldType::kF32 && ((u >> 23) & 0xFF) == 0xFF && (u & 0x7FFFFF)) u &= ~std::uint64_t(0x7FFFFF);
        std::memcpy(p, &u, size);
      });
      const mv::Header h{std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng()), 0, 0, d.id};
      std::uint8_t frame[mv::kMaxFrame];
      const std::size_t len = mv::encodeFrame(d, m.bytes, h, frame);
      std::cout << valueLine(d, h, m.bytes) << "\t" << hex(frame, len) << "\n";
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  try {
    if (mode == "encode") {
      for (std::string line; std::getline(std::cin, line);) {
        if (!line.empty()) std::cout << encodeLine(line) << "\n";
      }
      return 0;
    }
    if (mode == "decode") return decodeAll();
    if (mode == "defs") {
      for (int i = 0; i < mv::kNumMessages; ++i) {
        const mv::MessageDef& d = *mv::allMessages()[i];
        std::cout << d.id << " " << d.name << " " << int(d.crc_extra) << " " << int(d.payload_length) << "\n";
      }
      return 0;
    }
    if (mode == "random" && argc == 4) return randomAll(std::stoi(argv[2]), unsigned(std::stoul(argv[3])));
  } catch (const std::exception& e) {
    std::cerr << "mavlink_tool: " << e.what() << "\n";
    return 2;
  }
  std::cerr << "usage: mavlink_tool encode | decode | random N SEED\n";
  return 2;
}
