// The tool tip's contact patch: the nearest world point to the tip centre, a tangent plane and
// the ball in which that plane is a faithful surface (docs/world.md "The contact patch").
#include <algorithm>

#include "morpheus/world/world_impl.hpp"

namespace morpheus {

namespace {

// Distance from q to the line through a and b.
double lineDistance(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d e = b - a;
  return e.cross(q - a).norm() / e.norm();
}

}  // namespace

// The nearest point of the world to p_W among objects nearer than hit.distance (a seed: only a
// nearer object replaces it). Objects whose bounds are farther than the best so far are skipped.
void World::Impl::pointQuery(const Eigen::Vector3d& p_W, PointHit& hit) const {
  for (int o = 0; o < static_cast<int>(objects.size()); ++o)
    if (objects[o].box_W.exteriorDistance(p_W) < hit.distance) pointToObject(p_W, o, hit);
}

void World::Impl::pointToObject(const Eigen::Vector3d& p_W, int object, PointHit& hit) const {
  const WorldObject& o = objects[object];
  if (o.kind == WorldObject::Kind::kPlane) {
    const Eigen::Vector3d n = o.X_WO.linear().col(2);
    const double z = n.dot(p_W - o.X_WO.translation());
    if (z < hit.distance) hit = {z, object, -1, p_W - z * n};
    return;
  }
  fcl::Transform3d X_WP = fcl::Transform3d::Identity();
  X_WP.translation() = p_W;
  fcl::DistanceResultd r;
  r.min_distance = hit.distance;
  if (o.kind == WorldObject::Kind::kMesh)
    fclq::meshShapeDistance(*o.bvh, o.X_WO, point, point_bv, X_WP, solver, request, r);
  else
    fcl::distance(o.shape.get(), o.X_WO, &point, X_WP, request, r);
  if (r.min_distance < 0.0) {  // inside a primitive (FCL: -1): the point itself, distance 0
    hit = {0.0, object, -1, p_W};
  } else if (r.min_distance < hit.distance) {
    hit = {r.min_distance, object, o.kind == WorldObject::Kind::kMesh ? static_cast<int>(r.b1) : -1, r.nearest_points[0]};
  }
}

// The outward normal at the nearest point and the radius of the ball around p_W within which
// the plane's gap is exact (planar features: the distance from the nearest point to the
// feature's boundary) or within kPatchTolerance of the surface's (curved primitives); 0 for
// edges and vertices (the general bound in refreshPatch covers them).
double World::Impl::featureRadius(const PointHit& hit, const Eigen::Vector3d& p_W, Eigen::Vector3d& n_W) const {
  const WorldObject& o = objects[hit.object];
  const Eigen::Vector3d v = p_W - hit.q_W;
  const double d = v.norm();
  n_W = d > 0.0 ? Eigen::Vector3d(v / d) : Eigen::Vector3d(o.X_WO.linear().col(2));
  const double tol = 1e-9 * (1.0 + o.box_W.sizes().cwiseMin(1e6).maxCoeff());
  switch (o.kind) {
    case WorldObject::Kind::kPlane:
      n_W = o.X_WO.linear().col(2);
      return kWorldInf;
    case WorldObject::Kind::kMesh: {
      const fcl::Triangle& t = o.bvh->tri_indices[hit.triangle];
      const Eigen::Vector3d a = o.X_WO * o.bvh->vertices[t[0]], b = o.X_WO * o.bvh->vertices[t[1]],
                            c = o.X_WO * o.bvh->vertices[t[2]];
      Eigen::Vector3d n_f = (b - a).cross(c - a).normalized();
      if (n_f.dot(v) < 0.0) n_f = -n_f;
      if (d > 0.0 && (v - v.dot(n_f) * n_f).norm() > tol) return 0.0;  // an edge or a vertex
      n_W = n_f;
      return std::min({lineDistance(hit.q_W, a, b), lineDistance(hit.q_W, b, c), lineDistance(hit.q_W, c, a)});
    }
    case WorldObject::Kind::kBox: {
      const Eigen::Vector3d q_O = o.X_OW * hit.q_W;
      int faces = 0, axis = 0;
      for (int i = 0; i < 3; ++i)
        if (std::abs(q_O[i]) >= o.half[i] - tol) ++faces, axis = i;
      if (faces != 1) return 0.0;
      double rho = kWorldInf;
      for (int j = 0; j < 3; ++j)
        if (j != axis) rho = std::min(rho, o.half[j] - std::abs(q_O[j]));
      return rho;
    }
    case WorldObject::Kind::kSphere:
      return std::sqrt(2.0 * o.radius * kPatchTolerance);
    case WorldObject::Kind::kCylinder: {
      const Eigen::Vector3d q_O = o.X_OW * hit.q_W;
      const double radial = q_O.head<2>().norm(), axial = std::abs(q_O.z());
      const bool side = radial >= o.radius - tol, cap = axial >= o.half_length - tol;
      if (side && !cap) return std::min(std::sqrt(2.0 * o.radius * kPatchTolerance), o.half_length - axial);
      if (cap && !side) return o.radius - radial;
      return 0.0;
    }
  }
  return 0.0;
}

void World::refreshPatch(const Eigen::Vector3d& p_T_W, double tip_radius, ContactPatch& patch) const {
  const Impl& w = *impl_;
  PointHit hit;
  w.pointQuery(p_T_W, hit);
  if (hit.object < 0) {  // an empty world
    patch.valid = false;
    return;
  }
  const double d = hit.distance;
  if (d <= 0.0 && patch.valid) {
    // The tip centre on or inside the world (a penetration beyond the tip radius): no normal can
    // be taken from the nearest point; keep the last plane, re-centred, so that the contact keeps
    // pushing out.
    patch.centre_W = p_T_W;
    patch.radius = tip_radius;
    return;
  }
  Eigen::Vector3d n_W;
  const double feature = w.featureRadius(hit, p_T_W, n_W);
  // Any feature of a convex neighbourhood: 0 <= gap error <= rho^2 / (2 (d - rho)) = tolerance.
  const double general = d > 0.0 ? -kPatchTolerance + std::sqrt(kPatchTolerance * (kPatchTolerance + 2.0 * d)) : 0.0;
  // Far from the world: no contact anywhere inside, and the plane's gap stays positive.
  const double far = d > tip_radius ? (d - tip_radius) / 2 : 0.0;
  patch.valid = true;
  patch.point_W = hit.q_W;
  patch.normal_W = n_W;
  patch.centre_W = p_T_W;
  patch.radius = std::max({feature, general, far});
  patch.feature = hit.object;
}

}  // namespace morpheus
