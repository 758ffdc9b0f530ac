#include "morpheus/world/mesh_guard.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <assimp/MemoryIOWrapper.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

namespace morpheus {

namespace {

const char* kindOf(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string statProblem(const struct stat& st) {
  if (!S_ISREG(st.st_mode)) return std::string("not a regular file (") + kindOf(st.st_mode) + ")";
  if (static_cast<std::uint64_t>(st.st_size) > kMaxMeshFileBytes) {
    return "larger than the limit of " + std::to_string(kMaxMeshFileBytes >> 20) + " MiB (" +
           std::to_string(st.st_size) + " bytes)";
  }
  return "";
}

}  // namespace

std::string meshFileProblem(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return errno == ENOENT ? "file not found" : std::string("cannot be read (") + std::strerror(errno) + ")";
  return statProblem(st);
}

bool readMeshFile(const std::string& path, std::vector<std::uint8_t>& bytes, std::string& problem) {
  problem = meshFileProblem(path);
  if (!problem.empty()) return false;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) {
    problem = std::string("cannot be read (") + std::strerror(errno) + ")";
    return false;
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !(problem = statProblem(st)).empty()) {
    if (problem.empty()) problem = "cannot be read";
    ::close(fd);
    return false;
  }
  bytes.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  bytes.resize(got);  // a file that shrank while read: what was there
  return true;
}

std::string lowerExtension(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool GuardedIOSystem::Exists(const char* file) const {
  struct stat st {};
  return file != nullptr && ::stat(file, &st) == 0;
}

Assimp::IOStream* GuardedIOSystem::Open(const char* file, const char* mode) {
  if (file == nullptr) return nullptr;
  if (mode == nullptr || std::strchr(mode, 'w') || std::strchr(mode, 'a') || std::strchr(mode, '+')) {
    refused.push_back(std::string(file) + ": opened for writing (the loader only reads)");
    return nullptr;
  }
  // A file that is not there is assimp's to judge (an OBJ's missing mtllib is only a warning; a
  // missing glTF buffer is assimp's error): nothing to refuse.
  struct stat st {};
  if (::stat(file, &st) != 0 && errno == ENOENT) return nullptr;
  std::vector<std::uint8_t> bytes;
  std::string problem;
  if (!readMeshFile(file, bytes, problem)) {
    refused.push_back(std::string(file) + ": " + problem);
    return nullptr;
  }
  // An OBJ's material library is checked like every file (above) but not given to assimp: the
  // world uses geometry only, and assimp 5.2's MTL reader crashed on malformed bytes (fuzz_mesh).
  // Not found, assimp goes on without materials, as for a missing mtllib.
  if (lowerExtension(file) == ".mtl") return nullptr;
  std::unique_ptr<std::uint8_t[]> owned(new std::uint8_t[bytes.empty() ? 1 : bytes.size()]);
  if (!bytes.empty()) std::memcpy(owned.get(), bytes.data(), bytes.size());
  return new Assimp::MemoryIOStream(owned.release(), bytes.size(), true);
}

void GuardedIOSystem::Close(Assimp::IOStream* stream) { delete stream; }

// ---- glTF structure ------------------------------------------------------------------------

namespace {

std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | static_cast<std::uint32_t>(b[at + 1]) << 8 |
         static_cast<std::uint32_t>(b[at + 2]) << 16 | static_cast<std::uint32_t>(b[at + 3]) << 24;
}

// The JSON text of a .gltf (the whole file) or a GLB (its first chunk); false if a GLB's header
// or first chunk is malformed.
bool gltfJsonText(const std::vector<std::uint8_t>& b, std::string& json, std::string& problem) {
  if (b.size() < 4 || std::memcmp(b.data(), "glTF", 4) != 0) {
    json.assign(b.begin(), b.end());
    return true;
  }
  if (b.size() < 20) {
    problem = "not a mesh file: a GLB shorter than its 12-byte header and first chunk header";
    return false;
  }
  const std::uint32_t chunk_length = le32(b, 12), chunk_type = le32(b, 16);
  if (chunk_type != 0x4E4F534Au || chunk_length > b.size() - 20) {
    problem = "not a mesh file: a GLB whose first chunk is not a JSON chunk within the file";
    return false;
  }
  json.assign(b.begin() + 20, b.begin() + 20 + chunk_length);
  return true;
}

// The deepest nesting of arrays and objects (outside strings).
int jsonNesting(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// Every node's children (indices that are not nodes are left to assimp to report).
std::vector<std::vector<std::size_t>> nodeChildren(const nlohmann::json& nodes) {
  std::vector<std::vector<std::size_t>> children(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (!nodes[i].is_object() || !nodes[i].contains("children") || !nodes[i]["children"].is_array()) continue;
    for (const nlohmann::json& c : nodes[i]["children"]) {
      if (c.is_number_unsigned() && c.get<std::uint64_t>() < nodes.size()) children[i].push_back(c.get<std::size_t>());
    }
  }
  return children;
}

std::string nodeGraphProblem(const nlohmann::json& nodes) {
  const std::vector<std::vector<std::size_t>> children = nodeChildren(nodes);
  std::vector<int> parents(nodes.size(), 0), depth(nodes.size(), 0);
  for (std::size_t i = 0; i < children.size(); ++i) {
    for (const std::size_t c : children[i]) {
      if (++parents[c] > 1 || c == i) {
        return "node " + std::to_string(c) + " has two parents (or is its own child): a glTF node hierarchy must be a tree";
      }
    }
  }
  std::vector<std::size_t> stack;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (parents[i] == 0) {
      depth[i] = 1;
      stack.push_back(i);
    }
  }
  std::size_t reached = stack.size();
  while (!stack.empty()) {
    const std::size_t n = stack.back();
    stack.pop_back();
    if (depth[n] > kMaxMeshNodeDepth) {
      return "the node hierarchy is deeper than " + std::to_string(kMaxMeshNodeDepth) + " levels (node " +
             std::to_string(n) + " is at depth " + std::to_string(depth[n]) + ")";
    }
    for (const std::size_t c : children[n]) {
      depth[c] = depth[n] + 1;
      stack.push_back(c);
      ++reached;
    }
  }
  if (reached != nodes.size()) return "the node hierarchy has a cycle (a node is its own ancestor)";
  return "";
}

}  // namespace

std::string gltfStructureProblem(const std::vector<std::uint8_t>& file_bytes) {
  std::string json, problem;
  if (!gltfJsonText(file_bytes, json, problem)) return problem;
  const int nesting = jsonNesting(json);
  if (nesting > kMaxGltfJsonNesting) {
    return "the glTF JSON nests " + std::to_string(nesting) + " levels of arrays and objects (at most " +
           std::to_string(kMaxGltfJsonNesting) + ")";
  }
  const nlohmann::json j = nlohmann::json::parse(json, nullptr, false);
  if (j.is_discarded()) return "not a mesh file: the glTF JSON is not valid JSON";
  if (!j.is_object()) return "not a mesh file: the glTF JSON is not an object";
  const auto nodes = j.find("nodes");
  if (nodes == j.end() || !nodes->is_array()) return "";
  const std::string graph = nodeGraphProblem(*nodes);
  return graph.empty() ? "" : "glTF: " + graph;
}

}  // namespace morpheus
