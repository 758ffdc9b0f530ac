// World geometry (lib/morpheus/world): mesh loading, FCL clearance against closed forms and a
// brute-force point-triangle distance, rotor-disc poses, collision, and the contact patch's
// error bound (docs/world.md). Test meshes are generated here (no dependency on meshes/).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include <fcl/fcl.h>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/world/mesh.hpp"
#include "morpheus/world/world.hpp"
namespace test_world {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

namespace fs = std::filesystem;

// ---- test meshes -------------------------------------------------------------------------

// The square |x|, |y| <= half in z = 0, n x n cells of two triangles (normal +z).
TriangleMesh planeMesh(double half, int n) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(-half + 2 * half * i / n, -half + 2 * half * j / n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      m.triangles.emplace_back(a, b, d);
      m.triangles.emplace_back(a, d, c);
    }
  return m;
}

// A closed cylinder about z (radius R, |z| <= L/2), N sides, vertices on the circles.
TriangleMesh cylinderMesh(double R, double L, int N) {
  TriangleMesh m;
  for (int k = 0; k < N; ++k) {
    const double t = 2 * M_PI * k / N;
    m.vertices.emplace_back(R * std::cos(t), R * std::sin(t), -L / 2);
    m.vertices.emplace_back(R * std::cos(t), R * std::sin(t), L / 2);
  }
  const int bottom = 2 * N, top = 2 * N + 1;
  m.vertices.emplace_back(0, 0, -L / 2);
  m.vertices.emplace_back(0, 0, L / 2);
  for (int k = 0; k < N; ++k) {
    const int a = 2 * k, b = 2 * ((k + 1) % N);
    m.triangles.emplace_back(a, b, b + 1);
    m.triangles.emplace_back(a, b + 1, a + 1);
    m.triangles.emplace_back(bottom, b, a);
    m.triangles.emplace_back(top, a + 1, b + 1);
  }
  return m;
}

// A UV sphere of radius R (vertices on the sphere), nlat bands, nlon sectors.
TriangleMesh sphereMesh(double R, int nlat, int nlon) {
  TriangleMesh m;
  m.vertices.emplace_back(0, 0, -R);
  for (int i = 1; i < nlat; ++i) {
    const double th = M_PI * i / nlat - M_PI / 2;
    for (int k = 0; k < nlon; ++k) {
      const double ph = 2 * M_PI * k / nlon;
      m.vertices.emplace_back(R * std::cos(th) * std::cos(ph), R * std::cos(th) * std::sin(ph), R * std::sin(th));
    }
  }
  m.vertices.emplace_back(0, 0, R);
  const int top = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int i, int k) { return 1 + (i - 1) * nlon + (k % nlon); };
  for (int k = 0; k < nlon; ++k) {
    m.triangles.emplace_back(0, ring(1, k + 1), ring(1, k));
    m.triangles.emplace_back(top, ring(nlat - 1, k), ring(nlat - 1, k + 1));
    for (int i = 1; i < nlat - 1; ++i) {
      m.triangles.emplace_back(ring(i, k), ring(i, k + 1), ring(i + 1, k + 1));
      m.triangles.emplace_back(ring(i, k), ring(i + 1, k + 1), ring(i + 1, k));
    }
  }
  return m;
}

// Hausdorff distance between an inscribed mesh (vertices on the smooth surface) and the surface,
// for a sphere: a triangle spans a circle of its circumradius rho on the sphere, its plane lies
// sqrt(R^2 - rho^2) from the centre, so neither surface is farther than R - sqrt(R^2 - rho^2)
// from the other; the distance functions of two surfaces differ by at most their Hausdorff
// distance. For the N-gon cylinder the same argument gives the sagitta R (1 - cos(pi / N)).
double inscribedSphereError(const TriangleMesh& m, double R) {
  double worst = 0;
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    const double A = (b - a).cross(c - a).norm() / 2;
    const double rho = (b - a).norm() * (c - b).norm() * (a - c).norm() / (4 * A);
    worst = std::max(worst, R - std::sqrt(std::max(0.0, R * R - rho * rho)));
  }
  return worst;
}

// ---- brute force (independent of FCL) ----------------------------------------------------

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double den = 1 / (va + vb + vc);
  return a + ab * vb * den + ac * vc * den;
}

// The mesh as placed (scaled, then posed), in W.
std::vector<Eigen::Vector3d> placedVertices(const MeshPlacement& m) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& v : m.mesh->vertices)
    out.push_back(m.pose.position_W + m.pose.q_WO * m.scale.cwiseProduct(v));
  return out;
}

double bruteDistance(const MeshPlacement& m, const Eigen::Vector3d& p) {
  const std::vector<Eigen::Vector3d> v = placedVertices(m);
  double best = INFINITY;
  for (const Eigen::Vector3i& t : m.mesh->triangles)
    best = std::min(best, (p - closestOnTriangle(p, v[t[0]], v[t[1]], v[t[2]])).norm());
  return best;
}

// Signed distance to a closed convex mesh (negative inside: on the centroid's side of every face).
double signedBruteConvex(const MeshPlacement& m, const Eigen::Vector3d& p) {
  const std::vector<Eigen::Vector3d> v = placedVertices(m);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : v) centroid += x / static_cast<double>(v.size());
  bool inside = true;
  for (const Eigen::Vector3i& t : m.mesh->triangles) {
    const Eigen::Vector3d n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
    if (n.dot(p - v[t[0]]) * n.dot(centroid - v[t[0]]) <= 0.0) inside = false;
  }
  return inside ? -bruteDistance(m, p) : bruteDistance(m, p);
}

