// The world: FCL objects for meshes and primitives, the vehicle's parts, clearance, collision and
// the tool tip's contact patch (docs/world.md).
#include "morpheus/world/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "morpheus/world/world_impl.hpp"

namespace morpheus {

namespace {

fcl::Transform3d toTransform(const Placement& pose) {
  fcl::Transform3d X = fcl::Transform3d::Identity();
  X.linear() = pose.q_WO.normalized().toRotationMatrix();
  X.translation() = pose.position_W;
  return X;
}

// Half extents in W of a box with half extents h_P posed with rotation R_WP.
Eigen::Vector3d boxHalfExtentsW(const Eigen::Matrix3d& R_WP, const Eigen::Vector3d& h_P) {
  return R_WP.cwiseAbs() * h_P;
}

// Half extents in W of a cylinder (radius R, half length h, axis a_W = R_WP e_z).
Eigen::Vector3d cylinderHalfExtentsW(const Eigen::Vector3d& a_W, double R, double h) {
  Eigen::Vector3d e;
  for (int i = 0; i < 3; ++i) e[i] = h * std::abs(a_W[i]) + R * std::sqrt(std::max(0.0, 1.0 - a_W[i] * a_W[i]));
  return e;
}

// A rotation taking e_z to the unit vector u (any one: the shapes using it are symmetric about z).
Eigen::Matrix3d rotationZTo(const Eigen::Vector3d& u) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), u).toRotationMatrix();
}

}  // namespace

const char* vehiclePartName(int part) {
  static const char* const kNames[kNumVehicleParts] = {
      "body",         "rotor1_upper", "rotor1_lower", "rotor2_upper", "rotor2_lower", "rotor3_upper",
      "rotor3_lower", "rotor4_upper", "rotor4_lower", "tool_rod",     "tool_tip"};
  return part >= 0 && part < kNumVehicleParts ? kNames[part] : "none";
}

void World::Impl::addMesh(const MeshPlacement& m) {
  WorldObject o;
  o.kind = WorldObject::Kind::kMesh;
  o.X_WO = toTransform(m.pose);
  o.X_OW = o.X_WO.inverse();
  std::vector<fcl::Vector3d> vertices;
  vertices.reserve(m.mesh->vertices.size());
  for (const Eigen::Vector3d& v : m.mesh->vertices) vertices.emplace_back(m.scale.cwiseProduct(v));
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(m.mesh->triangles.size());
  for (const Eigen::Vector3i& t : m.mesh->triangles) triangles.emplace_back(t[0], t[1], t[2]);
  o.bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  o.bvh->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  o.bvh->addSubModel(vertices, triangles);
  o.bvh->endModel();
  o.triangles = static_cast<long>(triangles.size());
  for (const fcl::Vector3d& v : vertices) o.box_W.extend(o.X_WO * v);
  names.push_back(m.name);
  objects.push_back(std::move(o));
}

void World::Impl::addPrimitive(const Primitive& p) {
  WorldObject o;
  o.X_WO = toTransform(p.pose);
  o.X_OW = o.X_WO.inverse();
  const Eigen::Vector3d c = o.X_WO.translation();
  const Eigen::Matrix3d& R = o.X_WO.linear();
  switch (p.kind) {
    case Primitive::Kind::kPlane: {
      o.kind = WorldObject::Kind::kPlane;
      // The half-space is unbounded except across an axis-aligned surface.
      o.box_W = Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-kWorldInf), Eigen::Vector3d::Constant(kWorldInf));
      const Eigen::Vector3d n = R.col(2);
      for (int i = 0; i < 3; ++i)
        if (std::abs(n[i]) == 1.0) (n[i] > 0 ? o.box_W.max()[i] : o.box_W.min()[i]) = c[i];
      break;
    }
    case Primitive::Kind::kBox:
      o.kind = WorldObject::Kind::kBox;
      o.half = p.size / 2;
      o.shape = std::make_shared<fcl::Boxd>(p.size.x(), p.size.y(), p.size.z());
      o.box_W = Eigen::AlignedBox3d(c - boxHalfExtentsW(R, o.half), c + boxHalfExtentsW(R, o.half));
      break;
    case Primitive::Kind::kCylinder: {
      o.kind = WorldObject::Kind::kCylinder;
      o.radius = p.radius;
      o.half_length = p.length / 2;
      o.shape = std::make_shared<fcl::Cylinderd>(p.radius, p.length);
      const Eigen::Vector3d e = cylinderHalfExtentsW(R.col(2), p.radius, o.half_length);
      o.box_W = Eigen::AlignedBox3d(c - e, c + e);
      break;
    }
    case Primitive::Kind::kSphere:
      o.kind = WorldObject::Kind::kSphere;
      o.radius = p.radius;
      o.shape = std::make_shared<fcl::Sphered>(p.radius);
      o.box_W = Eigen::AlignedBox3d(c.array() - p.radius, c.array() + p.radius);
      break;
  }
  names.push_back(p.name);
  objects.push_back(std::move(o));
}

