#include "morpheus/world/obj_check.hpp"

#include <fmt/format.h>

#include <array>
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

}  // namespace

std::string objFaceProblem(const std::vector<std::uint8_t>& bytes) {
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::string line;
  std::array<long, 3> counts = {0, 0, 0};  // v, vt, vn lines so far
  int file_layout = -1, line_no = 0, layout_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key.empty()) continue;
    // A word glued to v or f ("v\"x\"", "f1") is counted differently by assimp's reader.
    if ((key[0] == 'v' || key[0] == 'f') && key != "v" && key != "vt" && key != "vn" && key != "vp" && key != "f")
      return fmt::format("line {}: '{}' is not an OBJ statement (v, vt, vn, vp or f and a space)", line_no, key.substr(0, 20));
    if (key == "v") ++counts[0];
    if (key == "vt") ++counts[1];
    if (key == "vn") ++counts[2];
    if (key != "f") continue;
    std::string corner;
    while (words >> corner) {
      std::array<long, 3> idx{};
      const int layout = cornerLayout(corner, idx);
      if (layout < 0 || !(layout & 1)) return fmt::format("line {}: the face corner '{}' is not v, v/vt, v//vn or v/vt/vn", line_no, corner.substr(0, 40));
      if (file_layout >= 0 && layout != file_layout)
        return fmt::format("line {}: the face corner '{}' has another layout than the faces from line {} on (one layout per file)", line_no, corner.substr(0, 40), layout_line);
      if (file_layout < 0) layout_line = line_no;
      file_layout = layout;
      for (std::size_t k = 0; k < 3; ++k) {
        if ((layout >> k & 1) && !inRange(idx[k], counts[k]))
          return fmt::format("line {}: the face corner '{}' indexes a {} line that is not above it", line_no, corner.substr(0, 40), k == 0 ? "v" : k == 1 ? "vt" : "vn");
      }
    }
  }
  return "";
}

}  // namespace morpheus
