// Clearance and collision of the vehicle's parts (docs/world.md "Clearance").
#include <algorithm>

#include "morpheus/world/world_impl.hpp"

namespace morpheus {

namespace {

double boxDistance(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  const Eigen::Vector3d gap = (a.min() - b.max()).cwiseMax(b.min() - a.max()).cwiseMax(0.0);
  return gap.norm();
}

Eigen::AlignedBox3d centredBox(const Eigen::Vector3d& c, const Eigen::Vector3d& half) {
  return Eigen::AlignedBox3d(c - half, c + half);
}

// R_BP = R_y(alpha) R_x(beta): the gimbal of one arm (model/dynamics.hpp thrustDirection).
Eigen::Matrix3d gimbalRotation(double alpha, double beta) {
  return (Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(beta, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The point of a part farthest along -n (its support point), in W.
Eigen::Vector3d supportAgainst(const Part& part, const Eigen::Vector3d& n_W) {
  const Eigen::Matrix3d& R = part.X_WP.linear();
  const Eigen::Vector3d c = part.X_WP.translation();
  if (part.kind == 0) {
    const Eigen::Vector3d h = static_cast<const fcl::Boxd*>(part.shape)->side / 2;
    const Eigen::Vector3d n_P = R.transpose() * n_W;
    return c - R * Eigen::Vector3d(std::copysign(h.x(), n_P.x()), std::copysign(h.y(), n_P.y()),
                                   std::copysign(h.z(), n_P.z()));
  }
  if (part.kind == 2) return c - static_cast<const fcl::Sphered*>(part.shape)->radius * n_W;
  const auto* cyl = static_cast<const fcl::Cylinderd*>(part.shape);
  const Eigen::Vector3d a = R.col(2);
  const double na = n_W.dot(a);
  Eigen::Vector3d radial = n_W - na * a;  // the rim point farthest along -n
  const double len = radial.norm();
  if (len > 0.0) radial /= len;
  return c - std::copysign(cyl->lz / 2, na) * a - cyl->radius * radial;
}

}  // namespace

void World::Impl::poseParts(const StateVector& x) {
  fcl::Transform3d X_WB = fcl::Transform3d::Identity();
  X_WB.linear() = rotationWB(x);
  X_WB.translation() = x.segment<3>(idx::kP);
  auto place = [&](int k, const Eigen::Matrix3d& R_BP, const Eigen::Vector3d& p_BP) {
    Part& part = parts[k];
    fcl::Transform3d X_BP = fcl::Transform3d::Identity();
    X_BP.linear() = R_BP;
    X_BP.translation() = p_BP;
    part.X_WP = X_WB * X_BP;
    const Eigen::Matrix3d& R = part.X_WP.linear();
    const Eigen::Vector3d c = part.X_WP.translation();
    if (part.kind == 0) {
      part.box_W = centredBox(c, R.cwiseAbs() * (static_cast<const fcl::Boxd*>(part.shape)->side / 2));
    } else if (part.kind == 1) {
      const auto* cyl = static_cast<const fcl::Cylinderd*>(part.shape);
      Eigen::Vector3d e;
      for (int i = 0; i < 3; ++i)
        e[i] = cyl->lz / 2 * std::abs(R(i, 2)) + cyl->radius * std::sqrt(std::max(0.0, 1.0 - R(i, 2) * R(i, 2)));
      part.box_W = centredBox(c, e);
    } else {
      part.box_W = centredBox(c, Eigen::Vector3d::Constant(static_cast<const fcl::Sphered*>(part.shape)->radius));
    }
  };
  place(kPartBody, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero());
  const double offset = vehicle.shapes.rotor_offset;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Matrix3d R_BP = gimbalRotation(x[idx::kAlpha + i], x[idx::kBeta + i]);
    const Eigen::Vector3d u_B = R_BP.col(2);
    place(kPartRotor1Upper + 2 * i, R_BP, vehicle.arm_positions[i] + offset * u_B);
    place(kPartRotor1Upper + 2 * i + 1, R_BP, vehicle.arm_positions[i] - offset * u_B);
  }
  place(kPartToolRod, R_B_rod, p_B_rod);
  place(kPartToolTip, Eigen::Matrix3d::Identity(), vehicle.tool.contact.p_BT);
}

// The distance from a part to an object if below `best` (else `best`), into r (points in W:
// nearest_points[0] on the object, [1] on the part). Intersecting FCL pairs give 0 (FCL's
// distance is unsigned); the half-space gives the signed distance.
double World::Impl::exactDistance(int part_id, int object_id, double best, fcl::DistanceResultd& r,
                                  double* lower) const {
  const WorldObject& o = objects[object_id];
  const Part& part = parts[part_id];
  r.clear();
  r.min_distance = best;
  double mesh_lower = -kWorldInf;
  if (o.kind == WorldObject::Kind::kPlane) {
    const Eigen::Vector3d n = o.X_WO.linear().col(2);
    const Eigen::Vector3d s = supportAgainst(part, n);
    const double d = n.dot(s - o.X_WO.translation());
    if (d < best) {
      r.min_distance = d;
      r.nearest_points[0] = s - d * n;
      r.nearest_points[1] = s;
    }
    if (lower) *lower = d;  // exact (signed)
    return r.min_distance;
  }
  if (o.kind == WorldObject::Kind::kMesh) {
    if (part.kind == 0)
      fclq::meshShapeDistance(*o.bvh, o.X_WO, body, part.bv_P, part.X_WP, solver, request, r, &mesh_lower);
    else if (part.kind == 1)
      fclq::meshShapeDistance(*o.bvh, o.X_WO, *static_cast<const fcl::Cylinderd*>(part.shape), part.bv_P, part.X_WP,
                              solver, request, r, &mesh_lower);
    else
      fclq::meshShapeDistance(*o.bvh, o.X_WO, tip, part.bv_P, part.X_WP, solver, request, r, &mesh_lower);
  } else {
    fcl::distance(o.shape.get(), o.X_WO, part.shape, part.X_WP, request, r);
  }
  if (r.min_distance < 0.0) {  // FCL: intersecting (points unspecified: the part's centre)
    r.min_distance = 0.0;
    r.nearest_points[0] = r.nearest_points[1] = part.X_WP.translation();
  }
  if (lower) *lower = std::max(r.min_distance, mesh_lower);
  return r.min_distance;
}

// The tip as a point query: its centre's distance minus the radius (signed while the centre is
// outside; FCL's sphere-mesh points are wrong when they intersect).
void World::Impl::tipClearance(const PointHit& hit, ClearanceResult& out) const {
  const double r_tip = vehicle.tool.contact.tip_radius;
  if (hit.object < 0 || hit.distance - r_tip >= out.distance) return;
  const Eigen::Vector3d c = parts[kPartToolTip].X_WP.translation();
  out.distance = hit.distance - r_tip;
  out.part = kPartToolTip;
  out.object = hit.object;
  out.p_world_W = hit.q_W;
  const Eigen::Vector3d dir = c - hit.q_W;
  out.p_part_W = dir.norm() > 0.0 ? Eigen::Vector3d(c - r_tip * dir.normalized()) : c;
}

// Every (part, object) pair with a lower bound of its distance, nearest first: the largest of
// the bounding boxes' distance, d_ref - |c_P - p_ref| - rho_P (a point p_ref at distance d_ref
// from the world, the part inside the ball of radius rho_P about c_P: triangle inequality), and
// the pair's bound at the last query minus `moved` (no point of a part moved farther since).
std::size_t World::Impl::sortPairs(const Eigen::Vector3d& p_ref, double d_ref, double moved) {
  std::size_t n = 0;
  const int no = static_cast<int>(objects.size());
  for (int k = 0; k < kPartToolTip; ++k) {
    const Part& part = parts[k];
    if (!part.active) continue;
    const double ball = d_ref - (part.X_WP.translation() - p_ref).norm() - part.bounding_radius;
    for (int o = 0; o < no; ++o) {
      const double kept = coherent ? pair_lower[k * no + o] - moved : -kWorldInf;
      pairs[n++] = {std::max({boxDistance(part.box_W, objects[o].box_W), ball, kept}), k, o};
    }
  }
  std::sort(pairs.begin(), pairs.begin() + static_cast<long>(n),
            [](const Impl::Pair& a, const Impl::Pair& b) { return a.lower < b.lower; });
  return n;
}

void World::forgetCoherence() { impl_->coherent = false; }

// The exact queries over the sorted pairs, each seeded with the best distance so far (FCL prunes
// what cannot beat it), until the next lower bound is above the best. Records each pair's lower
// bound at this state (exact where computed) for the next query.
void World::Impl::searchPairs(std::size_t n, double seed, ClearanceResult& out) {
  Impl& w = *this;
  out.distance = seed;
  out.part = -1;
  const int no = static_cast<int>(w.objects.size());
  fcl::DistanceResultd r;
  std::size_t i = 0;
  for (; i < n && w.pairs[i].lower <= out.distance; ++i) {
    double lower = 0.0;
    const double d = w.exactDistance(w.pairs[i].part, w.pairs[i].object, out.distance, r, &lower);
    // exact, or (meshes) the traversal's frontier, or the seed below it
    w.pair_lower[w.pairs[i].part * no + w.pairs[i].object] = std::max(d, lower);
    if (d < out.distance) {
      out.distance = d;
      out.part = w.pairs[i].part;
      out.object = w.pairs[i].object;
      out.p_world_W = r.nearest_points[0];
      out.p_part_W = r.nearest_points[1];
    }
  }
  for (; i < n; ++i) w.pair_lower[w.pairs[i].part * no + w.pairs[i].object] = w.pairs[i].lower;
}

void World::clearance(const StateVector& x, bool exclude_tip, ClearanceResult& out) {
  Impl& w = *impl_;
  w.poseParts(x);
  out = ClearanceResult{};
  if (w.objects.empty()) return;
  // A reference point query (the tip centre, else the body's): it bounds every part's distance
  // from below, orders the parts, and, for the tip, is its clearance.
  const bool tip = w.parts[kPartToolTip].active;
  const Eigen::Vector3d p_ref = w.parts[tip ? kPartToolTip : kPartBody].X_WP.translation();
  PointHit hit;
  w.pointQuery(p_ref, hit);
  // An upper bound to seed the search: the part holding p_ref (the rod ends at the tip centre)
  // is no farther than hit.distance; a counted tip needs only the parts nearer than itself, and
  // parts touching (distance 0, found while the seed is positive).
  // (The tip centre inside a primitive, hit.distance < 0: the rod intersects, FCL's distance 0.)
  const double r_tip = w.vehicle.tool.contact.tip_radius;
  const double seed = tip && !exclude_tip ? std::max(hit.distance - r_tip, 1e-12) : std::max(hit.distance, 0.0) + 1e-12;
  const double moved = w.coherent ? motionBound(w.x_coherent, x) : kWorldInf;
  const std::size_t n = w.sortPairs(p_ref, hit.distance, moved);
  // The least pair distance is at most the last one plus the motion (with a margin for rounding;
  // should nothing come below it, the search runs again from the plain seed).
  const double near = w.coherent && std::isfinite(w.best_exact) ? (w.best_exact + moved) * (1.0 + 1e-9) + 1e-9 : kWorldInf;
  w.searchPairs(n, std::min(seed, near), out);
  if (out.part < 0 && near < seed) w.searchPairs(n, seed, out);
  w.best_exact = out.part >= 0 ? out.distance : kWorldInf;
  w.coherent = true;
  w.x_coherent = x;
  if (out.part < 0) {  // nothing below the seed: the tip decides, or (rounding) the reference part
    out.distance = tip && !exclude_tip ? INFINITY : std::max(hit.distance, 0.0);
    out.part = tip && !exclude_tip ? -1 : (tip ? kPartToolRod : kPartBody);
    out.object = out.part < 0 ? -1 : hit.object;
    out.p_world_W = hit.q_W;
    out.p_part_W = p_ref;
  }
  if (out.distance <= 0.0) {
    out.collision = true;
    out.collision_part = out.part;
    out.collision_object = out.object;
  }
  if (tip && !exclude_tip) w.tipClearance(hit, out);
}

}  // namespace morpheus
