// Triangle meshes loaded with assimp (CONTRACT: interface fixed by the session lead).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace morpheus {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;     // m, in the mesh's own frame (z up, as the file has it
                                             // after the glTF y-up to z-up conversion, docs/world.md)
  std::vector<Eigen::Vector3i> triangles;    // vertex indices, counter-clockwise seen from outside
  Eigen::Vector3d centroid() const;          // area-weighted centroid of the surface
};

// Load every triangle of every mesh of a file (assimp: Triangulate | JoinIdenticalVertices |
// ValidateDataStructure; node transforms applied). Throws InputError "<where>: mesh '<file>':
// <reason>" when the file is missing, unreadable, not a mesh, or has no triangles.
TriangleMesh loadMesh(const std::string& file, const std::string& where);

}  // namespace morpheus