// ---- worlds ------------------------------------------------------------------------------

MeshPlacement placed(const TriangleMesh& mesh, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                     const Eigen::Vector3d& scale = Eigen::Vector3d::Ones()) {
  MeshPlacement m;
  m.name = "mesh";
  m.file = "generated";
  m.pose.position_W = p;
  m.pose.q_WO = q;
  m.scale = scale;
  m.mesh = std::make_shared<const TriangleMesh>(mesh);
  return m;
}

Eigen::Quaterniond randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
}

Eigen::Vector3d randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// A state at position p_W, attitude q_WB, gimbals at zero.
StateVector stateAt(const Eigen::Vector3d& p_W, const Eigen::Quaterniond& q_WB = Eigen::Quaterniond::Identity()) {
  StateVector x = StateVector::Zero();
  x.segment<3>(idx::kP) = p_W;
  x[idx::kQ] = q_WB.w();
  x[idx::kQ + 1] = q_WB.x();
  x[idx::kQ + 2] = q_WB.y();
  x[idx::kQ + 3] = q_WB.z();
  return x;
}

// The nearest world point to p (through the patch: its point is FCL's nearest point).
double pointDistance(const World& w, const Eigen::Vector3d& p, Eigen::Vector3d* q = nullptr) {
  ContactPatch patch;
  w.refreshPatch(p, 0.0, patch);
  EXPECT_TRUE(patch.valid);
  if (q) *q = patch.planes[0].point_W;
  return (p - patch.planes[0].point_W).norm();
}

double patchGap(const ContactPatch& patch, const Eigen::Vector3d& p, double r) {
  return patch.planes[0].normal_W.dot(p - patch.planes[0].point_W) - r;
}

}  // namespace

// ---- Must show 1: distances against closed forms -------------------------------------------

TEST(WorldDistance, MeshedPlaneIsExactTranslatedRotatedScaled) {
  std::mt19937 rng(11);
  const Eigen::Quaterniond q = randomRotation(rng);
  const Eigen::Vector3d c(1.0, -2.0, 0.5);
  WorldConfig cfg;
  cfg.meshes.push_back(placed(planeMesh(1.0, 8), c, q, Eigen::Vector3d(3.0, 2.0, 5.0)));  // 6 m x 4 m
  World w(cfg, VehicleParams{});
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    // Points above the interior of the scaled square: the distance is the height.
    const Eigen::Vector3d local(2.9 * u(rng), 1.9 * u(rng), 2.0 * u(rng));
    const Eigen::Vector3d p = c + q * local;
    EXPECT_NEAR(pointDistance(w, p), std::abs(local.z()), 1e-12) << i;
  }
}

TEST(WorldDistance, MeshedCylinderWithinItsChordError) {
  const double R = 0.8, L = 2.0, s = 1.5, sz = 0.5;  // scaled: radius 1.2, length 1.0
  const int N = 64;
  const double Rs = s * R, hs = sz * L / 2;
  const double sagitta = Rs * (1 - std::cos(M_PI / N));
  std::mt19937 rng(12);
  const Eigen::Quaterniond q = randomRotation(rng);
  const Eigen::Vector3d c(-3.0, 1.0, 2.0);
  WorldConfig cfg;
  cfg.meshes.push_back(placed(cylinderMesh(R, L, N), c, q, Eigen::Vector3d(s, s, sz)));
  World w(cfg, VehicleParams{});
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d local(3 * u(rng), 3 * u(rng), 2 * u(rng));
    const double radial = local.head<2>().norm(), axial = std::abs(local.z());
    if (radial < Rs && axial < hs) continue;  // inside: the mesh distance is unsigned
    // Distance to a solid finite cylinder from outside.
    const double dr = std::max(radial - Rs, 0.0), dz = std::max(axial - hs, 0.0);
    const double exact = std::hypot(dr, dz);
    const double d = pointDistance(w, c + q * local);
    EXPECT_NEAR(d, exact, sagitta + 1e-12) << i;
    worst = std::max(worst, std::abs(d - exact));
  }
  EXPECT_GT(worst, 0.1 * sagitta);  // the chord error is present (the bound is not vacuous)
}

TEST(WorldDistance, MeshedSphereWithinItsChordError) {
  const double R = 0.5, s = 2.0;
  const TriangleMesh mesh = sphereMesh(R, 24, 48);
  TriangleMesh scaled = mesh;
  for (Eigen::Vector3d& v : scaled.vertices) v *= s;
  const double bound = inscribedSphereError(scaled, s * R);
  std::mt19937 rng(13);
  const Eigen::Vector3d c(0.5, 0.5, 3.0);
  WorldConfig cfg;
  cfg.meshes.push_back(placed(mesh, c, randomRotation(rng), Eigen::Vector3d::Constant(s)));
  World w(cfg, VehicleParams{});
  std::uniform_real_distribution<double> u(0.0, 2.0);
  for (int i = 0; i < 300; ++i) {
    const double h = u(rng);
    const Eigen::Vector3d p = c + (s * R + h) * randomUnit(rng);
    EXPECT_NEAR(pointDistance(w, p), h, bound + 1e-12) << i;
  }
}

