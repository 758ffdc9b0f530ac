// Triangle meshes of the analytic primitives for the export (a viewer's picture of them; the
// simulation uses the exact shapes): in the primitive's own frame O, z up, counter-clockwise seen
// from outside. Vertices are split at creases, so per-vertex normals give sharp edges.
#pragma once

#include "morpheus/world/mesh.hpp"
#include "morpheus/world/world.hpp"

namespace morpheus {

// A plane is a finite square of half-size `plane_half_size` (m) on z_O = 0, centred on O's origin.
TriangleMesh primitiveMesh(const Primitive& p, double plane_half_size);

// Area-weighted vertex normals (unit; +z for a vertex of no triangle), per vertex index.
std::vector<Eigen::Vector3d> vertexNormals(const TriangleMesh& m);

}  // namespace morpheus
