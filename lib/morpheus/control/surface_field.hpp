// The smoothed normal of a triangle surface, for `surface_normal` attitudes on a mesh
// (docs/world.md "Mesh surfaces for surface_normal").
//
//   N(p) = sum_i a_i w(|p - x_i|^2) n_i,   w(s) = (1 - s / R^2)^3 for s < R^2, else 0,
//
// a kernel-weighted mean of the surface's outward unit normals within the reach R of p, where
// (x_i, a_i, n_i) are quadrature points of the triangles: each triangle is cut into m^2 congruent
// sub-triangles (m = ceil(longest edge / (R / 8))), x_i a sub-triangle's centroid, a_i its area,
// n_i its triangle's normal (counter-clockwise seen from outside: outward). It is the midpoint
// rule for the integral of w n over the surface, so it depends on the surface, not on how it is
// cut into triangles: on a flat face N is that face's normal exactly; on a sphere or a cylinder
// (ends beyond reach) the integral lies along the inward radial direction by the shape's mirror
// symmetries, so the mesh of one differs from the analytic normal only by its tessellation
// (tests/test_surface_field.cpp derives the bound). At a sharp edge N turns from one face's normal
// to the other's over the ball of radius R, continuously.
//
// Continuity: w is C2 in s (w, w', w'' vanish at s = R^2) and a polynomial inside, so N is C2 in p
// and R_WD, w_D, w_D' built from it along a C2 path are continuous. The time derivatives follow
// from s = y.y, y = p - x_i: s' = 2 y.v, s'' = 2 (v.v + y.a); N' = sum a w'(s) s' n,
// N'' = sum a (w''(s) s'^2 + w'(s) s'') n.
//
// The points are kept in a uniform grid of cells of size R, sorted by cell; a sample visits the
// 27 cells around p (nine runs of three consecutive cells). No allocation in sample().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace morpheus {

class SurfaceField {
 public:
  struct Sample {
    Eigen::Vector3d N = Eigen::Vector3d::Zero();    // sum a w n (m^2): along the outward normal
    Eigen::Vector3d dN = Eigen::Vector3d::Zero();   // N' (m^2/s)
    Eigen::Vector3d ddN = Eigen::Vector3d::Zero();  // N'' (m^2/s^2)
    double weight = 0.0;   // sum a w (m^2): |N| <= weight, equal on a flat face
    double facing = 0.0;   // sum a w (p - x).n (m^3): > 0 when p is on the faces' outward side
  };

  // The triangles of vertices_W (placed in W), only those whose bounding box comes within reach
  // of `region` (the part of W the path visits). Throws std::invalid_argument when reach is not
  // positive or the grid or the point count would be too large (the message says which).
  SurfaceField(const std::vector<Eigen::Vector3d>& vertices_W, const std::vector<Eigen::Vector3i>& triangles,
               double reach, const Eigen::AlignedBox3d& region);

  // N and its first two time derivatives at p moving with velocity v and acceleration a (W).
  Sample sample(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& a) const;

  double reach() const { return R_; }
  std::size_t points() const { return x_.size(); }
  // The longest sub-triangle edge of the quadrature (m), for error bounds.
  double longestSubEdge() const { return sub_edge_; }

 private:
  static constexpr int kBits = 21;  // per axis in a cell key
  std::uint64_t cellKey(long long ix, long long iy, long long iz) const;
  void addTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);
  void accumulate(std::size_t i, const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& a,
                  Sample& s) const;

  double R_ = 1.0;
  double sub_edge_ = 0.0;
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();  // the grid's corner (m)
  std::vector<std::uint64_t> keys_;                   // per point, sorted
  std::vector<Eigen::Vector3d> x_, n_;                // per point: position (m), outward normal
  std::vector<double> a_;                             // per point: area (m^2)
};

}  // namespace morpheus
