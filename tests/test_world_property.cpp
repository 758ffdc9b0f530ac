// A randomised, seeded property test over composed worlds (docs/testing.md "World properties"):
// 2 to 6 objects drawn from planes, boxes, spheres, cylinders, closed meshes (a meshed box),
// one-sided sheets, large faces (a 20 x 20 x 1 m box) and thin poles (5 mm), each checked against
// its own closed-form signed distance (independent of lib/morpheus/world):
//  - contact cases (a tip sphere at the centre of mass, rotors off): pressed (gravity toward a
//    random surface point, at random angles and speeds) and passive impacts (gravity off): the
//    tip never passes into a surface by more than the energy bound ((e + 1) E / k)^(1 / (e + 1))
//    (E the kinetic energy plus gravity's work so far), each plane's force never points into its
//    object (its normal agrees with the object's outward normal, f_n >= 0), and no passive impact
//    gains energy from one tick to the next (kinetic + elastic, beyond the patch tolerance's share);
//  - collision cases (the whole vehicle with its tool, moving at up to 10 m/s and 6 rad/s with the
//    gimbals turning, along the exact constant-twist path): every collision that a brute-force
//    scan (every tick, and 8 states between ticks near the world) finds is reported by
//    CollisionWatch no later than the scan found it.
// Cases: MORPHEUS_PROPERTY_CASES of each kind (default 120; the `slow` ctest label runs 2000).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "morpheus/integrate/integrator.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/world/world.hpp"
namespace test_world_property {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using Eigen::Vector3d;

namespace {

constexpr double kDt = 1e-3;

int casesOfEachKind() {
  const char* env = std::getenv("MORPHEUS_PROPERTY_CASES");
  const int n = env ? std::atoi(env) : 0;
  return n > 0 ? n : 120;
}

// An object with its own closed-form geometry (the test's truth).
struct Truth {
  enum Kind { kPlane, kBox, kSphere, kCylinder, kMeshBox, kSheet } kind;
  Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
  Vector3d half = Vector3d::Zero();  // box, mesh box; sheet: (h, h, 0)
  double radius = 0, half_length = 0;
  // Signed distance (negative inside); sheet: the distance to the square (unsigned).
  double distance(const Vector3d& p_W) const {
    const Vector3d p = X_WO.inverse() * p_W;
    switch (kind) {
      case kPlane:
        return p.z();
      case kBox:
      case kMeshBox: {
        const Vector3d q = p.cwiseAbs() - half;
        return q.cwiseMax(0.0).norm() + std::min(0.0, q.maxCoeff());
      }
      case kSphere:
        return p.norm() - radius;
      case kCylinder: {
        const Eigen::Vector2d q(p.head<2>().norm() - radius, std::abs(p.z()) - half_length);
        return q.cwiseMax(0.0).norm() + std::min(0.0, q.maxCoeff());
      }
      case kSheet: {
        const Vector3d c(std::clamp(p.x(), -half.x(), half.x()), std::clamp(p.y(), -half.y(), half.y()), 0.0);
        return (p - c).norm();
      }
    }
    return INFINITY;
  }
  // Outward normal (central differences of the signed distance; the sheet: its side `side`).
  Vector3d normal(const Vector3d& p, double side) const {
    if (kind == kSheet) return side * (X_WO.linear() * Vector3d::UnitZ());
    Vector3d g;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Vector3d e = Vector3d::Zero();
      e[i] = h;
      g[i] = (distance(p + e) - distance(p - e)) / (2 * h);
    }
    return g.normalized();
  }
};

std::shared_ptr<TriangleMesh> boxMesh(const Vector3d& h) {
  auto m = std::make_shared<TriangleMesh>();
  for (int i = 0; i < 8; ++i) m->vertices.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) m->triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

Eigen::Quaterniond randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

// A composed world of 2-6 objects within about 1.5 m of the origin.
void composeWorld(std::mt19937& rng, WorldConfig& cfg, std::vector<Truth>& truth) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 2 + static_cast<int>(u(rng) * 5);
  for (int i = 0; i < n; ++i) {
    Truth t;
    t.kind = static_cast<Truth::Kind>(static_cast<int>(u(rng) * 6));
    const int variant = static_cast<int>(u(rng) * 3);  // boxes: 0 plain, 1 large face; cylinders: 2 a thin pole
    const Eigen::Quaterniond q = randomRotation(rng);
    const Vector3d c(3.0 * u(rng) - 1.5, 3.0 * u(rng) - 1.5, 3.0 * u(rng) - 1.5);
    const std::string name = "o" + std::to_string(i);
    t.X_WO = Eigen::Translation3d(c) * q;
    Primitive p;
    p.name = name;
    p.pose.position_W = c;
    p.pose.q_WO = q;
    if (t.kind == Truth::kPlane) {
      // A ground below everything, tilted up to 20 degrees.
      const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.35 * u(rng), Vector3d(u(rng) - 0.5, u(rng) - 0.5, 0).normalized()));
      p.pose.position_W = t.X_WO.translation() = Vector3d(0, 0, -2.0);
      p.pose.q_WO = tilt;
      t.X_WO.linear() = tilt.toRotationMatrix();
      p.kind = Primitive::Kind::kPlane;
      cfg.primitives.push_back(p);
    } else if (t.kind == Truth::kBox) {
      t.half = variant == 1 ? Vector3d(10, 10, 0.5) : Vector3d(0.1 + u(rng), 0.1 + u(rng), 0.1 + u(rng)) / 2;
      p.kind = Primitive::Kind::kBox;
      p.size = 2 * t.half;
      cfg.primitives.push_back(p);
    } else if (t.kind == Truth::kSphere) {
      t.radius = p.radius = 0.1 + 0.6 * u(rng);
      p.kind = Primitive::Kind::kSphere;
      cfg.primitives.push_back(p);
    } else if (t.kind == Truth::kCylinder) {
      const bool pole = variant == 2;
      t.radius = p.radius = pole ? 0.005 : 0.1 + 0.5 * u(rng);
      t.half_length = pole ? 1.5 : 0.2 + 0.8 * u(rng);
      p.length = 2 * t.half_length;
      p.kind = Primitive::Kind::kCylinder;
      cfg.primitives.push_back(p);
    } else {
      MeshPlacement m;
      m.name = name;
      m.pose.position_W = c;
      m.pose.q_WO = q;
      if (t.kind == Truth::kMeshBox) {
        t.half = Vector3d(0.1 + u(rng), 0.1 + u(rng), 0.1 + u(rng)) / 2;
        m.mesh = boxMesh(t.half);
      } else {
        const double h = 0.5 + 1.5 * u(rng);
        t.half = Vector3d(h, h, 0);
        auto s = std::make_shared<TriangleMesh>();
        s->vertices = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
        s->triangles = {{0, 1, 2}, {0, 2, 3}};
        m.mesh = s;
      }
      cfg.meshes.push_back(m);
    }
    truth.push_back(t);
  }
  // World order: meshes first, then primitives (World::objectNames()).
  std::stable_partition(truth.begin(), truth.end(),
                        [](const Truth& t) { return t.kind == Truth::kMeshBox || t.kind == Truth::kSheet; });
}

