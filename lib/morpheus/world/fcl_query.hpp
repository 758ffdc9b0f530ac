// Allocation-free FCL distance queries (internal to world/; docs/world.md "Allocation").
//
// fcl::distance(CollisionObject...) allocates on every mesh-shape call in FCL 0.7 (the shape's
// bounding volume is fitted through Shape::getBoundVertices, which returns a std::vector) and the
// libccd GJK solver allocates its shape objects per call. Here the mesh-shape traversal node is
// set up by hand with the shape's OBBRSS fitted once (in the shape's frame) and only moved per
// query, and the solver is FCL's own GJK (GJKSolver_indep), which works on the stack.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include <fcl/fcl.h>
#include <fcl/narrowphase/detail/primitive_shape_algorithm/sphere_triangle.h>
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

// The mesh-shape traversal node used here, FCL's own plus two things:
// - The frontier: every subtree the traversal prunes (canStop) has its bounding volume at least
//   as far as the distance it is pruned at, and every triangle tested is at least as far as the
//   best distance before its test (or is the new best). So `frontier` (the least of these) and
//   the result bound the pair's distance from below even when nothing beat the seed: a pair that
//   cannot be nearest leaves this bound (a rotor disc 0.3 m from the tank, pruned at its root's
//   children ~0.25 m away) instead of the seed (the nearest part's 5 mm), and stays out of the
//   next queries while it exceeds the motion (World::clearance's coherence).
// - kBall (cylinders: rotor discs, the tool rod): the shape lies in the ball of radius
//   `ball.radius` about X_OC's origin (in the mesh's frame O), so no point of it is nearer a
//   triangle than the ball's distance to it (|p - q| >= |c - q| - rho, FCL's sphere-triangle
//   routine) or nearer a node than the ball's distance to the node's RSS. A triangle whose ball
//   bound is not below the best so far (less GJK's tolerance) cannot lower it: its GJK call is
//   skipped; a node whose ball bound prunes it skips FCL's RSS-RSS test. The result is the
//   traversal's without the tests. (A rotor disc against the lamp post's long, thin triangles:
//   the disc's bounding volume, a box round the disc, let ~18 triangles per query through to GJK;
//   the ball, 0.5 mm above the disc's radius, stops most of them.)
template <typename Shape, bool kBall>
class BoundedNode : public fcl::detail::MeshShapeDistanceTraversalNodeOBBRSS<Shape, Solver> {
  using Base = fcl::detail::MeshShapeDistanceTraversalNodeOBBRSS<Shape, Solver>;

 public:
  fcl::Sphered ball{1.0};
  fcl::Transform3d X_OC = fcl::Transform3d::Identity();
  mutable double frontier = std::numeric_limits<double>::infinity();

  double BVTesting(int b1, int b2) const override {
    if constexpr (kBall) {
      // The ball's distance to the node's RSS (a rectangle swept by a sphere), from the
      // rectangle's nearest point; with FCL's test the larger of the two (both lower bounds).
      const fcl::RSSd& rss = this->model1->getBV(b1).bv.rss;
      const Eigen::Vector3d local = rss.axis.transpose() * (X_OC.translation() - rss.To);
      const Eigen::Vector3d off(local.x() - std::clamp(local.x(), 0.0, rss.l[0]),
                                local.y() - std::clamp(local.y(), 0.0, rss.l[1]), local.z());
      const double lower = off.norm() - rss.r - ball.radius;
      if (lower >= this->result->min_distance) return lower;
      return std::max(lower, Base::BVTesting(b1, b2));
    } else {
      return Base::BVTesting(b1, b2);
    }
  }
  bool canStop(double c) const override {
    const bool stop = Base::canStop(c);
    if (stop) frontier = std::min(frontier, c);
    return stop;
  }
  void leafTesting(int b1, int b2) const override {
    const double before = this->result->min_distance;
    if constexpr (kBall) {
      const fcl::Triangle& t = this->tri_indices[this->model1->getBV(b1).primitiveId()];
      double lower = -1.0;
      if (fcl::detail::sphereTriangleDistance(ball, X_OC, this->vertices[t[0]], this->vertices[t[1]],
                                              this->vertices[t[2]], &lower) &&
          lower - kGjkTolerance >= before) {
        frontier = std::min(frontier, before);
        return;
      }
    }
    Base::leafTesting(b1, b2);
    if (!(this->result->min_distance < before)) frontier = std::min(frontier, before);
  }
};

// Distance from a mesh (posed X_WO) to a shape (posed X_WP, local bounding volume bv_P), folded
// into `result` (which may be seeded with an upper bound: the traversal then prunes every
// bounding volume farther than it, and `result` changes only where something is nearer).
// nearest_points[0] is on the mesh, [1] on the shape, in W; result.b1 is the triangle. `lower`
// (if given) receives a lower bound of the distance: the result if it is nearer than the seed,
// else the traversal's frontier (BoundedNode).
// Intersection: min_distance -1 (FCL's unsigned convention).
template <typename Shape>
void meshShapeDistance(const fcl::BVHModel<fcl::OBBRSSd>& mesh, const fcl::Transform3d& X_WO, const Shape& shape,
                       const fcl::OBBRSSd& bv_P, const fcl::Transform3d& X_WP, const Solver& solver,
                       const fcl::DistanceRequestd& req, fcl::DistanceResultd& result, double* lower = nullptr) {
  if (lower) *lower = -std::numeric_limits<double>::infinity();
  if (req.isSatisfied(result)) return;
  const double before = result.min_distance;
  // Cylinders (the rotor discs, the tool rod): the ball about the centre through the rims.
  constexpr bool kBall = std::is_same_v<Shape, fcl::Cylinderd>;
  BoundedNode<Shape, kBall> node;
  if constexpr (kBall) {
    node.ball.radius = std::hypot(shape.radius, shape.lz / 2);
    node.X_OC.translation() = X_WO.inverse(Eigen::Isometry) * X_WP.translation();
  }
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
  // The pair's distance is the result if it beat the seed, else at least the frontier.
  if (lower) *lower = result.min_distance < before ? result.min_distance : node.frontier;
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
