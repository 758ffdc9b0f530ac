// Guards around assimp for mesh loading (docs/world.md "Meshes"): every file a mesh pulls in is
// opened through GuardedIOSystem (a regular file, at most kMaxMeshFileBytes, read whole into
// memory: a FIFO, a device or a socket is refused, never opened), and a glTF file's JSON is
// checked before assimp (whose JSON parser and node import recurse) sees it.
#pragma once

#include <assimp/DefaultIOSystem.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace morpheus {

constexpr std::uint64_t kMaxMeshFileBytes = 512ull << 20;  // per file (the mesh and each file it references)
constexpr int kMaxMeshNodeDepth = 256;                       // node hierarchy depth (root = 1)
constexpr int kMaxGltfJsonNesting = 64;                      // arrays and objects in the glTF JSON

// Why `path` may not be read as mesh input ("" when it may): missing, not a regular file (the
// kind named), larger than kMaxMeshFileBytes. Symlinks are followed.
std::string meshFileProblem(const std::string& path);

// The bytes of a file that passes meshFileProblem (checked again on the open descriptor, opened
// non-blocking so that a file swapped for a FIFO cannot block). False with `problem` set otherwise.
bool readMeshFile(const std::string& path, std::vector<std::uint8_t>& bytes, std::string& problem);

// assimp's file system with every open checked. The files refused are listed in `refused`
// ("FILE: reason") so that the loader can name them even when assimp carries on without them.
// A file name's extension in lower case, with its dot (".obj"; "" without one).
std::string lowerExtension(const std::string& file);

class GuardedIOSystem : public Assimp::DefaultIOSystem {
 public:
  bool Exists(const char* file) const override;
  Assimp::IOStream* Open(const char* file, const char* mode = "rb") override;
  void Close(Assimp::IOStream* stream) override;
  std::vector<std::string> refused;
};

// A .gltf / .glb file's JSON checked for what would make assimp recurse without bound: nesting
// deeper than kMaxGltfJsonNesting, a node hierarchy deeper than kMaxMeshNodeDepth, a node with
// two parents (assimp would import it twice per path: exponential), a cycle. "" when fine.
std::string gltfStructureProblem(const std::vector<std::uint8_t>& file_bytes);

}  // namespace morpheus
