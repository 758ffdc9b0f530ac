#include "morpheus/export/shapes.hpp"

#include <cmath>

namespace morpheus {

namespace {

constexpr int kSegments = 48;  // around a cylinder or sphere
constexpr int kRings = 24;     // pole to pole on a sphere

// A planar quad a, b, c, d (counter-clockwise seen from outside) with its own 4 vertices.
void quad(TriangleMesh& m, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
          const Eigen::Vector3d& d) {
  const int base = static_cast<int>(m.vertices.size());
  for (const auto& v : {a, b, c, d}) m.vertices.push_back(v);
  m.triangles.emplace_back(base, base + 1, base + 2);
  m.triangles.emplace_back(base, base + 2, base + 3);
}

TriangleMesh box(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = 0.5 * size;
  for (int axis = 0; axis < 3; ++axis) {
    for (double s : {-1.0, 1.0}) {
      // The face normal n = s e_axis; u, v span the face with u x v = n.
      Eigen::Vector3d n = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
      n[axis] = s;
      u[(axis + 1) % 3] = 1.0;
      v = n.cross(u);
      const Eigen::Vector3d c = n.cwiseProduct(h);
      const Eigen::Vector3d du = u.cwiseProduct(h), dv = v.cwiseProduct(h);
      quad(m, c - du - dv, c + du - dv, c + du + dv, c - du + dv);
    }
  }
  return m;
}

Eigen::Vector3d ring(double r, double z, int j) {
  const double phi = 2.0 * M_PI * j / kSegments;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

TriangleMesh cylinder(double r, double length) {
  TriangleMesh m;
  const double h = 0.5 * length;
  for (int j = 0; j < kSegments; ++j) {  // side: shared vertices, smooth normals
    m.vertices.push_back(ring(r, -h, j));
    m.vertices.push_back(ring(r, h, j));
  }
  for (int j = 0; j < kSegments; ++j) {
    const int a = 2 * j, b = 2 * ((j + 1) % kSegments);
    m.triangles.emplace_back(a, b, b + 1);
    m.triangles.emplace_back(a, b + 1, a + 1);
  }
  for (double s : {-1.0, 1.0}) {  // caps: their own vertices, flat normals
    const int centre = static_cast<int>(m.vertices.size());
    m.vertices.emplace_back(0.0, 0.0, s * h);
    for (int j = 0; j < kSegments; ++j) m.vertices.push_back(ring(r, s * h, j));
    for (int j = 0; j < kSegments; ++j) {
      const int a = centre + 1 + j, b = centre + 1 + (j + 1) % kSegments;
      if (s > 0) m.triangles.emplace_back(centre, a, b);
      else m.triangles.emplace_back(centre, b, a);
    }
  }
  return m;
}

TriangleMesh sphere(double r) {
  TriangleMesh m;
  m.vertices.emplace_back(0.0, 0.0, -r);  // south pole, 0
  for (int k = 1; k < kRings; ++k) {
    const double theta = M_PI * k / kRings;  // from the south pole
    for (int j = 0; j < kSegments; ++j) m.vertices.push_back(ring(r * std::sin(theta), -r * std::cos(theta), j));
  }
  const int north = static_cast<int>(m.vertices.size());
  m.vertices.emplace_back(0.0, 0.0, r);
  auto at = [](int k, int j) { return 1 + (k - 1) * kSegments + (j % kSegments); };
  for (int j = 0; j < kSegments; ++j) {
    m.triangles.emplace_back(0, at(1, j + 1), at(1, j));
    m.triangles.emplace_back(north, at(kRings - 1, j), at(kRings - 1, j + 1));
    for (int k = 1; k + 1 < kRings; ++k) {
      m.triangles.emplace_back(at(k, j), at(k, j + 1), at(k + 1, j + 1));
      m.triangles.emplace_back(at(k, j), at(k + 1, j + 1), at(k + 1, j));
    }
  }
  return m;
}

}  // namespace

TriangleMesh primitiveMesh(const Primitive& p, double plane_half_size) {
  switch (p.kind) {
    case Primitive::Kind::kPlane: {
      TriangleMesh m;
      const double L = plane_half_size;
      quad(m, {-L, -L, 0.0}, {L, -L, 0.0}, {L, L, 0.0}, {-L, L, 0.0});
      return m;
    }
    case Primitive::Kind::kBox:
      return box(p.size);
    case Primitive::Kind::kCylinder:
      return cylinder(p.radius, p.length);
    case Primitive::Kind::kSphere:
      return sphere(p.radius);
  }
  return {};
}

std::vector<Eigen::Vector3d> vertexNormals(const TriangleMesh& m) {
  std::vector<Eigen::Vector3d> n(m.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d w = (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]);
    for (int c = 0; c < 3; ++c) n[t[c]] += w;  // |w| = twice the area: area-weighted
  }
  for (auto& v : n) v = v.norm() > 0.0 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::UnitZ();
  return n;
}

}  // namespace morpheus
