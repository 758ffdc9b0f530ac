#include "morpheus/io/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace morpheus {

std::string formatNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Shortest round-trip digits, fixed or scientific whichever is shorter (std::to_chars).
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  // to_chars writes exponents as printf does (1e-09, 1e+300); drop the '+' and leading zeros.
  const std::size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exp = s.substr(e + 1);
  const bool negative = exp[0] == '-';
  if (exp[0] == '-' || exp[0] == '+') exp.erase(0, 1);
  exp.erase(0, std::min(exp.find_first_not_of('0'), exp.size() - 1));
  return s.substr(0, e + 1) + (negative ? "-" : "") + exp;
}

namespace {

// The length of the valid UTF-8 sequence at text[i], or 0 when it is not one (overlong forms,
// surrogates and code points above U+10FFFF are invalid, as RFC 3629 says).
std::size_t utf8SequenceLength(const std::string& text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b0 = byte(i);
  if (b0 < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    n = 2;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    n = 3;
    if (b0 == 0xE0) lo = 0xA0;
    if (b0 == 0xED) hi = 0x9F;
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    n = 4;
    if (b0 == 0xF0) lo = 0x90;
    if (b0 == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return n;
}

// After a syntax error: the first tab in the indentation of the lines up to the error's line,
// since yaml-cpp reports a tab as "illegal map value" or the like (line and column 1-based).
std::optional<TextPosition> tabInIndentation(const std::string& text, int last_line) {
  int line = 1;
  std::size_t start = 0;
  while (start <= text.size() && line <= last_line) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    const std::size_t content = text.find_first_not_of(" \t", start);
    if (content < end && text[content] != '#' && text[content] != '\r') {
      const std::size_t tab = text.find('\t', start);
      if (tab < content) return TextPosition{line, static_cast<int>(tab - start) + 1, '\t'};
    }
    start = end + 1;
    ++line;
  }
  return std::nullopt;
}

}  // namespace

std::optional<TextPosition> firstInvalidUtf8(const std::string& text) {
  TextPosition pos;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8SequenceLength(text, i);
    if (n == 0) {
      pos.byte = static_cast<unsigned char>(text[i]);
      return pos;
    }
    if (text[i] == '\n') {
      ++pos.line;
      pos.column = 1;
    } else {
      ++pos.column;
    }
    i += n;
  }
  return std::nullopt;
}

std::string escapeInvalidUtf8(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8SequenceLength(text, i);
    if (n == 0) {
      out += fmt::format("\\x{:02X}", static_cast<unsigned char>(text[i]));
      ++i;
    } else {
      out.append(text, i, n);
      i += n;
    }
  }
  return out;
}

YAML::Node loadYamlFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path + ": not a regular file; expected a YAML file");
  }
  std::ifstream in(path);
  if (!in) {
    throw InputError(path + ": cannot open file (" + std::strerror(errno) + ")");
  }
  std::stringstream buffer;
  buffer << in.rdbuf();
  return loadYamlText(buffer.str(), path);
}

