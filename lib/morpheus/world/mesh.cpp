// Triangle meshes loaded with assimp (docs/world.md "Meshes").
#include "morpheus/world/mesh.hpp"

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/BaseImporter.h>
#include <assimp/importerdesc.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>
#include <utility>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/world/mesh_guard.hpp"
#include "morpheus/world/obj_check.hpp"
#include "morpheus/world/ply_check.hpp"

namespace morpheus {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& file, const std::string& reason) {
  throw InputError(where + ": mesh '" + file + "': " + reason);
}

// glTF is y-up: the meshes are written (x, y, z)_zup -> (x, z, -y)_gltf (docs/meshes.md), so a
// glTF point (xg, yg, zg) is (xg, -zg, yg) in z-up. Other formats (obj, stl, ply) are taken as z-up.
bool isGltf(const std::string& file) {
  const std::string ext = lowerExtension(file);
  return ext == ".gltf" || ext == ".glb";
}

Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = m[r][c];
  return out;
}

// Appends the triangles of every mesh of the scene (transforms accumulated from the root),
// iteratively: the depth was bounded before (gltfStructureProblem, nodeDepthProblem), and no
// recursion here either way.
void collect(const aiScene& scene, TriangleMesh& out) {
  std::vector<std::pair<const aiNode*, Eigen::Matrix4d>> stack = {{scene.mRootNode, Eigen::Matrix4d::Identity()}};
  while (!stack.empty()) {
    const aiNode& node = *stack.back().first;
    const Eigen::Matrix4d X = stack.back().second * toEigen(node.mTransformation);
    stack.pop_back();
    for (unsigned k = 0; k < node.mNumMeshes; ++k) {
      const aiMesh& mesh = *scene.mMeshes[node.mMeshes[k]];
      const int base = static_cast<int>(out.vertices.size());
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
        const aiVector3D& p = mesh.mVertices[v];
        out.vertices.emplace_back((X * Eigen::Vector4d(p.x, p.y, p.z, 1.0)).head<3>());
      }
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        const aiFace& face = mesh.mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines are not surfaces
        out.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                                   base + static_cast<int>(face.mIndices[2]));
      }
    }
    for (unsigned c = node.mNumChildren; c-- > 0;) stack.emplace_back(node.mChildren[c], X);
  }
}

// The deepest node (root = 1) beyond kMaxMeshNodeDepth, as a reason; "" when within.
std::string nodeDepthProblem(const aiNode& root) {
  std::vector<std::pair<const aiNode*, int>> stack = {{&root, 1}};
  while (!stack.empty()) {
    const auto [node, depth] = stack.back();
    stack.pop_back();
    if (depth > kMaxMeshNodeDepth) return "the node hierarchy is deeper than " + std::to_string(kMaxMeshNodeDepth) + " levels";
    for (unsigned c = 0; c < node->mNumChildren; ++c) stack.emplace_back(node->mChildren[c], depth + 1);
  }
  return "";
}

// Only the formats the loader is documented for; the other importers are removed (a file with
// another extension would otherwise be tried by content against every format assimp knows).
bool supportedExtension(const std::string& file) {
  const std::string ext = lowerExtension(file);
  return ext == ".glb" || ext == ".gltf" || ext == ".obj" || ext == ".stl" || ext == ".ply";
}

void keepSupportedImporters(Assimp::Importer& importer) {
  std::vector<Assimp::BaseImporter*> drop;
  for (std::size_t i = 0; i < importer.GetImporterCount(); ++i) {
    const aiImporterDesc* d = importer.GetImporterInfo(i);
    const std::string ext = d->mFileExtensions, name = d->mName;
    const bool keep = ext == "obj" || ext == "stl" || ext == "ply" || name.rfind("glTF2", 0) == 0;
    if (!keep) drop.push_back(importer.GetImporter(i));
  }
  for (Assimp::BaseImporter* b : drop) {
    importer.UnregisterLoader(b);
    delete b;
  }
}

