// The world: environment meshes and analytic primitives placed in W, the vehicle's collision
// shapes, clearance and collision queries (FCL), and the contact surface seen by the tool tip
// (CONTRACT: interface fixed by the session lead; see docs/world.md).
//
// Construction builds every FCL object once (BVH models of the meshes, primitives, the vehicle's
// parts); the queries after that do not allocate (tests/test_no_alloc.cpp).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "morpheus/model/contact.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/world/mesh.hpp"

namespace morpheus {

// A rigid placement in W: p_W of the object's origin and R_WO (as a unit quaternion).
struct Placement {
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();   // m
  Eigen::Quaterniond q_WO = Eigen::Quaterniond::Identity();
};

// An environment mesh as placed by the scenario (`world.meshes`): the vertices are scaled in the
// mesh's own frame (per axis), then placed.
struct MeshPlacement {
  std::string name;              // unique within the world (defaults to the file's stem)
  std::string file;              // resolved path of the mesh file
  std::string where;             // file:line:column of the scenario key (for messages)
  Placement pose;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  std::shared_ptr<const TriangleMesh> mesh;  // as loaded (in the mesh's frame, unscaled)
};

// An analytic primitive (`world.primitives`), in its own frame O placed by `pose`:
//   plane:    the half-space z_O <= 0 (surface through the origin, outward normal +z_O)
//   box:      |x_O| <= size/2 per axis (size = full extents, m)
//   cylinder: x_O^2 + y_O^2 <= radius^2, |z_O| <= length/2 (axis z_O)
//   sphere:   |p_O| <= radius
struct Primitive {
  enum class Kind { kPlane, kBox, kCylinder, kSphere };
  std::string name;
  std::string where;
  Kind kind = Kind::kPlane;
  Placement pose;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();  // box
  double radius = 0.0;   // m, cylinder and sphere
  double length = 0.0;   // m, cylinder
};

struct WorldConfig {
  std::vector<MeshPlacement> meshes;
  std::vector<Primitive> primitives;
  bool stop_on_collision = true;   // a collision ends the run (status `collision`, exit 1)
  bool empty() const { return meshes.empty() && primitives.empty(); }
};

// The vehicle's parts, as queried: ids and names (CSV `nearest_part`, summary).
enum VehiclePart : int {
  kPartBody = 0,
  kPartRotor1Upper = 1,  // rotor disc j of arm i: 1 + 2 (i - 1) + (0 upper, 1 lower)
  kPartToolRod = 9,
  kPartToolTip = 10,
  kNumVehicleParts = 11
};
const char* vehiclePartName(int part);  // "body", "rotor1_upper", ..., "tool_rod", "tool_tip"

// The contact patch's gap error bound where contact is possible (m; docs/world.md "The contact
// patch"): inside the validity ball either no contact is possible and the patch's gap is
// positive, or the patch's gap is within this of the world's (exact on planar facets).
constexpr double kPatchTolerance = 1e-5;

struct ClearanceResult {
  double distance = INFINITY;     // m, smallest distance from a counted part to the world (<= 0: touching)
  int part = -1;                  // the nearest part (VehiclePart)
  int object = -1;                // the nearest world object (index into objectNames())
  Eigen::Vector3d p_part_W = Eigen::Vector3d::Zero();   // m, nearest point on the part
  Eigen::Vector3d p_world_W = Eigen::Vector3d::Zero();  // m, nearest point on the world
  bool collision = false;         // a part other than the tool tip touches the world
  int collision_part = -1;        // the first such part
  int collision_object = -1;
};

// A motion checked for collision (World::sweep): the parts other than the tool tip, from state x0
// to x1 with the pose and the gimbal angles interpolated (docs/world.md "Collision at every tick").
struct SweepResult {
  bool collision = false;
  double fraction = 1.0;       // where along the motion the collision was found (0: x0, 1: x1)
  int part = -1, object = -1;  // the colliding part and object
  double end_distance = INFINITY;  // m, the parts' exact clearance at x1 (no collision)
  ClearanceResult end;         // no collision: World::clearance(x1, true) (its distance is end_distance)
  int queries = 0;             // exact clearance queries made
};

// Below this clearance (m) a part counts as touching in a sweep (conservative advancement's
// stopping distance).
constexpr double kSweepTouch = 1e-6;

class World : public ContactSurface {
 public:
  // Builds the FCL objects. `vehicle` gives the parts' shapes (VehicleParams::shapes, tool).
  World(const WorldConfig& config, const VehicleParams& vehicle);
  ~World() override;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Clearance of the vehicle at state x (pose and gimbal angles), every part counted except the
  // tool tip when `exclude_tip` (in intended contact). No allocation.
  // Each query keeps every (part, object) pair's distance bound for the next one, which lowers
  // them by motionBound from its state: pairs that cannot be nearest make no FCL query, and the
  // nearest pair's query is seeded with its last distance plus the motion. The result is the
  // same as without (the same exact queries decide it; test WorldCoherence).
  void clearance(const StateVector& x, bool exclude_tip, ClearanceResult& out);
  // The next clearance query starts afresh (for tests comparing with and without coherence).
  void forgetCoherence();