// An inside edge (two slabs) or corner (three) at the origin: slabs 4 x 4 x 1 m whose faces are
// the planes z_i = 0 of mutually perpendicular frames (randomly rotated together), the outsides
// facing the corner's open octant.
void composeCorner(std::mt19937& rng, int slabs, WorldConfig& cfg, std::vector<Truth>& truth) {
  const Eigen::Quaterniond q = randomRotation(rng);
  const Vector3d faces[3] = {Vector3d::UnitZ(), Vector3d::UnitX(), Vector3d::UnitY()};
  for (int i = 0; i < slabs; ++i) {
    Truth t;
    t.kind = Truth::kBox;
    t.half = Vector3d(2, 2, 0.5);
    const Vector3d n = q * faces[i];
    const Eigen::Quaterniond q_i = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), n);
    // The slab's face z = 0 through the corner, spanning the open octant's side.
    Vector3d centre = -0.5 * n;
    for (int j = 0; j < 3; ++j)
      if (j != i) centre += 1.9 * (q * faces[j]);
    t.X_WO = Eigen::Translation3d(centre) * q_i;
    Primitive p;
    p.name = "slab" + std::to_string(i);
    p.kind = Primitive::Kind::kBox;
    p.size = 2 * t.half;
    p.pose.position_W = centre;
    p.pose.q_WO = q_i;
    cfg.primitives.push_back(p);
    truth.push_back(t);
  }
}