// Triangles with (numerically) zero area and repeats of a triangle (the same three points in the
// same cyclic order; the reversed triangle is the other side of a sheet and stays) removed, then
// the vertices no triangle uses. A triangle is degenerate when |(b - a) x (c - a)| <= 1e-12 l^2
// (l its longest edge): the sine of its largest angle is at rounding level.
void removeDegenerate(TriangleMesh& m) {
  std::map<std::array<double, 3>, int> canonical;  // a point -> its first vertex index
  std::vector<int> canon(m.vertices.size());
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3d& v = m.vertices[i];
    canon[i] = canonical.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, static_cast<int>(i)).first->second;
  }
  std::set<std::array<int, 3>> seen;
  std::vector<Eigen::Vector3i> kept;
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d &a = m.vertices[t[0]], &b = m.vertices[t[1]], &c = m.vertices[t[2]];
    const double l2 = std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()});
    if (!((b - a).cross(c - a).norm() > 1e-12 * l2)) {
      ++m.degenerate_removed;
      continue;
    }
    std::array<int, 3> key = {canon[t[0]], canon[t[1]], canon[t[2]]};
    std::rotate(key.begin(), std::min_element(key.begin(), key.end()), key.end());
    if (!seen.insert(key).second) {
      ++m.duplicate_removed;
      continue;
    }
    kept.push_back(t);
  }
  std::vector<int> renumber(m.vertices.size(), -1);
  std::vector<Eigen::Vector3d> used;
  for (Eigen::Vector3i& t : kept) {
    for (int k = 0; k < 3; ++k) {
      int& r = renumber[t[k]];
      if (r < 0) {
        r = static_cast<int>(used.size());
        used.push_back(m.vertices[t[k]]);
      }
      t[k] = r;
    }
  }
  m.vertices = std::move(used);
  m.triangles = std::move(kept);
}

}  // namespace

Eigen::Vector3d TriangleMesh::centroid() const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3d &a = vertices[t[0]], &b = vertices[t[1]], &c = vertices[t[2]];
    const double A = 0.5 * (b - a).cross(c - a).norm();
    sum += A * (a + b + c) / 3.0;
    area += A;
  }
  if (area > 0.0) return sum / area;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : vertices) mean += v;
  return vertices.empty() ? mean : Eigen::Vector3d(mean / static_cast<double>(vertices.size()));
}

namespace {

// The file itself checked (kind, size; a glTF's structure) before assimp opens it.
void checkMeshFile(const std::string& file, const std::string& where) {
  if (!supportedExtension(file)) {
    fail(where, file, "not a supported mesh format (the extension must be .glb, .gltf, .obj, .stl or .ply)");
  }
  std::vector<std::uint8_t> bytes;
  std::string problem;
  if (!readMeshFile(file, bytes, problem)) fail(where, file, problem);
  if (isGltf(file)) problem = gltfStructureProblem(bytes);
  if (lowerExtension(file) == ".ply") problem = plyStructureProblem(bytes);
  if (lowerExtension(file) == ".obj") problem = objProblem(bytes);
  if (!problem.empty()) fail(where, file, problem);
}

// The scene's triangles (every file the mesh pulls in read through GuardedIOSystem).
TriangleMesh importTriangles(const std::string& file, const std::string& where) {
  Assimp::Importer importer;
  keepSupportedImporters(importer);
  auto* io = new GuardedIOSystem;  // owned by the importer
  importer.SetIOHandler(io);
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_ValidateDataStructure);
  for (const std::string& r : io->refused) {
    if (r.rfind(file + ":", 0) != 0) fail(where, file, "a file it refers to cannot be used: " + r);
  }
  if (scene == nullptr || scene->mRootNode == nullptr)
    fail(where, file, std::string("not a mesh file assimp can read (") + importer.GetErrorString() + ")");
  const std::string deep = nodeDepthProblem(*scene->mRootNode);
  if (!deep.empty()) fail(where, file, deep);
  TriangleMesh mesh;
  collect(*scene, mesh);
  return mesh;
}

}  // namespace

TriangleMesh loadMesh(const std::string& file, const std::string& where) {
  checkMeshFile(file, where);
  TriangleMesh mesh = importTriangles(file, where);
  if (mesh.triangles.empty()) fail(where, file, "no triangles (a mesh of points or lines, or an empty scene)");
  if (isGltf(file))
    for (Eigen::Vector3d& v : mesh.vertices) v = Eigen::Vector3d(v.x(), -v.z(), v.y());
  for (const Eigen::Vector3d& v : mesh.vertices)
    if (!v.allFinite()) fail(where, file, "a vertex is not finite");
  removeDegenerate(mesh);
  if (mesh.triangles.empty()) {
    fail(where, file, "no triangle with a non-zero area (" + std::to_string(mesh.degenerate_removed) +
                          " degenerate triangles: every vertex of each on one line)");
  }
  return mesh;
}

}  // namespace morpheus
