// Strict YAML reading: every user error names file:line:column and the expected form.
//
// yaml-cpp accepts duplicate keys silently and throws position-less errors for missing keys,
// so every map is read through MapReader, which scans its keys once (duplicates, unknown keys
// with a "did you mean" suggestion) and reports missing values at the parent's position.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace morpheus {

// A user input error (command line, scenario, vehicle or mesh file). Maps to exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a YAML tree came from: the file it was read from, and the paths that `--set` replaced
// (dotted path -> the original "--set PATH=VALUE" text), so errors in those name the argument.
struct YamlSource {
  std::string file;
  std::map<std::string, std::string> overrides;
};

// Parse a YAML file; syntax errors become InputError with file:line:column.
YAML::Node loadYamlFile(const std::string& path);
// Parse YAML text; errors name `name` as the file (name:line:column).
YAML::Node loadYamlText(const std::string& text, const std::string& name);

// Join a dotted path ("" + "mass" -> "mass", "vehicle" + "mass" -> "vehicle.mass").
std::string joinPath(const std::string& parent, const std::string& key);

// The location of a node for messages: "file:line:col" (1-based), or the --set argument.
std::string locate(const YAML::Node& node, const std::string& path, const YamlSource& src);

// Shortest round-trip decimal text of a number, for messages: 1000, 0.001, 1e-9, 1e+300 -> 1e300.
std::string formatNumber(double v);

// The position (1-based line and column, in characters) of the first byte of `text` that is not
// part of a valid UTF-8 sequence, or nullopt when all of it is UTF-8.
struct TextPosition {
  int line = 1, column = 1;
  unsigned char byte = 0;
};
std::optional<TextPosition> firstInvalidUtf8(const std::string& text);
// The text with every byte that is not part of valid UTF-8 written as \xNN (for messages).
std::string escapeInvalidUtf8(const std::string& text);

// One key of the scenario or vehicle schema: the single source of the README's key tables and
// of the ranges the readers check (readInRange), so that the documentation cannot drift.
struct KeySpec {
  enum class Kind { kNumber, kInteger, kBool, kString, kChoice, kVector, kMatrix, kList, kMap };
  std::string path;  // dotted key path as written in a file ("rotor.time_constant")
  Kind kind = Kind::kNumber;
  std::string type;  // the YAML form, for the table ("number", "[3] numbers", ...)
  // Closed range [lo, hi] (lo excluded when lo_open) of a number, an integer, every element of a
  // vector, or the principal moments of a matrix.
  double lo = -INFINITY, hi = INFINITY;
  bool lo_open = false;
  bool zero_allowed = false;  // 0 is accepted too, outside [lo, hi] ("0: none")
  std::string unit;          // SI unit ("" for none)
  std::string default_text;  // the default, as YAML where the key has a value ("[0, 0, -9.81]")
  std::string meaning;
  std::string range_note;    // shown instead of the numeric range ("[-pi, pi]") when not empty
  bool hasRange() const {
    return kind == Kind::kNumber || kind == Kind::kInteger || kind == Kind::kVector || kind == Kind::kMatrix;
  }
};

// Builders of schema entries (the tables in scenario.cpp and vehicle.cpp).
namespace schema {
KeySpec number(std::string path, double lo, double hi, std::string unit, double def, std::string meaning);
KeySpec integer(std::string path, double lo, double hi, double def, std::string meaning);
// Every element of the vector (or of each row, for a list of vectors) within [lo, hi].
KeySpec vector(std::string path, std::string type, double lo, double hi, std::string unit, std::string def,
               std::string meaning);
// A key without a numeric range (bool, string, choice, list, map).
KeySpec plain(KeySpec::Kind kind, std::string path, std::string type, std::string def, std::string meaning);
KeySpec openBelow(KeySpec spec);                      // lo excluded
KeySpec note(KeySpec spec, std::string range_note);  // a range text in words
KeySpec orZero(KeySpec spec);                        // 0 accepted besides the range
KeySpec required(KeySpec spec, const char* when = "required");  // no default: the default column says `when`
std::string vectorText(const double* v, int n);       // "[0, 0, -9.81]"
}  // namespace schema

// The spec of `path` in `table`; std::logic_error when absent (a programming error).
const KeySpec& keySpec(const std::vector<KeySpec>& table, const std::string& path);
// A table built on the fly would leave the returned reference dangling: only a table that
// outlives the call (the static scenarioKeys() / vehicleKeys()) may be searched.
const KeySpec& keySpec(std::vector<KeySpec>&& table, const std::string& path) = delete;
// "[1e-9, 1000] s", "(0, 1e6] Hz", "any finite m" ...
std::string rangeText(const KeySpec& spec, bool with_zero = true);  // with_zero: "0, or " first where 0 is accepted
// The markdown table: | key | type | range, unit | default | meaning |.
std::string renderKeyTable(const std::vector<KeySpec>& table);