YAML::Node loadYamlText(const std::string& text, const std::string& path) {
  // yaml-cpp passes any bytes through; the outputs (summary.json) need UTF-8.
  if (const std::optional<TextPosition> bad = firstInvalidUtf8(text)) {
    throw InputError(path + ":" + std::to_string(bad->line) + ":" + std::to_string(bad->column) +
                     fmt::format(": the byte 0x{:02X} is not valid UTF-8; expected a UTF-8 text file "
                                 "(convert a Latin-1 file with: iconv -f latin1 -t utf-8)",
                                 bad->byte));
  }
  try {
    YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull()) {
      throw InputError(path + ":1:1: the file is empty; expected a YAML map of keys");
    }
    return root;
  } catch (const YAML::Exception& e) {
    if (const std::optional<TextPosition> tab = tabInIndentation(text, e.mark.line + 1)) {
      throw InputError(path + ":" + std::to_string(tab->line) + ":" + std::to_string(tab->column) +
                       ": a tab in the indentation; YAML indents with spaces only");
    }
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::string joinPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string locate(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  // A --set override of this path or of one of its parents.
  for (const auto& [p, arg] : src.overrides) {
    if (path == p || (path.size() > p.size() && path.compare(0, p.size(), p) == 0 &&
                      (path[p.size()] == '.' || path[p.size()] == '['))) {
      return "command line (" + arg + ")";
    }
  }
  // A value inside this one was set by --set (an error about the whole map or sequence, such as an
  // attitude that no longer joins): name that argument too, and only it when the node itself was
  // made by the override (a copy of an aliased map has no place in the file).
  std::string inner;
  for (const auto& [p, arg] : src.overrides) {
    if (!path.empty() && p.size() > path.size() && p.compare(0, path.size(), path) == 0 &&
        (p[path.size()] == '.' || p[path.size()] == '[')) {
      inner += (inner.empty() ? "" : ", ") + arg;
    }
  }
  const YAML::Mark mark = node.Mark();
  if (mark.is_null() || mark.line < 0) return inner.empty() ? src.file : "command line (" + inner + ")";
  const std::string at = src.file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  return inner.empty() ? at : at + " (with " + inner + ")";
}

void failAt(const YAML::Node& node, const std::string& path, const YamlSource& src,
            const std::string& message) {
  throw InputError(locate(node, path, src) + ": " + (path.empty() ? "" : "'" + path + "': ") +
                   message);
}

namespace {

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Sequence:
      return "a sequence of " + std::to_string(node.size());
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      return (node.Tag() == "!" ? "the quoted string \"" : "'") + node.Scalar() +
             (node.Tag() == "!" ? "\"" : "'");
    default:
      return "nothing";
  }
}

const YAML::Node& scalarOrFail(const YAML::Node& node, const std::string& path,
                               const YamlSource& src, const char* expected) {
  if (!node.IsScalar()) failAt(node, path, src, std::string("expected ") + expected + ", got " + describe(node));
  return node;
}

}  // namespace

double readNumber(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  scalarOrFail(node, path, src, "a finite number");
  if (node.Tag() == "!") {
    failAt(node, path, src, "expected a finite number, got " + describe(node));
  }
  const std::string& s = node.Scalar();
  // yaml-cpp accepts .nan/.inf; the simulator does not.
  double value = 0.0;
  try {
    value = node.as<double>();
  } catch (const YAML::Exception&) {
    failAt(node, path, src, "expected a finite number, got " + describe(node));
  }
  if (!std::isfinite(value)) {
    failAt(node, path, src, "expected a finite number, got '" + s + "'");
  }
  return value;
}

double readPositive(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  const double v = readNumber(node, path, src);
  if (!(v > 0.0)) failAt(node, path, src, "expected a number > 0, got " + node.Scalar());
  return v;
}

double readNonNegative(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  const double v = readNumber(node, path, src);
  if (!(v >= 0.0)) failAt(node, path, src, "expected a number >= 0, got " + node.Scalar());
  return v;
}