VehicleParams pointTip(double r) {
  VehicleParams p;
  p.tool.contact.enabled = true;
  p.tool.contact.p_BT = Vector3d::Zero();
  p.tool.contact.tip_radius = r;
  p.tool.rod_base_B = Vector3d::Zero();
  return p;
}

StateVector bodyState(const Vector3d& p_W, const Vector3d& v_W) {
  StateVector x = StateVector::Zero();
  x.segment<3>(idx::kP) = p_W;
  x.segment<3>(idx::kV) = v_W;
  x[idx::kQ] = 1.0;
  return x;
}

struct ContactFigures {
  long cases = 0, ticks_in_contact = 0, multi_plane_ticks = 0, crossed_sheets = 0;
  long wrapped_ticks = 0;  // on a sheet's back after going round its edge
  double worst_penetration_ratio = 0.0;  // penetration / energy bound
  double worst_energy_gain = 0.0;        // J, the largest tick-to-tick rise (allowed share subtracted)
};

// One contact case; returns false when no start outside the world was found.
bool contactCase(std::mt19937& rng, bool pressed, ContactFigures& fig) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  WorldConfig cfg;
  std::vector<Truth> truth;
  const bool corner = u(rng) < 0.35;  // an inside edge or corner of 2-3 slabs, pressed or hit
  if (corner) {
    composeCorner(rng, 2 + (u(rng) < 0.5), cfg, truth);
  } else {
    composeWorld(rng, cfg, truth);
  }
  const double r = 0.01 + 0.02 * u(rng);
  const VehicleParams v = pointTip(r);
  // A target: a random point, pulled to the nearest object's surface (a corner: its diagonal).
  Vector3d p0, n0;
  bool found = false;
  if (corner) {
    const Eigen::Matrix3d R = truth[0].X_WO.linear();
    n0 = (R * Vector3d(0, 0, 1) + truth[1].X_WO.linear() * Vector3d(0, 0, 1) +
          (truth.size() > 2 ? Vector3d(truth[2].X_WO.linear() * Vector3d(0, 0, 1)) : Vector3d::Zero()))
             .normalized();
    p0 = (r + 0.03 + 0.05 * u(rng)) * n0 / std::sqrt(1.0 / double(truth.size())) + 0.02 * (u(rng) - 0.5) * n0.unitOrthogonal();
    found = true;
    for (const Truth& t : truth) found = found && t.distance(p0) > r + 0.005;
  }
  for (int attempt = 0; attempt < 50 && !found && !corner; ++attempt) {
    const Vector3d a(3.0 * u(rng) - 1.5, 3.0 * u(rng) - 1.5, 3.0 * u(rng) - 1.5);
    int best = 0;
    for (int o = 1; o < static_cast<int>(truth.size()); ++o)
      if (std::abs(truth[o].distance(a)) < std::abs(truth[best].distance(a))) best = o;
    const double d = truth[best].distance(a);
    const double side = truth[best].kind == Truth::kSheet
                            ? ((truth[best].X_WO.inverse() * a).z() >= 0 ? 1.0 : -1.0)
                            : 1.0;
    n0 = truth[best].normal(a, side);
    const Vector3d q = a - d * n0;  // the surface point below a (outside: along the normal)
    p0 = q + (r + 0.02 + 0.1 * u(rng)) * n0;
    found = true;
    for (const Truth& t : truth) found = found && t.distance(p0) > r + 0.01;
    if (truth[best].kind != Truth::kSheet && d < 0) found = false;
  }
  if (!found) return false;
  const double speed = pressed ? 0.5 * u(rng) : 0.2 + 1.3 * u(rng);
  const Vector3d tangent = n0.unitOrthogonal() * (0.3 * speed * (u(rng) - 0.5));
  const Vector3d v0 = -speed * n0 + tangent;
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(0.5 * u(rng), n0.unitOrthogonal()));
  const Vector3d g_W = pressed ? Vector3d(9.81 * (tilt * -n0)) : Vector3d::Zero();
  const Model model(v, false, g_W);
  World w(cfg, v);
  IntegratorConfig ic;
  ic.method = IntegratorMethod::kArkodeErk;
  Integrator integ(model, ic);
  integ.setContactSurface(&w);
  StateVector x = bodyState(p0, v0);
  const ContactParams& c = v.tool.contact;
  const double m = model.mass;
  // The side of each sheet the tip starts on.
  // The side a sheet is approached from: where the tip starts, changed only when the tip is
  // beyond the sheet's edge (it can go round it to the back; through the square it cannot).
  std::vector<double> side(truth.size(), 1.0);
  for (std::size_t o = 0; o < truth.size(); ++o)
    if (truth[o].kind == Truth::kSheet) side[o] = (truth[o].X_WO.inverse() * p0).z() >= 0 ? 1.0 : -1.0;
  const std::vector<double> start_side = side;
  std::vector<long> wrapped_at(truth.size(), -1);
  const auto elastic = [&](const ContactPatch& patch, const Vector3d& p) {
    double e = 0;
    for (int i = 0; i < patch.count; ++i) {
      const double d = -(patch.planes[i].normal_W.dot(p - patch.planes[i].point_W) - r);
      if (d > 0) e += c.stiffness * std::pow(d, c.exponent + 1) / (c.exponent + 1);
    }
    return e;
  };
  const double ke0 = 0.5 * m * v0.squaredNorm();
  double e_prev = NAN;
  const ActuatorCommand cmd;
  for (long k = 0; k < 400; ++k) {
    if (!integ.advance(k * kDt, (k + 1) * kDt, cmd, x)) {
      ADD_FAILURE() << integ.error();
      return true;
    }
    const Vector3d p = x.segment<3>(idx::kP), vel = x.segment<3>(idx::kV);
    const ContactPatch& patch = *integ.contactPatch();
    for (std::size_t o = 0; o < truth.size(); ++o) {
      if (truth[o].kind != Truth::kSheet) continue;
      const Vector3d p_O = truth[o].X_WO.inverse() * p;
      const bool beyond = std::abs(p_O.x()) >= truth[o].half.x() || std::abs(p_O.y()) >= truth[o].half.y();
      const double now = p_O.z() >= 0 ? 1.0 : -1.0;
      if (beyond && now != side[o]) {
        side[o] = now;
        wrapped_at[o] = k;
      }
    }
    // The energy available to press into the world: the initial kinetic energy and gravity's work.
    const double available = ke0 + m * g_W.dot(p - p0);
    const double bound = std::pow((c.exponent + 1) * std::max(available, 0.0) / c.stiffness, 1 / (c.exponent + 1));
    int planes_in = 0;
    for (int i = 0; i < patch.count; ++i) {
      const ContactPlane& pl = patch.planes[i];
      const double d = -(pl.normal_W.dot(p - pl.point_W) - r);
      if (d <= 0) continue;
      ++planes_in;
      fig.worst_penetration_ratio = std::max(fig.worst_penetration_ratio, d / bound);
      EXPECT_LE(d, bound + kPatchTolerance) << "plane " << i << " tick " << k;
      // The plane's normal is its object's outward normal (the sheets: the side the tip came from).
      const Truth& t = truth.at(pl.feature);
      const double dt = t.distance(p);
      // (Within the model's domain, penetration <= r: a tip that has gone through an object
      // thinner than its penetration, a 5 mm pole, keeps the entry side's plane, docs/world.md.)
      if (t.kind != Truth::kSheet && dt > 1e-3 && d <= r) {
        EXPECT_GT(pl.normal_W.dot(t.normal(p, 1.0)), -1e-6) << "tick " << k;
      }
      if (t.kind == Truth::kSheet) {
        // Over the square: the side the tip came from; beyond its edge: toward the tip (the
        // edge's normal turns with it), never into the side it came from.
        const Vector3d p_O = t.X_WO.inverse() * p;
        const bool over = std::abs(p_O.x()) < t.half.x() && std::abs(p_O.y()) < t.half.y();
        if (over) {
          EXPECT_GT(pl.normal_W.dot(t.normal(p, side[pl.feature])), 0.99)
              << "tick " << k << ", start side " << start_side[pl.feature] << ", round the edge at tick "
              << wrapped_at[pl.feature];
          // A tip that went round the edge to the back presses the back (the side it came from).
          fig.wrapped_ticks += side[pl.feature] != start_side[pl.feature];
        } else {  // beyond the edge: toward the tip from the edge's nearest point
          const Vector3d q_O(std::clamp(p_O.x(), -t.half.x(), t.half.x()), std::clamp(p_O.y(), -t.half.y(), t.half.y()), 0.0);
          const Vector3d edge = t.X_WO.linear() * (p_O - q_O).normalized();
          EXPECT_GT(pl.normal_W.dot(edge), 0.9) << "tick " << k;
        }
        if (side[pl.feature] * p_O.z() < 0) ++fig.crossed_sheets;
      }
      // Its force never points into the object: f_n >= 0 along the plane's normal.
      ContactPatch one = patch;
      one.count = 1;
      one.planes[0] = pl;
      ContactSample s;
      contactSampleAt(model, &one, x.data(), s);
      EXPECT_GE(s.f_W.dot(pl.normal_W), 0.0) << "tick " << k;
    }
    fig.ticks_in_contact += planes_in > 0;
    fig.multi_plane_ticks += planes_in > 1;
    if (!pressed) {
      ContactSample s;
      contactSampleAt(model, &patch, x.data(), s);
      const double e = 0.5 * m * vel.squaredNorm() + elastic(patch, p);
      // A refreshed curved patch may move a plane by up to the tolerance: its share f_n e; and
      // ARKODE's error at rtol = atol = 1e-10 in the stiff contact (rises up to 2.4e-7 of the
      // energy were seen; the friction bug docs/contact.md describes made 0.03 J in one tick).
      const double allowed = 1e-6 * (ke0 + 1.0) + 2.0 * s.normal_force * kPatchTolerance;
      if (!std::isnan(e_prev)) {
        fig.worst_energy_gain = std::max(fig.worst_energy_gain, e - e_prev - allowed);
        EXPECT_LE(e, e_prev + allowed) << "tick " << k;
      }
      e_prev = e;
    }
  }
  ++fig.cases;
  return true;
}