// Typed scalar and vector readers. `path` is the dotted key path used in messages.
double readNumber(const YAML::Node& node, const std::string& path, const YamlSource& src);
double readPositive(const YAML::Node& node, const std::string& path, const YamlSource& src);
double readNonNegative(const YAML::Node& node, const std::string& path, const YamlSource& src);
// Integers are decimal (an optional sign and digits; 010 is 10, as a real number would be): the
// YAML 1.1 octal (010 = 8) and hexadecimal (0x10) forms that yaml-cpp reads are rejected.
long long readInteger(const YAML::Node& node, const std::string& path, const YamlSource& src);
std::uint64_t readUnsigned(const YAML::Node& node, const std::string& path, const YamlSource& src);
// A number or an integer within spec's range (an InputError naming the range and unit otherwise).
double readInRange(const YAML::Node& node, const std::string& path, const YamlSource& src, const KeySpec& spec);
long long readIntegerInRange(const YAML::Node& node, const std::string& path, const YamlSource& src,
                             const KeySpec& spec);
// A sequence of exactly n numbers, each within spec's range.
Eigen::VectorXd readVectorInRange(const YAML::Node& node, const std::string& path, const YamlSource& src,
                                  int n, const KeySpec& spec);
bool readBool(const YAML::Node& node, const std::string& path, const YamlSource& src);
// The value of an unquoted YAML boolean word (true/True/TRUE, false/False/FALSE), else nullopt.
std::optional<bool> boolWord(const YAML::Node& node);
std::string readString(const YAML::Node& node, const std::string& path, const YamlSource& src);
// A sequence of exactly n finite numbers.
Eigen::VectorXd readVector(const YAML::Node& node, const std::string& path, const YamlSource& src,
                           int n);
// A sequence of finite numbers whose length is one of `sizes`.
Eigen::VectorXd readVectorOneOf(const YAML::Node& node, const std::string& path,
                                const YamlSource& src, const std::vector<int>& sizes);
Eigen::Vector3d readVec3(const YAML::Node& node, const std::string& path, const YamlSource& src);
// A 3x3 matrix as [[a,b,c],[d,e,f],[g,h,i]] (row-major), or [a, b, c] for a diagonal.
Eigen::Matrix3d readMatrix3(const YAML::Node& node, const std::string& path,
                            const YamlSource& src);
// One of a fixed set of strings.
std::string readChoice(const YAML::Node& node, const std::string& path, const YamlSource& src,
                       const std::vector<std::string>& choices);

[[noreturn]] void failAt(const YAML::Node& node, const std::string& path, const YamlSource& src,
                         const std::string& message);

// Reads one YAML map strictly. Construction checks that the node is a map and has no duplicate
// keys; finish() reports any key that no get/has call asked for.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const YamlSource& src);
  ~MapReader();
  MapReader(const MapReader&) = delete;
  MapReader& operator=(const MapReader&) = delete;

  bool has(const std::string& key);
  // The child node; marks the key as known. Returns an undefined node when absent.
  YAML::Node get(const std::string& key);
  // The child node, or an InputError at this map's position naming the missing key.
  YAML::Node require(const std::string& key);
  // Mark a key as known without reading it.
  void allow(const std::string& key);

  void number(const std::string& key, double& out);
  void positive(const std::string& key, double& out);
  void nonNegative(const std::string& key, double& out);
  void boolean(const std::string& key, bool& out);
  void vec3(const std::string& key, Eigen::Vector3d& out);
  // The key's value within spec's range, when the key is present.
  void ranged(const std::string& key, double& out, const KeySpec& spec);
  void ranged(const std::string& key, Eigen::Vector3d& out, const KeySpec& spec);

  const std::string& path() const { return path_; }
  std::string childPath(const std::string& key) const { return joinPath(path_, key); }
  const YamlSource& source() const { return src_; }
  const YAML::Node& node() const;

  // Unknown keys -> InputError with a suggestion from the known keys.
  void finish();

 private:
  std::unique_ptr<YAML::Node> node_;
  std::string path_;
  const YamlSource& src_;
  std::vector<std::string> known_;
};

// Edit distance, for "did you mean" suggestions.
std::size_t editDistance(const std::string& a, const std::string& b);
// The candidate nearest to `key`, or "" when none is close.
std::string nearest(const std::string& key, const std::vector<std::string>& candidates);

}  // namespace morpheus
