#include "morpheus/world/obj_check.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace morpheus {
namespace {

// Which of v, vt, vn a corner gives (bit 0, 1, 2), or -1 when it is not of the OBJ forms; its
// indices into `idx` (0 where absent).
int cornerLayout(const std::string& corner, std::array<long, 3>& idx) {
  idx = {0, 0, 0};
  int layout = 0;
  std::size_t at = 0;
  for (int slot = 0; slot < 3; ++slot) {
    const std::size_t slash = corner.find('/', at);
    const std::string part = corner.substr(at, slash == std::string::npos ? std::string::npos : slash - at);
    if (!part.empty()) {
      char* end = nullptr;
      idx[static_cast<std::size_t>(slot)] = std::strtol(part.c_str(), &end, 10);
      if (*end != '\0' || idx[static_cast<std::size_t>(slot)] == 0) return -1;
      layout |= 1 << slot;
    }
    if (slash == std::string::npos) return slot == 0 || layout != 0 ? layout : -1;
    at = slash + 1;
  }
  return -1;  // more than two slashes
}

// idx resolved against `count` lines of its kind seen so far: in range or not.
bool inRange(long idx, long count) { return idx > 0 ? idx <= count : -idx <= count; }

bool finiteNumber(const std::string& word) {
  char* end = nullptr;
  const double x = std::strtod(word.c_str(), &end);
  return !word.empty() && *end == '\0' && std::isfinite(x);
}

// The first byte that is a control character (tab and CR allowed) as "line N", or "".
std::string controlCharacter(const std::vector<std::uint8_t>& bytes) {
  int line = 1;
  for (const std::uint8_t b : bytes) {
    if (b == '\n') ++line;
    else if ((b < 0x20 && b != '\t' && b != '\r') || b == 0x7f)
      return fmt::format("line {}: a control character (byte 0x{:02x}): an OBJ file is text", line, b);
  }
  return "";
}

struct ObjState {
  std::array<long, 3> counts = {0, 0, 0};  // v, vt, vn lines so far
  int face_layout = -1, layout_line = 0;
};

// The problem with a `v`, `vt`, `vn` or `vp` line's numbers, "" when they are fine.
std::string numbersProblem(const std::string& key, std::istringstream& words, int line_no) {
  int n = 0;
  std::string w;
  while (words >> w) {
    if (!finiteNumber(w)) return fmt::format("line {}: '{}' in a {} statement is not a finite number", line_no, w.substr(0, 40), key);
    ++n;
  }
  const bool ok = key == "v" ? (n == 3 || n == 4 || n == 6 || n == 7) : key == "vn" ? n == 3 : (n >= 1 && n <= 3);
  if (ok) return "";
  const char* want = key == "v" ? "3, 4 or 6 (x y z [w] or x y z r g b)" : key == "vn" ? "3" : "1 to 3";
  return fmt::format("line {}: a {} statement with {} numbers (expected {})", line_no, key, n, want);
}

// The problem with an `f`, `l` or `p` line's corners, "" when they are fine.
std::string cornersProblem(const std::string& key, std::istringstream& words, int line_no, ObjState& s) {
  std::string corner;
  int n = 0;
  while (words >> corner) {
    ++n;
    std::array<long, 3> idx{};
    const int layout = cornerLayout(corner, idx);
    if (layout < 0 || !(layout & 1) || (key == "p" && layout != 1) || (key == "l" && (layout & 4)))
      return fmt::format("line {}: the {} corner '{}' is not {}", line_no, key, corner.substr(0, 40),
                         key == "f" ? "v, v/vt, v//vn or v/vt/vn" : key == "l" ? "v or v/vt" : "v");
    if (key == "f") {
      if (s.face_layout >= 0 && layout != s.face_layout)
        return fmt::format("line {}: the face corner '{}' has another layout than the faces from line {} on (one layout per file)", line_no, corner.substr(0, 40), s.layout_line);
      if (s.face_layout < 0) s.layout_line = line_no;
      s.face_layout = layout;
    }
    for (std::size_t k = 0; k < 3; ++k) {
      if ((layout >> k & 1) && !inRange(idx[k], s.counts[k]))
        return fmt::format("line {}: the {} corner '{}' indexes a {} line that is not above it", line_no, key, corner.substr(0, 40), k == 0 ? "v" : k == 1 ? "vt" : "vn");
    }
  }
  const int least = key == "f" ? 3 : key == "l" ? 2 : 1;
  if (n < least) return fmt::format("line {}: an {} statement with {} corners (at least {})", line_no, key, n, least);
  return "";
}

std::string lineProblem(const std::string& line, int line_no, ObjState& s) {
  std::istringstream words(line);
  std::string key;
  words >> key;
  if (key.empty() || key[0] == '#') return "";
  if (key == "v" || key == "vt" || key == "vn" || key == "vp") {
    std::string p = numbersProblem(key, words, line_no);
    if (p.empty() && key != "vp") ++s.counts[key == "v" ? 0 : key == "vt" ? 1 : 2];
    return p;
  }
  if (key == "f" || key == "l" || key == "p") return cornersProblem(key, words, line_no, s);
  if (key == "o" || key == "g" || key == "s" || key == "usemtl" || key == "mtllib") return "";
  return fmt::format("line {}: '{}' is not an OBJ statement the loader reads (v, vt, vn, vp, f, l, p, o, g, s, usemtl, mtllib or #)",
                     line_no, key.substr(0, 20));
}

}  // namespace

std::string objProblem(const std::vector<std::uint8_t>& bytes) {
  std::string problem = controlCharacter(bytes);
  if (!problem.empty()) return problem;
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::string line;
  ObjState state;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    problem = lineProblem(line, line_no, state);
    if (!problem.empty()) return problem;
  }
  return "";
}

}  // namespace morpheus