TEST(WorldDistance, SpherePartAgainstMeshedSphere) {
  // The tool tip (a sphere part) far ahead of a tiny vehicle: clearance = |c - C| - R - r.
  VehicleParams v;
  v.shapes.body_size = Eigen::Vector3d::Constant(0.02);
  v.shapes.rotor_radius = 0.01;
  v.arm_positions = {Eigen::Vector3d(0.02, 0.02, 0), Eigen::Vector3d(0.02, -0.02, 0), Eigen::Vector3d(-0.02, -0.02, 0),
                     Eigen::Vector3d(-0.02, 0.02, 0)};
  v.tool.contact.enabled = true;
  v.tool.contact.p_BT = Eigen::Vector3d(1.0, 0, 0);
  v.tool.contact.tip_radius = 0.02;
  v.tool.rod_base_B = Eigen::Vector3d(0.5, 0, 0);
  const double R = 0.6;
  const TriangleMesh mesh = sphereMesh(R, 32, 64);
  const double bound = inscribedSphereError(mesh, R);
  const Eigen::Vector3d C(5, 0, 1);
  WorldConfig cfg;
  cfg.meshes.push_back(placed(mesh, C, Eigen::Quaterniond::Identity()));
  World w(cfg, v);
  std::mt19937 rng(14);
  for (int i = 0; i < 50; ++i) {
    // The tip at distance h from the sphere, the vehicle behind it along the same ray.
    const Eigen::Vector3d dir = randomUnit(rng);
    const double h = 0.01 + 0.2 * (i % 10) / 10.0;
    const Eigen::Vector3d tip = C + (R + v.tool.contact.tip_radius + h) * dir;
    const Eigen::Quaterniond q_WB = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), -dir);
    ClearanceResult out;
    w.clearance(stateAt(tip - q_WB * v.tool.contact.p_BT, q_WB), false, out);
    EXPECT_EQ(out.part, kPartToolTip);
    EXPECT_NEAR(out.distance, h, bound + 1e-12);
    EXPECT_NEAR((out.p_world_W - C).norm(), R, bound + 1e-9);
    EXPECT_NEAR((out.p_part_W - tip).norm(), v.tool.contact.tip_radius, 1e-12);
    EXPECT_FALSE(out.collision);
    ClearanceResult without;
    w.clearance(stateAt(tip - q_WB * v.tool.contact.p_BT, q_WB), true, without);
    EXPECT_NE(without.part, kPartToolTip);
    EXPECT_GT(without.distance, out.distance);
  }
}

TEST(WorldDistance, BodyBoxAgainstMeshedAndAnalyticPlanes) {
  // A box of half extents h with rotation R_WB over a plane with normal n: d = n.c - sum h_i |n.R e_i|.
  VehicleParams v;
  v.shapes.rotor_radius = 0.01;
  v.shapes.rotor_thickness = 0.001;
  v.arm_positions = {Eigen::Vector3d(0.01, 0.01, 0), Eigen::Vector3d(0.01, -0.01, 0),
                     Eigen::Vector3d(-0.01, -0.01, 0), Eigen::Vector3d(-0.01, 0.01, 0)};
  v.shapes.rotor_offset = 0.0;
  std::mt19937 rng(15);
  const Eigen::Quaterniond q_plane = randomRotation(rng);
  const Eigen::Vector3d o(0.3, 0.2, -0.1);
  for (int analytic = 0; analytic < 2; ++analytic) {
    WorldConfig cfg;
    if (analytic) {
      Primitive p;
      p.name = "ground";
      p.kind = Primitive::Kind::kPlane;
      p.pose.position_W = o;
      p.pose.q_WO = q_plane;
      cfg.primitives.push_back(p);
    } else {
      cfg.meshes.push_back(placed(planeMesh(10.0, 4), o, q_plane));
    }
    World w(cfg, v);
    const Eigen::Vector3d n = q_plane * Eigen::Vector3d::UnitZ(), h = v.shapes.body_size / 2;
    for (int i = 0; i < 50; ++i) {
      const Eigen::Quaterniond q_WB = randomRotation(rng);
      const Eigen::Vector3d c = o + q_plane * Eigen::Vector3d(0.5, -0.5, 0.3 + 0.01 * i);
      const Eigen::Matrix3d R = q_WB.toRotationMatrix();
      double expect = n.dot(c - o);
      for (int k = 0; k < 3; ++k) expect -= h[k] * std::abs(n.dot(R.col(k)));
      ClearanceResult out;
      w.clearance(stateAt(c, q_WB), true, out);
      EXPECT_EQ(out.part, kPartBody) << i;
      EXPECT_NEAR(out.distance, expect, 1e-9) << i;
      EXPECT_NEAR(n.dot(out.p_part_W - o), expect, 1e-9) << i;
      EXPECT_NEAR(n.dot(out.p_world_W - o), 0.0, 1e-9) << i;
    }
  }
}