namespace {

// The scalar of an integer key with its sign and digits checked: decimal only.
const std::string& integerText(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  scalarOrFail(node, path, src, "an integer");
  if (node.Tag() == "!") failAt(node, path, src, "expected an integer, got " + describe(node));
  const std::string& s = node.Scalar();
  const std::size_t digits = (!s.empty() && (s[0] == '+' || s[0] == '-')) ? 1 : 0;
  const bool decimal = s.size() > digits && std::all_of(s.begin() + static_cast<long>(digits), s.end(),
                                                          [](char c) { return c >= '0' && c <= '9'; });
  if (decimal) return s;
  if (s.size() > digits + 1 && s[digits] == '0' && std::isalpha(static_cast<unsigned char>(s[digits + 1]))) {
    failAt(node, path, src,
           "expected a decimal integer, got '" + s + "' (hexadecimal, octal and binary forms are not read)");
  }
  failAt(node, path, src, "expected an integer, got " + describe(node));
}

// Parse decimal digits into T; false on overflow.
template <typename T>
bool parseDecimal(const std::string& s, T& out) {
  const char* first = s.data() + (s[0] == '+' ? 1 : 0);
  const auto [ptr, ec] = std::from_chars(first, s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size();
}

}  // namespace

long long readInteger(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  const std::string& s = integerText(node, path, src);
  long long v = 0;
  if (!parseDecimal(s, v)) {
    failAt(node, path, src, "expected an integer in [-2^63, 2^63 - 1], got '" + s + "'");
  }
  return v;
}

std::uint64_t readUnsigned(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  const std::string& s = integerText(node, path, src);
  std::uint64_t v = 0;
  if (s[0] == '-' || !parseDecimal(s, v)) {
    failAt(node, path, src, "expected an integer in [0, 18446744073709551615], got '" + s + "'");
  }
  return v;
}

namespace {

// "expected a number in [lo, hi] unit", or "expected 0 or a number in ..." where 0 is accepted too.
std::string expectedIn(const char* what, const KeySpec& spec) {
  return std::string("expected ") + (spec.zero_allowed ? "0 or " : "") + what + " in " + rangeText(spec, false);
}

bool inRange(double v, const KeySpec& spec) {
  return (spec.zero_allowed && v == 0.0) || ((spec.lo_open ? v > spec.lo : v >= spec.lo) && v <= spec.hi);
}

}  // namespace

double readInRange(const YAML::Node& node, const std::string& path, const YamlSource& src, const KeySpec& spec) {
  const double v = readNumber(node, path, src);
  if (!inRange(v, spec)) failAt(node, path, src, expectedIn("a number", spec) + ", got " + node.Scalar());
  return v;
}

long long readIntegerInRange(const YAML::Node& node, const std::string& path, const YamlSource& src,
                             const KeySpec& spec) {
  const long long v = readInteger(node, path, src);
  if (!inRange(static_cast<double>(v), spec)) {
    failAt(node, path, src, expectedIn("an integer", spec) + ", got " + node.Scalar());
  }
  return v;
}

Eigen::VectorXd readVectorInRange(const YAML::Node& node, const std::string& path, const YamlSource& src,
                                  int n, const KeySpec& spec) {
  Eigen::VectorXd v = readVector(node, path, src, n);
  for (int i = 0; i < n; ++i) {
    if (!inRange(v[i], spec)) {
      failAt(node[i], path + "[" + std::to_string(i) + "]", src,
             expectedIn("a number", spec) + ", got " + node[i].Scalar());
    }
  }
  return v;
}

const KeySpec& keySpec(const std::vector<KeySpec>& table, const std::string& path) {
  for (const KeySpec& k : table) {
    if (path == k.path) return k;
  }
  throw std::logic_error("no schema entry for '" + path + "'");
}

namespace schema {

KeySpec number(std::string path, double lo, double hi, std::string unit, double def, std::string meaning) {
  KeySpec k;
  k.path = std::move(path);
  k.kind = KeySpec::Kind::kNumber;
  k.type = "number";
  k.lo = lo;
  k.hi = hi;
  k.unit = std::move(unit);
  k.default_text = formatNumber(def);
  k.meaning = std::move(meaning);
  return k;
}

KeySpec integer(std::string path, double lo, double hi, double def, std::string meaning) {
  KeySpec k = number(std::move(path), lo, hi, "", def, std::move(meaning));
  k.kind = KeySpec::Kind::kInteger;
  k.type = "integer";
  return k;
}

KeySpec vector(std::string path, std::string type, double lo, double hi, std::string unit, std::string def,
               std::string meaning) {
  KeySpec k = number(std::move(path), lo, hi, std::move(unit), 0.0, std::move(meaning));
  k.kind = KeySpec::Kind::kVector;
  k.type = std::move(type);
  k.default_text = std::move(def);
  return k;
}

KeySpec plain(KeySpec::Kind kind, std::string path, std::string type, std::string def, std::string meaning) {
  KeySpec k;
  k.path = std::move(path);
  k.kind = kind;
  k.type = std::move(type);
  k.default_text = std::move(def);
  k.meaning = std::move(meaning);
  return k;
}

KeySpec openBelow(KeySpec spec) {
  spec.lo_open = true;
  return spec;
}

KeySpec required(KeySpec spec, const char* when) {
  spec.default_text = when;
  return spec;
}

KeySpec note(KeySpec spec, std::string range_note) {
  spec.range_note = std::move(range_note);
  return spec;
}

KeySpec orZero(KeySpec spec) {
  spec.zero_allowed = true;
  return spec;
}

std::string vectorText(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + formatNumber(v[i]);
  return s + "]";
}

}  // namespace schema

std::string rangeText(const KeySpec& spec, bool with_zero) {
  if (!spec.range_note.empty()) return spec.range_note;
  if (!spec.hasRange()) return spec.unit;
  const std::string unit = spec.unit.empty() ? "" : " " + spec.unit;
  if (std::isinf(spec.lo) && std::isinf(spec.hi)) return "any finite" + unit;
  const auto bound = [&](double v) {
    if (spec.kind == KeySpec::Kind::kInteger && v >= 9.2e18) return std::string("2^64 - 1");
    return std::isinf(v) ? std::string("inf") : formatNumber(v);
  };
  return std::string(spec.zero_allowed && with_zero ? "0, or " : "") + (spec.lo_open || std::isinf(spec.lo) ? "(" : "[") +
         (std::isinf(spec.lo) ? "-inf" : bound(spec.lo)) +
         ", " + bound(spec.hi) + (std::isinf(spec.hi) ? ")" : "]") + unit;
}

namespace {

std::string escapeCell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string renderKeyTable(const std::vector<KeySpec>& table) {
  std::string out = "| key | type | range, unit | default | meaning |\n| --- | --- | --- | --- | --- |\n";
  for (const KeySpec& k : table) {
    out += "| `" + k.path + "` | " + escapeCell(k.type) + " | " + escapeCell(rangeText(k)) + " | " +
           escapeCell(k.default_text) + " | " + escapeCell(k.meaning) + " |\n";
  }
  return out;
}

std::optional<bool> boolWord(const YAML::Node& node) {
  if (!node.IsScalar() || node.Tag() == "!") return std::nullopt;  // "!": quoted, a string
  const std::string& s = node.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return true;
  if (s == "false" || s == "False" || s == "FALSE") return false;
  return std::nullopt;
}

bool readBool(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  scalarOrFail(node, path, src, "true or false");
  if (const std::optional<bool> b = boolWord(node)) return *b;
  failAt(node, path, src, "expected true or false, got " + describe(node));
}

std::string readString(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  scalarOrFail(node, path, src, "a string");
  return node.Scalar();
}

Eigen::VectorXd readVectorOneOf(const YAML::Node& node, const std::string& path,
                                const YamlSource& src, const std::vector<int>& sizes) {
  std::string expected;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    expected += (i == 0 ? "" : (i + 1 == sizes.size() ? " or " : ", ")) + std::to_string(sizes[i]);
  }
  expected = "a sequence of " + expected + " finite numbers";
  if (!node.IsSequence()) failAt(node, path, src, "expected " + expected + ", got " + describe(node));
  const int n = static_cast<int>(node.size());
  if (std::find(sizes.begin(), sizes.end(), n) == sizes.end()) {
    failAt(node, path, src, "expected " + expected + ", got " + describe(node));
  }
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) {
    v[i] = readNumber(node[i], path + "[" + std::to_string(i) + "]", src);
  }
  return v;
}