void World::Impl::buildParts(const VehicleParams& v) {
  vehicle = v;
  const VehicleShapes& s = v.shapes;
  body = fcl::Boxd(s.body_size.x(), s.body_size.y(), s.body_size.z());
  rotor = fcl::Cylinderd(s.rotor_radius, s.rotor_thickness);
  const ContactParams& c = v.tool.contact;
  const Eigen::Vector3d rod_B = c.p_BT - v.tool.rod_base_B;
  rod = fcl::Cylinderd(v.tool.rod_radius, std::max(rod_B.norm(), 1e-9));
  if (rod_B.norm() > 0.0) R_B_rod = rotationZTo(rod_B.normalized());
  p_B_rod = v.tool.rod_base_B + rod_B / 2;
  tip = fcl::Sphered(c.tip_radius);
  const fcl::Transform3d I = fcl::Transform3d::Identity();
  for (int k = 0; k < kNumVehicleParts; ++k) {
    Part& part = parts[k];
    if (k == kPartBody) {
      part.kind = 0, part.shape = &body;
    } else if (k < kPartToolRod) {
      part.kind = 1, part.shape = &rotor;
    } else if (k == kPartToolRod) {
      part.kind = 1, part.shape = &rod, part.active = c.enabled;
    } else {
      part.kind = 2, part.shape = &tip, part.active = c.enabled;
    }
    if (part.kind == 0) {
      fcl::computeBV(body, I, part.bv_P);
      part.bounding_radius = body.side.norm() / 2;
    } else if (part.kind == 1) {
      const auto& cyl = *static_cast<const fcl::Cylinderd*>(part.shape);
      fcl::computeBV(cyl, I, part.bv_P);
      part.bounding_radius = std::hypot(cyl.radius, cyl.lz / 2);
    } else {
      fcl::computeBV(tip, I, part.bv_P);
      part.bounding_radius = tip.radius;
    }
  }
  fcl::computeBV(point, I, point_bv);
  // Motion bounds (World::motionBound): lever arms about the centre of mass and the gimbals.
  const double disc = std::hypot(s.rotor_radius, s.rotor_thickness / 2);
  reach_gimbal = std::abs(s.rotor_offset) + disc;
  reach_B = body.side.norm() / 2;
  for (const Eigen::Vector3d& a : v.arm_positions) reach_B = std::max(reach_B, a.norm() + reach_gimbal);
  if (c.enabled)
    reach_B = std::max(reach_B, std::max(v.tool.rod_base_B.norm(), c.p_BT.norm()) + v.tool.rod_radius);
}

World::World(const WorldConfig& config, const VehicleParams& vehicle) : impl_(std::make_unique<Impl>()) {
  for (const MeshPlacement& m : config.meshes) impl_->addMesh(m);
  for (const Primitive& p : config.primitives) impl_->addPrimitive(p);
  impl_->buildParts(vehicle);
  impl_->pairs.resize(impl_->objects.size() * kNumVehicleParts);
  impl_->pair_lower.assign(impl_->objects.size() * kNumVehicleParts, -kWorldInf);
  impl_->hits.resize(impl_->objects.size());
  impl_->order.resize(impl_->objects.size());
}

World::~World() = default;

const std::vector<std::string>& World::objectNames() const { return impl_->names; }
long World::triangleCount(int object) const { return impl_->objects.at(object).triangles; }
Eigen::AlignedBox3d World::boundsW(int object) const { return impl_->objects.at(object).box_W; }

bool World::hasToolTip() const { return impl_->parts[kPartToolTip].active; }

}  // namespace morpheus