TEST(WorldDistance, AgreesWithBruteForceOnRandomPoses) {
  std::mt19937 rng(16);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const TriangleMesh shapes[2] = {sphereMesh(0.4, 10, 20), cylinderMesh(0.3, 0.8, 17)};
  for (int trial = 0; trial < 20; ++trial) {
    WorldConfig cfg;
    cfg.meshes.push_back(placed(shapes[trial % 2], Eigen::Vector3d(u(rng), u(rng), u(rng)), randomRotation(rng),
                                Eigen::Vector3d(1.0 + 0.5 * u(rng), 1.0 + 0.5 * u(rng), 1.0 + 0.5 * u(rng))));
    World w(cfg, VehicleParams{});
    for (int i = 0; i < 30; ++i) {
      const Eigen::Vector3d p = 2.5 * Eigen::Vector3d(u(rng), u(rng), u(rng));
      Eigen::Vector3d q;
      const double d = pointDistance(w, p, &q);
      EXPECT_NEAR(d, bruteDistance(cfg.meshes[0], p), 1e-9) << trial << " " << i;
      EXPECT_NEAR(bruteDistance(cfg.meshes[0], q), 0.0, 1e-9) << trial << " " << i;  // q is on the mesh
    }
  }
}

TEST(WorldDistance, CulledSearchEqualsEveryPairQueried) {
  // The reference: every part against every object through FCL's public CollisionObject API
  // (no culling, no seeding), the parts posed by hand (the gimbal geometry of
  // RotorDiscsFollowTheGimbals). The reference uses FCL's own GJK as the world does: libccd's was
  // found 7e-5 m off for a rotor disc against the mesh (a sampled rim agreed with GST_INDEP to 1e-9).
  VehicleParams v;
  v.tool.contact.enabled = true;
  WorldConfig cfg;
  cfg.meshes.push_back(placed(cylinderMesh(1.0, 2.0, 100), Eigen::Vector3d(0, 0, 1.5), Eigen::Quaterniond::Identity()));
  Primitive ground;
  ground.name = "ground";
  ground.kind = Primitive::Kind::kBox;
  ground.size = Eigen::Vector3d(20, 20, 1);
  ground.pose.position_W = Eigen::Vector3d(0, 0, -0.5);
  Primitive ball = ground;
  ball.name = "ball";
  ball.kind = Primitive::Kind::kSphere;
  ball.radius = 0.4;
  ball.pose.position_W = Eigen::Vector3d(1.8, 0.5, 0.8);
  cfg.primitives = {ground, ball};
  World w(cfg, v);
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  {
    const MeshPlacement& m = cfg.meshes[0];
    std::vector<fcl::Vector3d> verts(m.mesh->vertices.begin(), m.mesh->vertices.end());
    std::vector<fcl::Triangle> tris;
    for (const auto& t : m.mesh->triangles) tris.emplace_back(t[0], t[1], t[2]);
    bvh->beginModel();
    bvh->addSubModel(verts, tris);
    bvh->endModel();
  }
  auto pose = [](const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
    fcl::Transform3d X = fcl::Transform3d::Identity();
    X.linear() = R;
    X.translation() = p;
    return X;
  };
  std::vector<fcl::CollisionObjectd> objects;
  objects.emplace_back(bvh, pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 1.5)));
  objects.emplace_back(std::make_shared<fcl::Boxd>(20, 20, 1), pose(Eigen::Matrix3d::Identity(), ground.pose.position_W));
  objects.emplace_back(std::make_shared<fcl::Sphered>(0.4), pose(Eigen::Matrix3d::Identity(), ball.pose.position_W));
  const VehicleShapes& sh = v.shapes;
  auto body = std::make_shared<fcl::Boxd>(sh.body_size.x(), sh.body_size.y(), sh.body_size.z());
  auto disc = std::make_shared<fcl::Cylinderd>(sh.rotor_radius, sh.rotor_thickness);
  const Eigen::Vector3d rod_B = v.tool.contact.p_BT - v.tool.rod_base_B;
  auto rod = std::make_shared<fcl::Cylinderd>(v.tool.rod_radius, rod_B.norm());
  auto point = std::make_shared<fcl::Sphered>(0.0);
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int collisions = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const double az = M_PI * u(rng);
    const Eigen::Vector3d p_W = (1.25 + 0.4 * u(rng)) * Eigen::Vector3d(std::cos(az), std::sin(az), 0) +
                                Eigen::Vector3d(0, 0, 0.6 + 0.5 * u(rng));
    const Eigen::Quaterniond q_WB = randomRotation(rng);
    StateVector x = stateAt(p_W, q_WB);
    for (int j = 0; j < 8; ++j) x[idx::kAlpha + j] = u(rng);
    const Eigen::Matrix3d R_WB = q_WB.toRotationMatrix();
    std::vector<std::pair<fcl::CollisionObjectd, int>> parts;
    parts.emplace_back(fcl::CollisionObjectd(body, pose(R_WB, p_W)), kPartBody);
    for (int i = 0; i < 4; ++i) {
      const double a = x[idx::kAlpha + i], b = x[idx::kBeta + i];
      const Eigen::Matrix3d R_BP =
          (Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(b, Eigen::Vector3d::UnitX())).toRotationMatrix();
      for (int j = 0; j < 2; ++j) {
        const Eigen::Vector3d c_B = v.arm_positions[i] + (j == 0 ? 1.0 : -1.0) * sh.rotor_offset * R_BP.col(2);
        parts.emplace_back(fcl::CollisionObjectd(disc, pose(R_WB * R_BP, p_W + R_WB * c_B)), kPartRotor1Upper + 2 * i + j);
      }
    }
    const Eigen::Matrix3d R_rod = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), rod_B).toRotationMatrix();
    parts.emplace_back(fcl::CollisionObjectd(rod, pose(R_WB * R_rod, p_W + R_WB * (v.tool.rod_base_B + rod_B / 2))),
                       kPartToolRod);
    for (int exclude = 0; exclude < 2; ++exclude) {
      double best = INFINITY;
      int best_part = -1;
      bool touching = false;  // a part other than the tip at distance <= 0
      for (auto& [part, id] : parts)
        for (auto& o : objects) {
          fcl::DistanceRequestd req;
          req.gjk_solver_type = fcl::GST_INDEP;
          req.distance_tolerance = 1e-9;
          fcl::DistanceResultd res;
          fcl::distance(&o, &part, req, res);
          const double d = std::max(res.min_distance, 0.0);  // -1: intersecting
          touching = touching || d <= 0.0;
          if (d < best) best = d, best_part = id;
        }
      if (!exclude) {
        fcl::CollisionObjectd tip(point, pose(Eigen::Matrix3d::Identity(), p_W + R_WB * v.tool.contact.p_BT));
        const Eigen::Vector3d c_T = p_W + R_WB * v.tool.contact.p_BT;
        for (std::size_t k = 0; k < objects.size(); ++k) {
          fcl::DistanceRequestd req;
          fcl::DistanceResultd res;
          fcl::distance(&objects[k], &tip, req, res);
          // A point inside a primitive (FCL -1): the world's point query is signed there
          // (docs/world.md), the ground box's and the ball's closed forms.
          double inside = 0.0;
          if (res.min_distance < 0.0 && k == 1) {
            const Eigen::Vector3d q = (c_T - ground.pose.position_W).cwiseAbs() - Eigen::Vector3d(10, 10, 0.5);
            inside = q.maxCoeff();
          } else if (res.min_distance < 0.0 && k == 2) {
            inside = (c_T - ball.pose.position_W).norm() - 0.4;
          }
          const double d = (res.min_distance < 0.0 ? inside : res.min_distance) - v.tool.contact.tip_radius;
          if (d < best) best = d, best_part = kPartToolTip;
        }
      }
      ClearanceResult out;
      w.clearance(x, exclude == 1, out);
      // Tolerance: GJK's (1e-9 on both sides; the searches visit the triangles in other orders).
      EXPECT_NEAR(out.distance, best, 1e-8) << trial << " part " << out.part << " ref part " << best_part;
      if (best > 0.0) {
        EXPECT_EQ(out.part, best_part) << trial << " " << out.distance << " " << best;
      }
      EXPECT_EQ(out.collision, touching) << trial;
      collisions += out.collision ? 1 : 0;
    }
  }
  EXPECT_GT(collisions, 10);  // touching states were sampled
}