Eigen::VectorXd readVector(const YAML::Node& node, const std::string& path, const YamlSource& src,
                           int n) {
  return readVectorOneOf(node, path, src, {n});
}

Eigen::Vector3d readVec3(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  return readVector(node, path, src, 3);
}

Eigen::Matrix3d readMatrix3(const YAML::Node& node, const std::string& path,
                            const YamlSource& src) {
  const char* expected =
      "expected a 3x3 matrix [[a, b, c], [d, e, f], [g, h, i]] or a diagonal [a, b, c]";
  if (!node.IsSequence() || node.size() != 3) failAt(node, path, src, std::string(expected) + ", got " + describe(node));
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  if (node[0].IsScalar()) {
    m.diagonal() = readVec3(node, path, src);
    return m;
  }
  for (int r = 0; r < 3; ++r) {
    const std::string row_path = path + "[" + std::to_string(r) + "]";
    if (!node[r].IsSequence()) failAt(node[r], row_path, src, std::string(expected) + ", got " + describe(node[r]));
    m.row(r) = readVec3(node[r], row_path, src).transpose();
  }
  return m;
}

std::string readChoice(const YAML::Node& node, const std::string& path, const YamlSource& src,
                       const std::vector<std::string>& choices) {
  std::string list;
  for (std::size_t i = 0; i < choices.size(); ++i) list += (i ? ", " : "") + choices[i];
  if (!node.IsScalar()) failAt(node, path, src, "expected one of " + list + ", got " + describe(node));
  const std::string& s = node.Scalar();
  if (std::find(choices.begin(), choices.end(), s) != choices.end()) return s;
  const std::string near = nearest(s, choices);
  failAt(node, path, src,
         "expected one of " + list + ", got '" + s + "'" +
             (near.empty() ? "" : " (did you mean '" + near + "'?)"));
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, key.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = editDistance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

MapReader::MapReader(const YAML::Node& node, std::string path, const YamlSource& src)
    : node_(std::make_unique<YAML::Node>(node)), path_(std::move(path)), src_(src) {
  if (!node.IsMap()) {
    failAt(node, path_, src_, "expected a map of keys, got " + describe(node));
  }
  std::set<std::string> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) failAt(it->first, path_, src_, "expected a plain key, got " + describe(it->first));
    const std::string key = it->first.Scalar();
    if (key == "<<" && it->first.Tag() != "!") {  // unquoted: YAML 1.1's merge key
      failAt(it->first, joinPath(path_, key), src_,
             "merge keys ('<<') are not supported; write the keys out here (anchors and aliases of whole "
             "values, &name and *name, are supported)");
    }
    if (!seen.insert(key).second) {
      failAt(it->first, joinPath(path_, key), src_, "duplicate key");
    }
  }
}