struct CollisionFigures {
  long cases = 0, brute_collisions = 0, reported = 0, ticks = 0, queries = 0;
  double worst_lead = 0.0;  // s, how much earlier than the scan the watch reported
};

// One collision case: the vehicle (tool on) along a constant-twist path through a composed world.
void collisionCase(std::mt19937& rng, CollisionFigures& fig) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  WorldConfig cfg;
  std::vector<Truth> truth;
  composeWorld(rng, cfg, truth);
  VehicleParams v;
  v.tool.contact.enabled = true;
  World w(cfg, v);
  const Vector3d p0(4.0 * u(rng) - 2.0, 4.0 * u(rng) - 2.0, 4.0 * u(rng) - 2.0);
  const Vector3d vel = (10.0 * u(rng)) * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
  const Vector3d w_W = (6.0 * u(rng)) * Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
  const Eigen::Quaterniond q0 = randomRotation(rng);
  double a0[4], ar[4], b0[4], br[4];
  for (int i = 0; i < 4; ++i) a0[i] = u(rng) - 0.5, ar[i] = 4 * (u(rng) - 0.5), b0[i] = u(rng) - 0.5, br[i] = 4 * (u(rng) - 0.5);
  const auto at = [&](double t) {
    StateVector x = bodyState(p0 + vel * t, vel);
    const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(w_W.norm() * t, w_W.norm() > 0 ? Vector3d(w_W.normalized()) : Vector3d::UnitX())) * q0;
    x.segment<4>(idx::kQ) << q.w(), q.x(), q.y(), q.z();
    for (int i = 0; i < 4; ++i) x[idx::kAlpha + i] = a0[i] + ar[i] * t, x[idx::kBeta + i] = b0[i] + br[i] * t;
    return x;
  };
  CollisionWatch watch;
  double t_watch = -1, t_brute = -1;
  int w_part = -1, w_object = -1;
  double prev_clear = INFINITY;
  for (long k = 0; k <= 150 && (t_watch < 0 || t_brute < 0); ++k) {
    const double t = k * kDt;
    const StateVector x = at(t);
    SweepResult sw;
    if (watch.check(w, x, sw) && t_watch < 0) {
      t_watch = k == 0 ? 0.0 : t - kDt + sw.fraction * kDt;
      w_part = sw.part, w_object = sw.object;
    }
    ++fig.ticks;
    ClearanceResult c;
    w.clearance(x, true, c);
    // Brute force: this tick, and 8 states since the last one when near the world (a point of
    // the vehicle moves at most |v| + |w| 0.7 m + 4 rad/s x 0.2 m < 20 m/s: 2 cm per tick).
    if (t_brute < 0 && k > 0 && std::min(prev_clear, c.distance) < 0.5) {
      for (int j = 1; j < 8 && t_brute < 0; ++j) {
        ClearanceResult cj;
        w.clearance(at(t - kDt + j * kDt / 8), true, cj);
        if (cj.distance <= 0.0) t_brute = t - kDt + j * kDt / 8;
      }
    }
    if (t_brute < 0 && c.distance <= 0.0) t_brute = t;
    prev_clear = c.distance;
  }
  fig.queries += watch.queries();
  ++fig.cases;
  if (t_brute >= 0) {
    ++fig.brute_collisions;
    EXPECT_GE(t_watch, 0.0) << "a collision at t = " << t_brute << " s not reported";
    EXPECT_LE(t_watch, t_brute + 1e-12);
    if (t_watch >= 0) fig.worst_lead = std::max(fig.worst_lead, t_brute - t_watch);
  }
  if (t_watch >= 0) {
    ++fig.reported;
    // Reported: a part is within the touch distance there (not a false alarm).
    ClearanceResult c;
    w.clearance(at(t_watch), true, c);
    EXPECT_LE(c.distance, 1e-4) << "reported at t = " << t_watch << " s with clearance " << c.distance
                                << " (part " << c.part << ", object " << c.object << "; watch: part " << w_part
                                << " object " << w_object << ")";
  }
}

}  // namespace

