// Internals of World shared by world.cpp (construction), world_clearance.cpp and world_patch.cpp.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "morpheus/world/fcl_query.hpp"
#include "morpheus/world/world.hpp"

namespace morpheus {

constexpr double kWorldInf = std::numeric_limits<double>::infinity();

// A world object: a BVH mesh, an FCL primitive, or the analytic half-space.
struct WorldObject {
  enum class Kind { kMesh, kPlane, kBox, kCylinder, kSphere };
  Kind kind = Kind::kMesh;
  fcl::Transform3d X_WO = fcl::Transform3d::Identity();
  fcl::Transform3d X_OW = fcl::Transform3d::Identity();
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> bvh;    // meshes: scaled vertices in O
  std::shared_ptr<fcl::CollisionGeometryd> shape;      // box, cylinder, sphere
  Eigen::AlignedBox3d box_W;                           // bounds in W
  Eigen::Vector3d half = Eigen::Vector3d::Zero();      // box half extents (m)
  double radius = 0.0, half_length = 0.0;              // cylinder, sphere (m)
  long triangles = 0;
};

// A vehicle part: its shape, its bounding volume in its own frame, and its pose at the last query.
struct Part {
  int kind = 0;  // 0 box, 1 cylinder, 2 sphere
  const fcl::CollisionGeometryd* shape = nullptr;
  fcl::OBBRSSd bv_P;
  fcl::Transform3d X_WP = fcl::Transform3d::Identity();
  Eigen::AlignedBox3d box_W;
  double bounding_radius = 0.0;  // m, of the ball about the part's origin that holds it
  bool active = true;
};

// The nearest world point to a query point (the patch's and the tip's query).
struct PointHit {
  double distance = kWorldInf;   // m, unsigned for meshes and FCL primitives; signed for the plane
  int object = -1;
  int triangle = -1;
  Eigen::Vector3d q_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_W = Eigen::Vector3d::Zero();  // outward normal at q_W (mesh: toward the point; 0 on it)
};

struct World::Impl {
  std::vector<std::string> names;
  std::vector<WorldObject> objects;
  fcl::Boxd body;
  fcl::Cylinderd rotor{0.1, 0.01};
  fcl::Cylinderd rod{0.005, 0.1};
  fcl::Sphered tip{0.01};
  fcl::Sphered point{0.0};
  fcl::OBBRSSd point_bv;
  std::array<Part, kNumVehicleParts> parts;
  VehicleParams vehicle;
  Eigen::Matrix3d R_B_rod = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_B_rod = Eigen::Vector3d::Zero();
  double reach_B = 0.0;   // m, the farthest point of a part other than the tip from the centre of mass
  double reach_gimbal = 0.0;  // m, the farthest point of a rotor disc from its arm's gimbal point
  fclq::Solver solver = fclq::solver();
  fcl::DistanceRequestd request = fclq::request();
  // Candidate (part, object) pairs with their lower bounds: sized at construction.
  struct Pair {
    double lower;
    int part, object;
  };
  std::vector<Pair> pairs;
  // Coherence from one clearance query to the next (docs/world.md "Costs"): at state x_coherent,
  // a lower bound of each pair's distance (its exact distance when one was computed; index
  // part * objects + object) and the least exact pair distance found. A motion whose points move
  // at most D (World::motionBound) lowers each by at most D and raises the least by at most D.
  bool coherent = false;
  StateVector x_coherent = StateVector::Zero();
  std::vector<double> pair_lower;
  double best_exact = kWorldInf;
  // refreshPatch's work arrays, one entry per object (sized at construction).
  mutable std::vector<PointHit> hits;
  mutable std::vector<int> order;

  void addMesh(const MeshPlacement& m);
  void addPrimitive(const Primitive& p);
  void buildParts(const VehicleParams& v);
  void poseParts(const StateVector& x);
  // The pair's distance if below best (else best); *lower (if given): a lower bound of it (exact,
  // or a mesh traversal's frontier).
  double exactDistance(int part, int object, double best, fcl::DistanceResultd& r, double* lower = nullptr) const;
  std::size_t sortPairs(const Eigen::Vector3d& p_ref, double d_ref, double moved);
  void searchPairs(std::size_t n, double seed, ClearanceResult& out);
  void tipClearance(const PointHit& hit, ClearanceResult& out) const;
  void pointQuery(const Eigen::Vector3d& p_W, PointHit& hit) const;
  void pointToObject(const Eigen::Vector3d& p_W, int object, PointHit& hit) const;
  void pointToPrimitive(const Eigen::Vector3d& p_W, int object, PointHit& hit) const;
  double objectPlane(const PointHit& hit, const Eigen::Vector3d& p_W, double tip_radius, const ContactPatch& prev,
                     ContactPlane& plane) const;
  double featureRadius(const PointHit& hit, const Eigen::Vector3d& p_W, Eigen::Vector3d& n_W) const;
};

}  // namespace morpheus
