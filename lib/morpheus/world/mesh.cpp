// Triangle meshes loaded with assimp (docs/world.md "Meshes").
#include "morpheus/world/mesh.hpp"

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "morpheus/io/yaml_reader.hpp"

namespace morpheus {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& file, const std::string& reason) {
  throw InputError(where + ": mesh '" + file + "': " + reason);
}

// glTF is y-up: the meshes are written (x, y, z)_zup -> (x, z, -y)_gltf (docs/meshes.md), so a
// glTF point (xg, yg, zg) is (xg, -zg, yg) in z-up. Other formats (obj, stl, ply) are taken as z-up.
bool isGltf(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".gltf" || ext == ".glb";
}

Eigen::Matrix4d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out(r, c) = m[r][c];
  return out;
}

// Appends the triangles of every mesh below `node` (transforms accumulated from the root).
void collect(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& X_parent, TriangleMesh& out) {
  const Eigen::Matrix4d X = X_parent * toEigen(node.mTransformation);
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
  for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], X, out);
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

TriangleMesh loadMesh(const std::string& file, const std::string& where) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) fail(where, file, "file not found");
  if (!std::filesystem::is_regular_file(file, ec)) fail(where, file, "not a regular file");
  if (!std::ifstream(file, std::ios::binary).good()) fail(where, file, "cannot be read");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      file, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr)
    fail(where, file, std::string("not a mesh file assimp can read (") + importer.GetErrorString() + ")");
  TriangleMesh mesh;
  collect(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), mesh);
  if (mesh.triangles.empty()) fail(where, file, "no triangles (a mesh of points or lines, or an empty scene)");
  if (isGltf(file))
    for (Eigen::Vector3d& v : mesh.vertices) v = Eigen::Vector3d(v.x(), -v.z(), v.y());
  for (const Eigen::Vector3d& v : mesh.vertices)
    if (!v.allFinite()) fail(where, file, "a vertex is not finite");
  return mesh;
}

}  // namespace morpheus