TEST(WorldProperty, ContactOverComposedWorlds) {
  const int n = casesOfEachKind();
  std::mt19937 rng(20261220);
  ContactFigures pressed, impacts;
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE("pressed case " + std::to_string(i));
    contactCase(rng, true, pressed);
  }
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE("impact case " + std::to_string(i));
    contactCase(rng, false, impacts);
  }
  std::printf("pressed: %ld cases, %ld ticks in contact (%ld on 2+ planes), %ld with a sheet crossed, worst "
              "penetration / bound %.3f\n",
              pressed.cases, pressed.ticks_in_contact, pressed.multi_plane_ticks, pressed.crossed_sheets,
              pressed.worst_penetration_ratio);
  std::printf("impacts: %ld cases, %ld ticks in contact (%ld on 2+ planes), worst penetration / bound %.3f, "
              "worst energy rise beyond the allowance %.3g J\n",
              impacts.cases, impacts.ticks_in_contact, impacts.multi_plane_ticks, impacts.worst_penetration_ratio,
              impacts.worst_energy_gain);
  std::printf("ticks on a sheet's back after going round its edge: pressed %ld, impacts %ld\n", pressed.wrapped_ticks,
              impacts.wrapped_ticks);
  EXPECT_GT(pressed.cases, n * 3 / 4);
  EXPECT_GT(impacts.cases, n * 3 / 4);
  EXPECT_GT(pressed.ticks_in_contact, 20L * pressed.cases);
  EXPECT_GT(impacts.ticks_in_contact, 5L * impacts.cases);
}

TEST(WorldProperty, EveryCollisionReportedOverComposedWorlds) {
  const int n = casesOfEachKind();
  std::mt19937 rng(20261221);
  CollisionFigures fig;
  for (int i = 0; i < n; ++i) {
    SCOPED_TRACE("collision case " + std::to_string(i));
    collisionCase(rng, fig);
  }
  std::printf("collisions: %ld cases, %ld ticks, %ld collisions found by the scan, %ld reported, %.3g exact "
              "queries per tick, worst lead %.3g s\n",
              fig.cases, fig.ticks, fig.brute_collisions, fig.reported, double(fig.queries) / double(fig.ticks),
              fig.worst_lead);
  EXPECT_GT(fig.brute_collisions, n / 10);
}
}  // namespace test_world_property
