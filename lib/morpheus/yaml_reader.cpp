#include "morpheus/yaml_reader.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace morpheus {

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
  try {
    YAML::Node root = YAML::Load(buffer.str());
    if (!root.IsDefined() || root.IsNull()) {
      throw InputError(path + ":1:1: the file is empty; expected a YAML map of keys");
    }
    return root;
  } catch (const YAML::Exception& e) {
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
  const YAML::Mark mark = node.Mark();
  if (mark.is_null() || mark.line < 0) return src.file;
  return src.file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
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

long long readInteger(const YAML::Node& node, const std::string& path, const YamlSource& src) {
  scalarOrFail(node, path, src, "an integer");
  if (node.Tag() == "!") failAt(node, path, src, "expected an integer, got " + describe(node));
  try {
    return node.as<long long>();
  } catch (const YAML::Exception&) {
    failAt(node, path, src, "expected an integer, got " + describe(node));
  }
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