// ---- rotor discs ---------------------------------------------------------------------------

TEST(WorldParts, RotorDiscsFollowTheGimbals) {
  // Hand geometry: u_i = R_y(alpha) R_x(beta) e_z = (sin a cos b, -sin b, cos a cos b); the upper
  // disc's centre p_BAi + offset u_i, the lower's p_BAi - offset u_i. A small sphere primitive on
  // the disc's axis beyond its face is at distance D - thickness/2 from that disc only; one in the
  // disc's plane at radius R + D is at D from its rim: both fail if the axis is wrong.
  VehicleParams v;
  v.shapes.body_size = Eigen::Vector3d::Constant(0.02);
  const double off = v.shapes.rotor_offset, R = v.shapes.rotor_radius, t = v.shapes.rotor_thickness;
  const double D = 0.02, s = 0.001;
  const Eigen::Vector3d p_W(1, 2, 3);
  const Eigen::Quaterniond q_WB(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -1).normalized()));
  StateVector x = stateAt(p_W, q_WB);
  const double alpha[4] = {0.3, -1.2, 2.5, 0.0}, beta[4] = {-0.4, 0.9, 0.2, -1.3};
  for (int i = 0; i < 4; ++i) x[idx::kAlpha + i] = alpha[i], x[idx::kBeta + i] = beta[i];
  for (int i = 0; i < 4; ++i) {
    const double a = alpha[i], b = beta[i];
    const Eigen::Vector3d u(std::sin(a) * std::cos(b), -std::sin(b), std::cos(a) * std::cos(b));
    const Eigen::Vector3d e_perp = u.cross(Eigen::Vector3d::UnitX()).normalized();  // in the disc plane
    for (int j = 0; j < 2; ++j) {
      const double sign = j == 0 ? 1.0 : -1.0;
      const Eigen::Vector3d c_B = v.arm_positions[i] + sign * off * u;
      const Eigen::Vector3d probes[2] = {c_B + sign * (t / 2 + D + s) * u, c_B + (R + D + s) * e_perp};
      for (const Eigen::Vector3d& probe_B : probes) {
        WorldConfig cfg;
        Primitive p;
        p.name = "probe";
        p.kind = Primitive::Kind::kSphere;
        p.radius = s;
        p.pose.position_W = p_W + q_WB * probe_B;
        cfg.primitives.push_back(p);
        World w(cfg, v);
        ClearanceResult out;
        w.clearance(x, true, out);
        EXPECT_EQ(out.part, kPartRotor1Upper + 2 * i + j) << i << " " << j;
        EXPECT_NEAR(out.distance, D, 1e-6) << i << " " << j;
      }
    }
  }
}

// ---- collision -----------------------------------------------------------------------------