  // An upper bound of the distance any point of a part other than the tip moves over the
  // interpolated motion from x0 to x1 (m; position linear, attitude slerp, gimbal angles linear).
  double motionBound(const StateVector& x0, const StateVector& x1) const;
  // Conservative advancement over that motion: the exact clearance of the parts (the tip
  // excluded) at the current point, then a step of distance / motionBound, until a part touches
  // (clearance <= kSweepTouch: a collision) or x1 is reached. Objects thinner than the motion
  // are not skipped. lower0 > 0: a known lower bound of the clearance at x0 (the first lower0 /
  // motionBound of the motion is then clear without a query). No allocation.
  void sweep(const StateVector& x0, const StateVector& x1, double lower0, SweepResult& out);

  // ContactSurface: the plane patch nearest to a tip centre (model/contact.hpp), with its
  // validity ball. No allocation.
  void refreshPatch(const Eigen::Vector3d& p_T_W, double tip_radius, ContactPatch& patch) const override;

  // The vehicle has a tool tip (clearance's exclude_tip then matters).
  bool hasToolTip() const;

  // World objects in order: meshes, then primitives.
  const std::vector<std::string>& objectNames() const;
  long triangleCount(int object) const;                       // 0 for primitives
  Eigen::AlignedBox3d boundsW(int object) const;              // axis-aligned bounds in W

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Collision at every control tick and between ticks (docs/world.md "Collision at every tick"):
// check(x) covers the motion from the state of the last check to x. A lower bound of the parts'
// clearance is carried from check to check (the last exact clearance minus motionBound of each
// motion since), so a check costs a motion bound and no FCL query while the bound exceeds the
// motion; otherwise World::sweep runs from the last state. No allocation.
class CollisionWatch {
 public:
  // The parts (the tip excluded) over the motion since the last check (the first: at x). True
  // when a part touches the world somewhere on it (out: where, which part and object).
  bool check(World& world, const StateVector& x, SweepResult& out);
  long queries() const { return queries_; }   // exact clearance queries made
  long sweeps() const { return sweeps_; }     // checks that needed them
  double lowerBound() const { return lower_; }  // m, of the clearance at the last state (<= 0: unknown)
  // Sharing with other clearance queries at the state of the last check (bitwise x): the sweep's
  // exact World::clearance(x, true) if the last check ended with one (true, into out); and
  // World::clearance(x, true) made by someone else, which becomes the carried bound.
  bool exactAt(const StateVector& x, ClearanceResult& out) const;
  void knownAt(const StateVector& x, const ClearanceResult& c);

 private:
  bool started_ = false;
  StateVector x_last_ = StateVector::Zero();
  double lower_ = -1.0;
  bool exact_ = false;          // last_ is World::clearance(x_last_, true)
  ClearanceResult last_;
  long queries_ = 0, sweeps_ = 0;
};

}  // namespace morpheus
