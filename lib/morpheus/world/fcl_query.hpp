// Allocation-free FCL distance queries (internal to world/; docs/world.md "Allocation").
//
// fcl::distance(CollisionObject...) allocates on every mesh-shape call in FCL 0.7 (the shape's
// bounding volume is fitted through Shape::getBoundVertices, which returns a std::vector) and the
// libccd GJK solver allocates its shape objects per call. Here the mesh-shape traversal node is
// set up by hand with the shape's OBBRSS fitted once (in the shape's frame) and only moved per
// query, and the solver is FCL's own GJK (GJKSolver_indep), which works on the stack.
#pragma once

#include <fcl/fcl.h>
#include <fcl/narrowphase/detail/traversal/collision_node.h>
#include <fcl/narrowphase/detail/traversal/traversal_recurse.h>

namespace morpheus::fclq {

using Solver = fcl::detail::GJKSolver_indep<double>;

// The OBBRSS `bv_P` (fitted in a frame P) expressed in W, for P posed by X_WP.
inline fcl::OBBRSSd placeBv(const fcl::OBBRSSd& bv_P, const fcl::Transform3d& X_WP) {
  fcl::OBBRSSd out = bv_P;
  out.obb.axis = X_WP.linear() * bv_P.obb.axis;
  out.obb.To = X_WP * bv_P.obb.To;
  out.rss.axis = X_WP.linear() * bv_P.rss.axis;
  out.rss.To = X_WP * bv_P.rss.To;
  return out;
}

// GJK's convergence tolerance (m): FCL's default 1e-6 left distances up to 2e-6 m above the truth
// (the GJK distance converges from above); 1e-9 costs no measurable time here.
constexpr double kGjkTolerance = 1e-9;

inline Solver solver() {
  Solver s;
  s.gjk_tolerance = kGjkTolerance;
  return s;
}

inline fcl::DistanceRequestd request() {
  fcl::DistanceRequestd req;
  req.distance_tolerance = kGjkTolerance;  // becomes the solver's gjk_tolerance in fcl::distance
  req.enable_nearest_points = true;
  req.gjk_solver_type = fcl::GST_INDEP;
  return req;
}

// Distance from a mesh (posed X_WO) to a shape (posed X_WP, local bounding volume bv_P), folded
// into `result` (which may be seeded with an upper bound: the traversal then prunes every
// bounding volume farther than it, and `result` changes only where something is nearer).
// nearest_points[0] is on the mesh, [1] on the shape, in W; result.b1 is the triangle.
// Intersection: min_distance -1 (FCL's unsigned convention).
template <typename Shape>
void meshShapeDistance(const fcl::BVHModel<fcl::OBBRSSd>& mesh, const fcl::Transform3d& X_WO, const Shape& shape,
                       const fcl::OBBRSSd& bv_P, const fcl::Transform3d& X_WP, const Solver& solver,
                       const fcl::DistanceRequestd& req, fcl::DistanceResultd& result) {
  if (req.isSatisfied(result)) return;
  const double before = result.min_distance;
  fcl::detail::MeshShapeDistanceTraversalNodeOBBRSS<Shape, Solver> node;
  node.request = req;
  node.result = &result;
  node.model1 = &mesh;
  node.tf1 = X_WO;
  node.model2 = &shape;
  node.tf2 = X_WP;
  node.nsolver = &solver;
  node.model2_bv = placeBv(bv_P, X_WP);
  node.vertices = mesh.vertices;
  node.tri_indices = mesh.tri_indices;
  // The traversal without FCL's preprocess (an exact query of triangle 0 to seed the result: a
  // GJK call wasted when `result` is already seeded).
  fcl::detail::distanceRecurse(&node, 0, 0, nullptr);
  // FCL 0.7's sphere-triangle routine returns the points in the mesh's and the sphere's own
  // frames (the GJK routines return them in W): bring them to W.
  if constexpr (std::is_same_v<Shape, fcl::Sphered>) {
    if (result.min_distance < before && result.min_distance >= 0.0) {
      result.nearest_points[0] = X_WO * result.nearest_points[0];
      result.nearest_points[1] = X_WP * result.nearest_points[1];
    }
  }
}

}  // namespace morpheus::fclq