TEST(WorldParts, CollisionWhenTouchingNotOneMillimetreAway) {
  VehicleParams v;
  v.tool.contact.enabled = true;
  WorldConfig cfg;
  cfg.meshes.push_back(placed(planeMesh(5.0, 10), Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()));
  World w(cfg, v);
  // The lowest part at zero attitude: the body's bottom face (the discs are 0.005 + 0.03 above... below:
  // lower discs at -rotor_offset - thickness/2 = -0.035 > body bottom -0.05).
  const double bottom = v.shapes.body_size.z() / 2;
  ClearanceResult out;
  w.clearance(stateAt(Eigen::Vector3d(0.1, 0.2, bottom + 1e-3)), true, out);
  EXPECT_FALSE(out.collision);
  EXPECT_EQ(out.part, kPartBody);
  EXPECT_NEAR(out.distance, 1e-3, 1e-9);
  w.clearance(stateAt(Eigen::Vector3d(0.1, 0.2, bottom - 1e-3)), true, out);
  EXPECT_TRUE(out.collision);
  EXPECT_EQ(out.collision_part, kPartBody);
  EXPECT_EQ(out.collision_object, 0);
  EXPECT_LE(out.distance, 0.0);
  // A lower disc tilted into the plane, the body clear.
  StateVector x = stateAt(Eigen::Vector3d(0, 0, bottom + 0.02));
  x[idx::kBeta + 2] = 1.2;  // arm 3's discs swing down to about 0.1 m below the arm
  w.clearance(x, true, out);
  EXPECT_TRUE(out.collision);
  EXPECT_TRUE(out.collision_part == kPartRotor1Upper + 4 || out.collision_part == kPartRotor1Upper + 5);
  // The tool tip pressed into the plane is not a collision; its clearance is signed.
  const Eigen::Vector3d& p_BT = v.tool.contact.p_BT;
  const Eigen::Quaterniond down(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()));  // x_B points down
  const double pen = 2e-3;
  const Eigen::Vector3d tip(0.0, 0.0, v.tool.contact.tip_radius - pen);
  w.clearance(stateAt(tip - down * p_BT, down), false, out);
  EXPECT_FALSE(out.collision);
  EXPECT_EQ(out.part, kPartToolTip);
  EXPECT_NEAR(out.distance, -pen, 1e-12);
}

// ---- Must show 2(f): the contact patch ------------------------------------------------------

namespace {

// Over random tip centres near a surface and random points in each patch's validity ball with the
// tip centre outside the world (penetration below the tip radius): either no contact is possible
// there and the patch's gap is positive, or the patch's gap is within `tolerance` of the world's
// (brute force, or a closed form). Returns how many samples were in the
// "near" case (to show the bound was exercised).
template <typename TrueDistance>
int checkPatch(const World& w, const std::vector<Eigen::Vector3d>& centres, double r, double tolerance,
               TrueDistance true_distance, std::mt19937& rng, bool exact_everywhere = false) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int near = 0;
  for (const Eigen::Vector3d& p_T : centres) {
    ContactPatch patch;
    w.refreshPatch(p_T, r, patch);
    EXPECT_TRUE(patch.valid);
    EXPECT_NEAR(patch.planes[0].normal_W.norm(), 1.0, 1e-12);
    EXPECT_GT(patch.radius, 0.0);
    for (int k = 0; k < 20; ++k) {
      const double rho = std::min(patch.radius, 5 * r);  // sample near the surface (the plane: inf)
      const Eigen::Vector3d p = p_T + rho * std::cbrt(u(rng)) * randomUnit(rng);
      const double g_patch = patchGap(patch, p, r), g_true = true_distance(p) - r;
      if (g_true < -r) continue;  // the tip centre inside the world: beyond the contact model's domain
      const bool near_here = g_true <= 0.0 || g_patch <= 0.0;
      near += near_here ? 1 : 0;
      if (near_here || exact_everywhere) {
        EXPECT_NEAR(g_patch, g_true, tolerance) << p_T.transpose() << " / " << p.transpose();
      }
    }
  }
  return near;
}

// Tip centres at heights in [0.2 r, 3 r] above random surface points (through the mesh itself).
std::vector<Eigen::Vector3d> centresNear(const World& w, const Eigen::Vector3d& inside, double spread, double r,
                                         std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d far = inside + spread * randomUnit(rng);
    Eigen::Vector3d q;
    pointDistance(w, far, &q);
    out.push_back(q + (0.2 + 2.8 * u(rng)) * r * (far - q).normalized());
  }
  return out;
}

}  // namespace

