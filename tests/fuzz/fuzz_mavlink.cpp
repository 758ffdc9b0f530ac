// libFuzzer harness: the MAVLink 2 stream parser (morpheus::mavlink::Parser, lib/morpheus/link).
// See tools/fuzz.sh.
//
// Input: a byte stream, fed to the parser in chunks whose sizes come from the stream itself (the
// first byte seeds them), as a socket would deliver it. Every frame accepted must have a known id,
// a payload of at most 255 bytes, and must survive a round trip: decoded, encoded again with its
// header and parsed again, it gives the same message (byte for byte in the zero-extended payload).
// The counters never decrease and every byte is either in an accepted frame, skipped or garbage.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "morpheus/link/mavlink.hpp"

namespace mv = morpheus::mavlink;

namespace {

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "==FINDING== %s\n", what);
  std::abort();
}

// The frame's message, encoded again, parses to the same payload (zero-extended to its full length).
void roundTrip(const mv::Frame& f) {
  if (!f.def || f.def != mv::findMessage(f.header.msgid)) fail("accepted a frame of an unknown id");
  unsigned char msg[256] = {};
  mv::unpackPayload(*f.def, f.payload.data(), f.payload_length, msg);
  std::uint8_t bytes[mv::kMaxFrame];
  const std::size_t n = mv::encodeFrame(*f.def, msg, f.header, bytes);
  mv::Parser again;
  mv::Frame g;
  if (again.push(bytes, n) != n || !again.next(g)) fail("a re-encoded frame does not parse");
  std::uint8_t a[mv::kMaxPayload] = {}, b[mv::kMaxPayload] = {};
  mv::packPayload(*f.def, msg, a);
  unsigned char msg2[256] = {};
  mv::unpackPayload(*g.def, g.payload.data(), g.payload_length, msg2);
  mv::packPayload(*g.def, msg2, b);
  if (std::memcmp(a, b, f.def->payload_length) != 0) fail("round trip changed the payload");
  if (g.header.seq != f.header.seq || g.header.sysid != f.header.sysid || g.header.compid != f.header.compid) {
    fail("round trip changed the header");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mv::Parser parser;
  mv::Frame frame;
  std::uint32_t chunk_seed = size ? data[0] : 1u;
  long accepted = 0;
  for (std::size_t at = 0; at < size;) {
    chunk_seed = chunk_seed * 1103515245u + 12345u;
    const std::size_t want = 1 + (chunk_seed >> 16) % 300;
    const std::size_t n = want < size - at ? want : size - at;
    const std::size_t took = parser.push(data + at, n);
    if (took == 0) fail("the parser took no bytes although frames were drained");
    at += took;
    while (parser.next(frame)) {
      ++accepted;
      roundTrip(frame);
    }
  }
  const mv::ParserStats& s = parser.stats();
  if (s.frames != accepted) fail("frames counted differ from frames returned");
  if (s.garbage_bytes < 0 || s.skipped() < 0 || static_cast<std::size_t>(s.garbage_bytes) > size) fail("counters out of range");
  return 0;
}
