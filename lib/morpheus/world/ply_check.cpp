#include "morpheus/world/ply_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace morpheus {
namespace {

constexpr std::size_t kMaxHeaderBytes = 65536;
constexpr double kMaxCount = 1e9;

struct PlyProperty {
  std::string name;
  int size = 0;           // bytes of the value (of each list item for a list)
  bool is_signed = false;  // integer types
  bool is_float = false;
  int count_size = 0;     // > 0: a list whose count has this many bytes
  bool count_signed = false;
};

struct PlyElement {
  std::string name;
  double count = 0;
  std::vector<PlyProperty> props;
};

struct PlyHeader {
  std::string format;
  std::vector<PlyElement> elements;
  std::size_t body = 0;  // offset of the body's first byte
};

// `t` as a PLY scalar type into p (size, signedness, float); false when it is not one.
bool scalarType(const std::string& t, PlyProperty& p) {
  static const struct { const char* name; int size; bool is_signed, is_float; } kTypes[] = {
      {"char", 1, true, false},    {"int8", 1, true, false},     {"uchar", 1, false, false},  {"uint8", 1, false, false},
      {"short", 2, true, false},   {"int16", 2, true, false},    {"ushort", 2, false, false}, {"uint16", 2, false, false},
      {"int", 4, true, false},     {"int32", 4, true, false},    {"uint", 4, false, false},   {"uint32", 4, false, false},
      {"float", 4, true, true},    {"float32", 4, true, true},   {"double", 8, true, true},   {"float64", 8, true, true}};
  for (const auto& k : kTypes) {
    if (t == k.name) {
      p.size = k.size;
      p.is_signed = k.is_signed;
      p.is_float = k.is_float;
      return true;
    }
  }
  return false;
}

// One header line into `h`; "" or the problem.
std::string headerLine(const std::string& line, PlyHeader& h) {
  std::istringstream in(line);
  std::string word;
  in >> word;
  if (word.empty() || word == "comment" || word == "obj_info") return "";
  if (word == "format") {
    std::string version;
    in >> h.format >> version;
    if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian")
      return "its format is not ascii, binary_little_endian or binary_big_endian";
    return version == "1.0" ? "" : "its format version is not 1.0";
  }
  if (word == "element") {
    PlyElement e;
    std::string count;
    in >> e.name >> count;
    char* end = nullptr;
    e.count = std::strtod(count.c_str(), &end);
    if (count.empty() || *end != '\0' || !(e.count >= 0) || e.count > kMaxCount || e.count != static_cast<double>(static_cast<long long>(e.count)))
      return fmt::format("element '{}' has no count in [0, 1e9]", e.name);
    h.elements.push_back(e);
    return "";
  }
  if (word != "property") return fmt::format("the header line '{}' is not a PLY header line", line.substr(0, 60));
  if (h.elements.empty()) return "a property comes before any element";
  PlyProperty p;
  std::string type;
  in >> type;
  if (type == "list") {
    std::string count_type, item_type;
    in >> count_type >> item_type;
    PlyProperty c;
    if (!scalarType(count_type, c) || c.is_float || !scalarType(item_type, p))
      return "a list property's count or item type is not a PLY type (the count an integer)";
    p.count_size = c.size;
    p.count_signed = c.is_signed;
  } else if (!scalarType(type, p)) {
    return fmt::format("the property type '{}' is not a PLY type", type.substr(0, 20));
  }
  in >> p.name;
  h.elements.back().props.push_back(p);
  return "";
}

std::string parseHeader(const std::vector<std::uint8_t>& b, PlyHeader& h) {
  const std::size_t n = std::min(b.size(), kMaxHeaderBytes);
  const std::string text(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n));
  std::size_t at = 0;
  bool first = true;
  while (at < text.size()) {
    std::size_t eol = text.find('\n', at);
    if (eol == std::string::npos) break;
    std::string line = text.substr(at, eol - at);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    at = eol + 1;
    if (first) {
      if (line != "ply") return "it does not start with the line 'ply'";
      first = false;
      continue;
    }
    if (line == "end_header") {
      h.body = at;
      return h.format.empty() ? "its header has no format line" : "";
    }
    std::string problem = headerLine(line, h);
    if (!problem.empty()) return problem;
  }
  return "its header has no end_header line within 64 KiB";
}

// Reads the body's values in order, binary or ascii.
class BodyReader {
 public:
  BodyReader(const std::vector<std::uint8_t>& b, const PlyHeader& h)
      : b_(b), at_(h.body), ascii_(h.format == "ascii"), big_(h.format == "binary_big_endian") {}

  // The next value of `size` bytes (a number token in ascii); false at the end of the data.
  bool next(const PlyProperty& type, int size, double& v) {
    return ascii_ ? nextToken(v) : nextBinary(type, size, v);
  }