TEST(WorldPatch, ExactOnPlanarFacets) {
  std::mt19937 rng(21);
  const double r = 0.01;
  const Eigen::Quaterniond q = randomRotation(rng);
  WorldConfig cfg;
  cfg.meshes.push_back(placed(planeMesh(1.0, 16), Eigen::Vector3d(0.1, 0.2, 0.3), q));
  World w(cfg, VehicleParams{});
  std::uniform_real_distribution<double> u(-0.8, 0.8), h(0.2 * r, 3 * r);
  std::vector<Eigen::Vector3d> centres;
  for (int i = 0; i < 200; ++i) centres.push_back(Eigen::Vector3d(0.1, 0.2, 0.3) + q * Eigen::Vector3d(u(rng), u(rng), h(rng)));
  // The sheet bounds the half-space below it: the distance is signed (negative below).
  const MeshPlacement& m = cfg.meshes[0];
  const Eigen::Vector3d n = q * Eigen::Vector3d::UnitZ();
  auto signed_brute = [&](const Eigen::Vector3d& p) {
    return std::copysign(bruteDistance(m, p), n.dot(p - Eigen::Vector3d(0.1, 0.2, 0.3)));
  };
  const int near = checkPatch(w, centres, r, 1e-12, signed_brute, rng, true);
  EXPECT_GT(near, 500);
  // A convex box of planar facets (12 triangles): exact in the face interiors, within the
  // tolerance near its edges.
  WorldConfig box_cfg;
  TriangleMesh box;
  for (int k = 0; k < 8; ++k) box.vertices.emplace_back(k & 1 ? 0.5 : -0.5, k & 2 ? 0.3 : -0.3, k & 4 ? 0.2 : -0.2);
  const int f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                        {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : f) box.triangles.emplace_back(t[0], t[1], t[2]);
  box_cfg.meshes.push_back(placed(box, Eigen::Vector3d(1, 1, 1), randomRotation(rng)));
  World wb(box_cfg, VehicleParams{});
  const MeshPlacement& mb = box_cfg.meshes[0];
  EXPECT_GT(checkPatch(wb, centresNear(wb, Eigen::Vector3d(1, 1, 1), 2.0, r, rng), r, kPatchTolerance,
                       [&](const Eigen::Vector3d& p) { return signedBruteConvex(mb, p); }, rng),
            500);
}

TEST(WorldPatch, CurvedMeshesWithinTheDocumentedBound) {
  std::mt19937 rng(22);
  const double r = 0.01;
  const TriangleMesh meshes[2] = {sphereMesh(0.5, 16, 32), cylinderMesh(0.4, 1.0, 64)};
  for (const TriangleMesh& mesh : meshes) {
    WorldConfig cfg;
    cfg.meshes.push_back(placed(mesh, Eigen::Vector3d(0, 0, 1), randomRotation(rng)));
    World w(cfg, VehicleParams{});
    const MeshPlacement& m = cfg.meshes[0];
    EXPECT_GT(checkPatch(w, centresNear(w, Eigen::Vector3d(0, 0, 1), 2.0, r, rng), r, kPatchTolerance,
                         [&](const Eigen::Vector3d& p) { return signedBruteConvex(m, p); }, rng),
              500);
  }
}

TEST(WorldPatch, AnalyticPrimitivesWithinTheDocumentedBound) {
  std::mt19937 rng(23);
  const double r = 0.01;
  const Eigen::Quaterniond q = randomRotation(rng);
  const Eigen::Vector3d c(0.5, -0.5, 1.0);
  const Eigen::Matrix3d R = q.toRotationMatrix();
  for (int kind = 0; kind < 4; ++kind) {
    Primitive p;
    p.name = "p";
    p.kind = static_cast<Primitive::Kind>(kind);
    p.pose.position_W = c;
    p.pose.q_WO = q;
    p.size = Eigen::Vector3d(0.6, 0.4, 0.3);
    p.radius = 0.7;
    p.length = 0.9;
    WorldConfig cfg;
    cfg.primitives.push_back(p);
    World w(cfg, VehicleParams{});
    auto exact = [&](const Eigen::Vector3d& x) {
      const Eigen::Vector3d l = R.transpose() * (x - c);
      switch (p.kind) {
        case Primitive::Kind::kPlane: return l.z();
        case Primitive::Kind::kBox: {
          const Eigen::Vector3d e = l.cwiseAbs() - p.size / 2;
          return e.maxCoeff() < 0.0 ? e.maxCoeff() : e.cwiseMax(0.0).norm();
        }
        case Primitive::Kind::kSphere: return l.norm() - p.radius;
        case Primitive::Kind::kCylinder:
          if (l.head<2>().norm() < p.radius && std::abs(l.z()) < p.length / 2)
            return std::max(l.head<2>().norm() - p.radius, std::abs(l.z()) - p.length / 2);
          return std::hypot(std::max(l.head<2>().norm() - p.radius, 0.0), std::max(std::abs(l.z()) - p.length / 2, 0.0));
      }
      return 0.0;
    };
    std::vector<Eigen::Vector3d> centres = centresNear(w, c, 3.0, r, rng);
    EXPECT_GT(checkPatch(w, centres, r, kPatchTolerance, exact, rng), 500) << kind;
  }
}

TEST(WorldPatch, EmptyWorldFarBallAndGeneralFloor) {
  const double r = 0.01;
  World empty(WorldConfig{}, VehicleParams{});
  ContactPatch patch;
  empty.refreshPatch(Eigen::Vector3d(0, 0, 1), r, patch);
  EXPECT_FALSE(patch.valid);
  ClearanceResult out;
  empty.clearance(stateAt(Eigen::Vector3d(0, 0, 1)), false, out);
  EXPECT_EQ(out.part, -1);
  EXPECT_FALSE(out.collision);
  EXPECT_TRUE(std::isinf(out.distance));
  // A meshed sphere: far from it the ball is (d - r)/2; near, at least the general radius
  // -e + sqrt(e (e + 2 d)) (0.44 mm at d = 1 cm), both about the tip centre.
  WorldConfig cfg;
  cfg.meshes.push_back(placed(sphereMesh(0.5, 16, 32), Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()));
  World w(cfg, VehicleParams{});
  const Eigen::Vector3d p_far(0.3, 0.4, 1.5);
  w.refreshPatch(p_far, r, patch);
  const double d_far = bruteDistance(cfg.meshes[0], p_far);
  EXPECT_TRUE(patch.valid);
  EXPECT_EQ(patch.centre_W, p_far);
  EXPECT_NEAR(patch.radius, (d_far - r) / 2, 1e-12);
  const Eigen::Vector3d p_near = Eigen::Vector3d(0.3, 0.4, 1.0).normalized() * 0.51;
  w.refreshPatch(p_near, r, patch);
  const double d = bruteDistance(cfg.meshes[0], p_near), e = kPatchTolerance;
  EXPECT_GE(patch.radius, -e + std::sqrt(e * (e + 2 * d)) - 1e-15);
  EXPECT_NEAR(patchGap(patch, p_near, r), d - r, 1e-12);  // exact at the centre
}

