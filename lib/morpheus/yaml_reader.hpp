// Strict YAML reading: every user error names file:line:column and the expected form.
//
// yaml-cpp accepts duplicate keys silently and throws position-less errors for missing keys,
// so every map is read through MapReader, which scans its keys once (duplicates, unknown keys
// with a "did you mean" suggestion) and reports missing values at the parent's position.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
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

// Join a dotted path ("" + "mass" -> "mass", "vehicle" + "mass" -> "vehicle.mass").
std::string joinPath(const std::string& parent, const std::string& key);

// The location of a node for messages: "file:line:col" (1-based), or the --set argument.
std::string locate(const YAML::Node& node, const std::string& path, const YamlSource& src);

// Typed scalar and vector readers. `path` is the dotted key path used in messages.
double readNumber(const YAML::Node& node, const std::string& path, const YamlSource& src);
double readPositive(const YAML::Node& node, const std::string& path, const YamlSource& src);
double readNonNegative(const YAML::Node& node, const std::string& path, const YamlSource& src);
long long readInteger(const YAML::Node& node, const std::string& path, const YamlSource& src);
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