 private:
  bool nextBinary(const PlyProperty& type, int size, double& v) {
    if (at_ > b_.size() || b_.size() - at_ < static_cast<std::size_t>(size)) return false;
    std::uint8_t raw[8];
    for (int i = 0; i < size; ++i) raw[i] = b_[at_ + static_cast<std::size_t>(big_ ? size - 1 - i : i)];
    at_ += static_cast<std::size_t>(size);
    if (type.is_float) {
      if (size == 4) {
        float f;
        std::memcpy(&f, raw, 4);
        v = f;
      } else {
        std::memcpy(&v, raw, 8);
      }
      return true;
    }
    std::uint64_t u = 0;
    for (int i = size - 1; i >= 0; --i) u = (u << 8) | raw[i];
    const std::uint64_t sign = std::uint64_t{1} << (8 * size - 1);
    v = type.is_signed && (u & sign) ? static_cast<double>(u) - 2.0 * static_cast<double>(sign) : static_cast<double>(u);
    return true;
  }

  bool nextToken(double& v) {
    while (at_ < b_.size() && std::isspace(b_[at_])) ++at_;
    const std::size_t start = at_;
    while (at_ < b_.size() && !std::isspace(b_[at_])) ++at_;
    if (at_ == start || at_ - start > 64) return false;
    const std::string tok(b_.begin() + static_cast<std::ptrdiff_t>(start), b_.begin() + static_cast<std::ptrdiff_t>(at_));
    char* end = nullptr;
    v = std::strtod(tok.c_str(), &end);
    return *end == '\0';
  }

  const std::vector<std::uint8_t>& b_;
  std::size_t at_;
  bool ascii_, big_;
};

bool isFaceIndexList(const PlyElement& e, const PlyProperty& p) {
  return e.name == "face" && p.count_size > 0 && (p.name == "vertex_indices" || p.name == "vertex_index");
}

// One property of one element instance read; "" or the problem.
std::string readProperty(BodyReader& r, const PlyElement& e, const PlyProperty& p, double vertices) {
  double v = 0;
  if (p.count_size == 0) return r.next(p, p.size, v) ? "" : fmt::format("its body ends inside element '{}'", e.name);
  PlyProperty count_type;
  count_type.is_signed = p.count_signed;
  double count = 0;
  if (!r.next(count_type, p.count_size, count)) return fmt::format("its body ends inside element '{}'", e.name);
  if (!(count >= 0) || count > 1e6 || count != static_cast<double>(static_cast<long long>(count)))
    return fmt::format("a list of element '{}' has a count that is not a whole number in [0, 1e6]", e.name);
  // A face of no corners made assimp's triangulation abort (ai_assert, fuzz_mesh); one or two
  // corners are points and lines, not surfaces.
  if (isFaceIndexList(e, p) && count < 3) return fmt::format("a face has {} vertices (a face has at least 3)", count);
  for (long long i = 0; i < static_cast<long long>(count); ++i) {
    if (!r.next(p, p.size, v)) return fmt::format("its body ends inside element '{}'", e.name);
    if (isFaceIndexList(e, p) && !(v >= 0 && v < vertices && v == static_cast<double>(static_cast<long long>(v))))
      return fmt::format("a face indexes vertex {} of the {} the header declares", v, vertices);
  }
  return "";
}

std::string headerShapeProblem(const PlyHeader& h, double& vertices) {
  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : h.elements) {
    if (e.name == "vertex") vertex = &e;
  }
  if (vertex == nullptr) return "it has no element 'vertex'";
  for (const char* axis : {"x", "y", "z"}) {
    bool found = false;
    for (const PlyProperty& p : vertex->props) found = found || (p.name == axis && p.count_size == 0);
    if (!found) return fmt::format("its element 'vertex' has no scalar property '{}'", axis);
  }
  vertices = vertex->count;
  return "";
}

// The first byte in [from, to) that is not text (printable ASCII, tab, CR, LF), as a problem: a NUL
// ends the line for assimp's reader but not for ours, so the two would read different numbers.
std::string textProblem(const std::vector<std::uint8_t>& b, std::size_t from, std::size_t to, const char* part) {
  for (std::size_t i = from; i < to; ++i) {
    const std::uint8_t c = b[i];
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c >= 0x7f)
      return fmt::format("its {} holds the byte 0x{:02x} at offset {}, which is not text", part, c, i);
  }
  return "";
}

}  // namespace

std::string plyStructureProblem(const std::vector<std::uint8_t>& bytes) {
  PlyHeader h;
  std::string problem = parseHeader(bytes, h);
  if (problem.empty()) problem = textProblem(bytes, 0, h.body, "header");
  if (problem.empty() && h.format == "ascii") problem = textProblem(bytes, h.body, bytes.size(), "ascii body");
  double vertices = 0;
  if (problem.empty()) problem = headerShapeProblem(h, vertices);
  if (!problem.empty()) return "not a well-formed PLY file: " + problem;
  BodyReader r(bytes, h);
  for (const PlyElement& e : h.elements) {
    if (e.props.empty()) continue;
    for (long long i = 0; i < static_cast<long long>(e.count); ++i) {
      for (const PlyProperty& p : e.props) {
        problem = readProperty(r, e, p, vertices);
        if (!problem.empty()) return "not a well-formed PLY file: " + problem;
      }
    }
  }
  return "";
}

}  // namespace morpheus