// ---- mesh files ----------------------------------------------------------------------------

namespace {

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("morpheus_world_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(path / name, std::ios::binary) << text;
    return (path / name).string();
  }
};

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

// A glTF 2.0 file (JSON, buffer embedded) with three vertices drawn in `mode` (4 triangles, 0 points).
std::string gltf(const std::vector<Eigen::Vector3f>& v, int mode) {
  std::string bytes(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(Eigen::Vector3f));
  Eigen::Vector3f lo = v[0], hi = v[0];
  for (const auto& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  auto arr = [](const Eigen::Vector3f& p) {
    return "[" + std::to_string(p.x()) + "," + std::to_string(p.y()) + "," + std::to_string(p.z()) + "]";
  };
  return R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":)" +
         std::to_string(mode) + R"(}]}],"buffers":[{"byteLength":)" + std::to_string(bytes.size()) +
         R"(,"uri":"data:application/octet-stream;base64,)" + base64(bytes) +
         R"("}],"bufferViews":[{"buffer":0,"byteLength":)" + std::to_string(bytes.size()) +
         R"(}],"accessors":[{"bufferView":0,"componentType":5126,"count":)" + std::to_string(v.size()) +
         R"(,"type":"VEC3","min":)" + arr(lo) + R"(,"max":)" + arr(hi) + "}]}";
}

void expectInputError(const std::string& file, const std::string& reason) {
  try {
    loadMesh(file, "scenario.yaml:3:7");
    ADD_FAILURE() << "no error for " << file;
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("scenario.yaml:3:7"), std::string::npos) << msg;
    EXPECT_NE(msg.find(file), std::string::npos) << msg;
    EXPECT_NE(msg.find(reason), std::string::npos) << msg;
  }
}

}  // namespace

TEST(WorldMesh, ObjAndStlAreZUpWithNodeTransformsAndEveryMesh) {
  TempDir dir;
  // Two objects in one OBJ: both loaded.
  const std::string obj = dir.write("two.obj",
                                    "o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
                                    "o b\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 4 5 6 7\n");
  const TriangleMesh m = loadMesh(obj, "here");
  EXPECT_EQ(m.triangles.size(), 3u);  // the quad triangulated
  double zmax = -1;
  for (const auto& v : m.vertices) zmax = std::max(zmax, v.z());
  EXPECT_EQ(zmax, 1.0);  // z as written
  const std::string stl = dir.write("t.stl",
                                    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 2\nvertex 1 0 2\n"
                                    "vertex 0 1 2\nendloop\nendfacet\nendsolid t\n");
  const TriangleMesh s = loadMesh(stl, "here");
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_NEAR(s.centroid().z(), 2.0, 1e-12);
  EXPECT_NEAR(s.centroid().x(), 1.0 / 3, 1e-12);
}

TEST(WorldMesh, GltfIsConvertedFromYUp) {
  TempDir dir;
  // z-up (x, y, z) is written (x, z, -y): the z-up triangle (0,0,0), (1,0,0), (0,0,1) (vertical,
  // in the xz plane) is (0,0,0), (1,0,0), (0,1,0) in the file.
  const std::string file = dir.write("t.gltf", gltf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 4));
  const TriangleMesh m = loadMesh(file, "here");
  ASSERT_EQ(m.triangles.size(), 1u);
  Eigen::Vector3d zmax = Eigen::Vector3d::Constant(-1);
  for (const auto& v : m.vertices) zmax = zmax.cwiseMax(v);
  EXPECT_EQ(zmax, Eigen::Vector3d(1, 0, 1));
  // A file point (0, 0, 1) is z-up (0, -1, 0).
  const TriangleMesh n = loadMesh(dir.write("u.gltf", gltf({{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}, 4)), "here");
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  for (const auto& v : n.vertices) lo = lo.cwiseMin(v);
  EXPECT_EQ(lo, Eigen::Vector3d(0, -1, 0));
}

TEST(WorldMesh, BadFilesAreInputErrorsNamingWhereAndFile) {
  TempDir dir;
  expectInputError((dir.path / "missing.glb").string(), "not found");
  expectInputError(dir.write("notes.obj", "this is not a mesh, only some words\n"), "mesh");
  expectInputError(dir.write("words.glb", "this is not a mesh, only some words\n"), "not a mesh");
  expectInputError(dir.write("empty.stl", ""), "not a mesh");
  expectInputError(dir.write("points.gltf", gltf({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 0)), "no triangles");
  expectInputError(dir.path.string(), "not a supported mesh format");
}
}  // namespace test_world