MapReader::~MapReader() = default;

const YAML::Node& MapReader::node() const { return *node_; }

void MapReader::allow(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
}

bool MapReader::has(const std::string& key) {
  allow(key);
  const YAML::Node& n = *node_;
  return static_cast<bool>(n[key]);
}

YAML::Node MapReader::get(const std::string& key) {
  allow(key);
  const YAML::Node& n = *node_;
  return n[key];
}

YAML::Node MapReader::require(const std::string& key) {
  YAML::Node child = get(key);
  if (!child) failAt(*node_, path_, src_, "missing required key '" + key + "'");
  return child;
}

void MapReader::number(const std::string& key, double& out) {
  if (YAML::Node n = get(key)) out = readNumber(n, childPath(key), src_);
}
void MapReader::positive(const std::string& key, double& out) {
  if (YAML::Node n = get(key)) out = readPositive(n, childPath(key), src_);
}
void MapReader::nonNegative(const std::string& key, double& out) {
  if (YAML::Node n = get(key)) out = readNonNegative(n, childPath(key), src_);
}
void MapReader::boolean(const std::string& key, bool& out) {
  if (YAML::Node n = get(key)) out = readBool(n, childPath(key), src_);
}
void MapReader::vec3(const std::string& key, Eigen::Vector3d& out) {
  if (YAML::Node n = get(key)) out = readVec3(n, childPath(key), src_);
}

void MapReader::ranged(const std::string& key, double& out, const KeySpec& spec) {
  if (YAML::Node n = get(key)) out = readInRange(n, childPath(key), src_, spec);
}
void MapReader::ranged(const std::string& key, Eigen::Vector3d& out, const KeySpec& spec) {
  if (YAML::Node n = get(key)) out = readVectorInRange(n, childPath(key), src_, 3, spec);
}

void MapReader::finish() {
  const YAML::Node& n = *node_;
  for (auto it = n.begin(); it != n.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string list;
    for (std::size_t i = 0; i < known_.size(); ++i) list += (i ? ", " : "") + known_[i];
    const std::string near = nearest(key, known_);
    failAt(it->first, joinPath(path_, key), src_,
           "unknown key" + (near.empty() ? std::string() : " (did you mean '" + near + "'?)") +
               "; valid keys here: " + list);
  }
}

}  // namespace morpheus
