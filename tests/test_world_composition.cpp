// The world under composition (docs/world.md "Several objects", "Sidedness", "Collision at every
// tick"): the contact as a set of planes (one per object within reach), a normal that never
// flips while the tip is in contact, collision checked at every tick and between ticks, through
// the library and through the command line (the reproductions of wall_press beside a ground
// plane and on a box floor, a one-sided mesh sheet, a thin pole crossed between two log rows).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "morpheus/integrate/integrator.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/world/fcl_query.hpp"
#include "morpheus/world/world.hpp"

namespace fs = std::filesystem;
using namespace morpheus;
using Eigen::Vector3d;

#include "cli_util.hpp"
namespace test_world_composition {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

constexpr double kDt = 1e-3;
constexpr double kG = 9.81;
const fs::path kSourceDir = MORPHEUS_SOURCE_DIR;

// A tool whose tip sphere (radius 2 cm) is centred at the centre of mass: the contact force has
// no moment, the vehicle is a point mass for the contact (rotors off).
VehicleParams pointTip(double friction = 0.0, double damping = 0.5, double stiffness = 2e4) {
  VehicleParams p;
  p.tool.contact.enabled = true;
  p.tool.contact.p_BT = Vector3d::Zero();
  p.tool.contact.tip_radius = 0.02;
  p.tool.contact.friction = friction;
  p.tool.contact.damping = damping;
  p.tool.contact.stiffness = stiffness;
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

Primitive planeAt(const std::string& name, const Vector3d& point, const Vector3d& normal) {
  Primitive p;
  p.name = name;
  p.kind = Primitive::Kind::kPlane;
  p.pose.position_W = point;
  p.pose.q_WO = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), normal.normalized());
  return p;
}

Primitive boxAt(const std::string& name, const Vector3d& centre, const Vector3d& size) {
  Primitive p;
  p.name = name;
  p.kind = Primitive::Kind::kBox;
  p.pose.position_W = centre;
  p.size = size;
  return p;
}

Primitive poleAt(const std::string& name, const Vector3d& centre, double radius, double length) {
  Primitive p;
  p.name = name;
  p.kind = Primitive::Kind::kCylinder;
  p.pose.position_W = centre;
  p.radius = radius;
  p.length = length;
  return p;
}

// The lamp post mesh (meshes/lamp_post.glb) beside a crate: the coherence tests' world.
WorldConfig lampPostAndCrate() {
  WorldConfig cfg;
  MeshPlacement post;
  post.name = "lamp_post";
  post.mesh = std::make_shared<const TriangleMesh>(loadMesh((kSourceDir / "meshes" / "lamp_post.glb").string(), "test"));
  cfg.meshes.push_back(post);
  cfg.primitives.push_back(boxAt("crate", Vector3d(0.9, 0.4, 0.3), Vector3d(0.4, 0.4, 0.6)));
  return cfg;
}

// A one-sided square sheet of two triangles, side 2 h, in the plane through c with normal n.
MeshPlacement sheet(const std::string& name, const Vector3d& c, const Vector3d& n, double h) {
  auto m = std::make_shared<TriangleMesh>();
  m->vertices = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
  m->triangles = {{0, 1, 2}, {0, 2, 3}};
  MeshPlacement p;
  p.name = name;
  p.mesh = m;
  p.pose.position_W = c;
  p.pose.q_WO = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), n.normalized());
  return p;
}

}  // namespace

// ---- Contact as a set ------------------------------------------------------------------------

// Two planes and a floor box: wherever the tip centre is, every object whose surface is within
// reach of the ball contributes a plane whose gap equals that object's exact distance minus r at
// every point of the ball (planar faces: exact), and objects out of the set cannot be reached
// within the ball. The plane's ball is finite once there are two objects (it was infinite).
TEST(ContactSet, EveryObjectWithinReachHasItsPlane) {
  const double r = 0.02;
  WorldConfig cfg;
  cfg.primitives.push_back(planeAt("ground", Vector3d::Zero(), Vector3d::UnitZ()));
  cfg.primitives.push_back(planeAt("wall", Vector3d(1.5, 0, 0), -Vector3d::UnitX()));
  cfg.primitives.push_back(boxAt("step", Vector3d(0, 1.5, 0.25), Vector3d(4.0, 1.0, 0.5)));
  World w(cfg, pointTip());
  const auto exact = [](int o, const Vector3d& p) {
    if (o == 0) return p.z();
    if (o == 1) return 1.5 - p.x();
    const Vector3d q = p - Vector3d(0, 1.5, 0.25), h(2.0, 0.5, 0.25);
    const Vector3d out = (q.cwiseAbs() - h).cwiseMax(0.0);
    const double in = std::min(0.0, (q.cwiseAbs() - h).maxCoeff());
    return out.norm() + in;
  };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int multi = 0, samples_near = 0;
  for (int i = 0; i < 400; ++i) {
    // Tip centres near the ground-wall edge, the step and the corner they make.
    const Vector3d p_T(1.5 - 0.3 * u(rng), 0.5 + 0.6 * u(rng), 0.3 * u(rng) + r * 0.5);
    bool outside = true;
    for (int o = 0; o < 3; ++o) outside = outside && exact(o, p_T) > 0.0;
    if (!outside) continue;
    ContactPatch patch;
    w.refreshPatch(p_T, r, patch);
    ASSERT_TRUE(patch.valid);
    ASSERT_TRUE(std::isfinite(patch.radius));
    ASSERT_GT(patch.radius, 0.0);
    multi += patch.count >= 2;
    bool in_set[3] = {false, false, false};
    for (int k = 0; k < patch.count; ++k) in_set[patch.planes[k].feature] = true;
    for (int j = 0; j < 20; ++j) {
      const Vector3d dir = Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
      const Vector3d p = p_T + patch.radius * std::cbrt(u(rng)) * dir;
      for (int o = 0; o < 3; ++o) {
        const double g_true = exact(o, p) - r;
        if (!in_set[o]) {
          EXPECT_GT(g_true, 0.0) << "object " << o << " reachable but not in the set";
          continue;
        }
        for (int k = 0; k < patch.count; ++k) {
          if (patch.planes[k].feature != o) continue;
          const double g_patch = patch.planes[k].normal_W.dot(p - patch.planes[k].point_W) - r;
          if (g_true < -r) continue;  // the centre inside: beyond the model's domain
          // The step's box has edges: there the general bound applies (kPatchTolerance).
          if (g_true <= 0.0 || g_patch <= 0.0) {
            ++samples_near;
            EXPECT_NEAR(g_patch, g_true, kPatchTolerance) << o << " at " << p.transpose();
          } else {
            EXPECT_LE(g_patch, g_true + 1e-12);  // convex objects: the plane never lies beyond them
          }
        }
      }
    }
  }
  EXPECT_GT(multi, 100);
  EXPECT_GT(samples_near, 500);
}

// A tip resting in the corner of three planes (x = 0, y = 0, z = 0 faces of a room, friction
// off, gravity along -(1,1,1)): the force is the sum of three planes' forces, each one k d^e with
// d the same for all by symmetry, so at rest 3 k d^e / sqrt(3) = m g, i.e. d = (m g / (sqrt(3) k))^(1/e).
// Two planes (an edge, gravity along -(1,1,0)): d = (m g / (sqrt(2) k))^(1/e).
TEST(ContactSet, EdgeAndCornerRestOnTwoAndThreePlanes) {
  for (const int planes : {2, 3}) {
    SCOPED_TRACE(planes);
    const VehicleParams v = pointTip(0.0, /*damping=*/30.0);
    Vector3d down = planes == 3 ? Vector3d(-1, -1, -1) : Vector3d(-1, -1, 0);
    down.normalize();
    const Model model(v, false, kG * down);
    WorldConfig cfg;
    cfg.primitives.push_back(planeAt("x0", Vector3d::Zero(), Vector3d::UnitX()));
    cfg.primitives.push_back(planeAt("y0", Vector3d::Zero(), Vector3d::UnitY()));
    if (planes == 3) cfg.primitives.push_back(planeAt("z0", Vector3d::Zero(), Vector3d::UnitZ()));
    else cfg.primitives.push_back(planeAt("z_far", Vector3d(0, 0, -5), Vector3d::UnitZ()));
    World w(cfg, v);
    IntegratorConfig ic;
    ic.method = IntegratorMethod::kCvodeBdf;
    Integrator integ(model, ic);
    integ.setContactSurface(&w);
    const double r = v.tool.contact.tip_radius;
    StateVector x = bodyState(Vector3d(r + 0.01, r + 0.02, r + 0.03), Vector3d::Zero());
    const ActuatorCommand cmd;
    int in_contact_max = 0;
    for (long k = 0; k < 3000; ++k) {
      ASSERT_TRUE(integ.advance(k * kDt, (k + 1) * kDt, cmd, x)) << integ.error();
      ContactSample s;
      contactSampleAt(model, integ.contactPatch(), x.data(), s);
      in_contact_max = std::max(in_contact_max, s.planes_in_contact);
      // Never pulling: the force has no component into any of the planes' outsides' opposite.
      for (int i = 0; i < 3; ++i) EXPECT_GE(s.f_W[i], -1e-9) << k;
    }
    EXPECT_EQ(in_contact_max, planes);
    const ContactParams& c = v.tool.contact;
    const double d = std::pow(model.mass * kG / (std::sqrt(double(planes)) * c.stiffness), 1.0 / c.exponent);
    const Vector3d p = x.segment<3>(idx::kP);
    for (int i = 0; i < planes; ++i) EXPECT_NEAR(p[i], r - d, 1e-3 * d) << i;
    EXPECT_LT(x.segment<3>(idx::kV).norm(), 1e-5);
  }
}

// ---- Sidedness ---------------------------------------------------------------------------------

// A tip driven through a one-sided mesh sheet (4 m/s down onto a horizontal sheet: 24 J, a Hertz
// penetration of about 10 cm, five tip radii: the centre crosses the surface): the sheet's plane
// keeps its normal (+z) all the while the tip is in contact, the force never points down (into
// the sheet), and the tip is pushed back until its centre is above the sheet again, resting at
// the static penetration (m g / k)^(1/e) = 1.3 cm < r, as on a plane primitive at the same place.
TEST(Sidedness, OneSidedSheetNeverPulls) {
  for (const bool mesh : {true, false}) {
    SCOPED_TRACE(mesh ? "mesh sheet" : "plane");
    const VehicleParams v = pointTip(0.3, 0.5);
    const Model model(v, false, Vector3d(0, 0, -kG));
    WorldConfig cfg;
    if (mesh) cfg.meshes.push_back(sheet("sheet", Vector3d::Zero(), Vector3d::UnitZ(), 3.0));
    else cfg.primitives.push_back(planeAt("ground", Vector3d::Zero(), Vector3d::UnitZ()));
    World w(cfg, v);
    IntegratorConfig ic;
    ic.method = IntegratorMethod::kArkodeErk;
    Integrator integ(model, ic);
    integ.setContactSurface(&w);
    const double r = v.tool.contact.tip_radius;
    StateVector x = bodyState(Vector3d(0.1, 0.2, 0.05), Vector3d(0.3, 0.0, -4.0));
    const ActuatorCommand cmd;
    double deepest = 0.0, z_min = INFINITY;
    for (long k = 0; k < 3000; ++k) {
      ASSERT_TRUE(integ.advance(k * kDt, (k + 1) * kDt, cmd, x)) << integ.error();
      ContactSample s;
      contactSampleAt(model, integ.contactPatch(), x.data(), s);
      const ContactPatch& patch = *integ.contactPatch();
      for (int i = 0; i < patch.count; ++i) EXPECT_GT(patch.planes[i].normal_W.z(), 0.999) << k;
      EXPECT_GE(s.f_W.z(), 0.0) << k;
      deepest = std::max(deepest, s.penetration);
      z_min = std::min(z_min, x[idx::kP + 2]);
    }
    EXPECT_GT(deepest, 2.0 * r);   // the centre went through the surface ...
    EXPECT_LT(z_min, -r);
    // ... and was pushed back out, never pulled on through: at rest, centre above the sheet.
    const ContactParams& c = v.tool.contact;
    const double d_static = std::pow(model.mass * kG / c.stiffness, 1.0 / c.exponent);
    EXPECT_NEAR(x[idx::kP + 2], r - d_static, 0.1 * d_static);
    EXPECT_GT(x[idx::kP + 2], 0.0);
  }
}

// ---- Collision between ticks -----------------------------------------------------------------------

// A 1 cm pole between two states 0.6 m apart (a vehicle at 4 m/s over 0.15 s, or a very long
// tick): both ends are clear, the sweep finds the collision, at the fraction where a brute-force
// scan of 20000 interpolated states first touches; a motion beside the pole finds none.
TEST(CollisionSweep, ThinPoleBetweenTwoClearStates) {
  VehicleParams v;
  WorldConfig cfg;
  cfg.primitives.push_back(poleAt("pole", Vector3d(0.3, 0.0, 1.0), 0.005, 3.0));
  World w(cfg, v);
  const StateVector x0 = bodyState(Vector3d(0.0 - 0.3 + 0.3 - 0.35, 0.02, 1.0), Vector3d::Zero());
  StateVector x1 = x0;
  x1[idx::kP] += 1.3;
  ClearanceResult c0, c1;
  w.clearance(x0, true, c0);
  w.clearance(x1, true, c1);
  ASSERT_GT(c0.distance, 0.0);
  ASSERT_GT(c1.distance, 0.0);
  SweepResult sw;
  w.sweep(x0, x1, -1.0, sw);
  ASSERT_TRUE(sw.collision);
  EXPECT_EQ(sw.object, 0);
  // Brute force: the first of 20000 states along the motion that touches.
  double first = -1.0;
  for (int i = 0; i <= 20000 && first < 0.0; ++i) {
    StateVector x = x0;
    x[idx::kP] = x0[idx::kP] + 1.3 * i / 20000.0;
    ClearanceResult c;
    w.clearance(x, true, c);
    if (c.distance <= 0.0) first = i / 20000.0;
  }
  ASSERT_GE(first, 0.0);
  // Conservative: never after the first touch; before it by at most the touch distance.
  EXPECT_LE(sw.fraction, first + 1e-12);
  EXPECT_GE(sw.fraction, first - 1.0 / 20000.0 - kSweepTouch / 1.3);
  // Beside the pole (0.5 m off the line): clear, with the end's clearance exact.
  StateVector y0 = x0, y1 = x1;
  y0[idx::kP + 1] = y1[idx::kP + 1] = 0.8;
  w.sweep(y0, y1, -1.0, sw);
  EXPECT_FALSE(sw.collision);
  w.clearance(y1, true, c1);
  EXPECT_EQ(sw.end_distance, c1.distance);
}

// The motion bound holds: over random motions with rotation and gimbal changes, no point of any
// part (sampled on the parts' surfaces through their clearance to a far plane in many directions)
// moves more than motionBound.
TEST(CollisionSweep, MotionBoundCoversEveryPart) {
  VehicleParams v;
  v.tool.contact.enabled = true;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const Vector3d n = Vector3d(u(rng), u(rng), u(rng)).normalized();
    WorldConfig cfg;
    cfg.primitives.push_back(planeAt("far", -5.0 * n, n));  // the plane 5 m off along -n
    World w(cfg, v);
    StateVector x0 = bodyState(Vector3d(u(rng), u(rng), u(rng)), Vector3d::Zero());
    StateVector x1 = bodyState(x0.segment<3>(idx::kP) + 0.05 * Vector3d(u(rng), u(rng), u(rng)), Vector3d::Zero());
    const Eigen::Quaterniond q0(Eigen::AngleAxisd(3 * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized()));
    const Eigen::Quaterniond q1 = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized()));
    x0.segment<4>(idx::kQ) << q0.w(), q0.x(), q0.y(), q0.z();
    x1.segment<4>(idx::kQ) << q1.w(), q1.x(), q1.y(), q1.z();
    for (int a = 0; a < 4; ++a) {
      x0[idx::kAlpha + a] = 0.8 * u(rng), x0[idx::kBeta + a] = 0.8 * u(rng);
      x1[idx::kAlpha + a] = x0[idx::kAlpha + a] + 0.2 * u(rng), x1[idx::kBeta + a] = x0[idx::kBeta + a] + 0.2 * u(rng);
    }
    // The support distance of the whole vehicle along -n changes by at most the bound.
    ClearanceResult c0, c1;
    w.clearance(x0, true, c0);
    w.clearance(x1, true, c1);
    EXPECT_LE(std::abs(c1.distance - c0.distance), w.motionBound(x0, x1) + 1e-12) << i;
  }
}

// ---- Through the command line --------------------------------------------------------------------

namespace {

struct Flight {
  int code = -1;
  std::string output;
  nlohmann::json summary;
  fs::path out;
};

// scenarios/wall_press.yaml with its vehicle path made absolute, `extra` primitives appended to
// the world, and `replace` substitutions applied, run through the CLI.
Flight runWallPress(const TempDir& tmp, const std::string& name, const std::string& extra,
                    const std::vector<std::pair<std::string, std::string>>& replace = {}) {
  std::string text = readFile(kSourceDir / "scenarios" / "wall_press.yaml");
  text = std::regex_replace(text, std::regex("file: vehicles/"), "file: " + (kSourceDir / "scenarios").string() + "/vehicles/");
  for (const auto& [from, to] : replace) text = std::regex_replace(text, std::regex(from), to);
  text = std::regex_replace(text, std::regex("(size: \\[0.1, 3.0, 3.0\\]\\}\n)"), "$1" + extra);
  const fs::path yaml = tmp.path() / (name + ".yaml");
  std::ofstream(yaml) << text;
  Flight f;
  f.out = tmp.path() / name;
  const fs::path log = tmp.path() / (name + ".log");
  const std::string cmd = shellQuote(MORPHEUS_SIM_EXE) + " " + shellQuote(yaml.string()) + " --quiet --out " +
                          shellQuote(f.out.string()) + " >" + shellQuote(log.string()) + " 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  if (status != -1 && WIFEXITED(status)) f.code = WEXITSTATUS(status);
  f.output = readFile(log);
  if (fs::exists(f.out / "summary.json")) f.summary = nlohmann::json::parse(readFile(f.out / "summary.json"));
  return f;
}

double metricOf(const Flight& f, const std::string& metric) {
  for (const auto& e : f.summary["expectations"])
    if (e["metric"] == metric) return e["value"].get<double>();
  ADD_FAILURE() << "no expectation on " << metric << ": " << f.output;
  return NAN;
}

}  // namespace

// wall_press beside a ground plane, and on a 20 x 20 x 1 m box floor: the contact is kept and
// every expectation of the scenario holds; the contact fraction and the mean normal force over
// the press equal the plain run's within 1e-3 (absolute) and 0.5 %: the floor is 1 m below the
// tip, out of reach, so the only change is where the patch is refreshed (a finite ball: CVODE/
// ARKODE restarts at different instants, a change at the integrator's tolerance, not physics).
TEST(ContactSet, WallPressBesideAGroundPlaneAndOnABoxFloor) {
  TempDir tmp;
  const Flight plain = runWallPress(tmp, "plain", "");
  ASSERT_EQ(plain.code, 0) << plain.output;
  const std::string ground = "    - {type: plane, name: ground, position: [0, 0, 0]}\n";
  const std::string floor = "    - {type: box, name: floor, position: [0, 0, -0.5], size: [20, 20, 1]}\n";
  for (const std::string& extra : {ground, floor}) {
    SCOPED_TRACE(extra);
    const Flight f = runWallPress(tmp, extra == ground ? "ground" : "floor", extra);
    ASSERT_EQ(f.code, 0) << f.output;
    EXPECT_EQ(f.summary["status"], "ok");
    for (const auto& e : f.summary["expectations"]) EXPECT_TRUE(e["pass"].get<bool>()) << e.dump();
    EXPECT_NEAR(metricOf(f, "contact_fraction"), metricOf(plain, "contact_fraction"), 1e-3);
    EXPECT_NEAR(metricOf(f, "mean_normal_force"), metricOf(plain, "mean_normal_force"),
                5e-3 * metricOf(plain, "mean_normal_force"));
    EXPECT_NEAR(metricOf(f, "max_penetration"), metricOf(plain, "max_penetration"),
                5e-3 * metricOf(plain, "max_penetration"));
  }
}

// The wall as a one-sided mesh sheet (an OBJ written here), pressed ten times harder than the
// scenario does on a contact 40 times softer: the tip centre crosses the sheet. The force on the
// vehicle never points into the wall (fc_x <= 0 on every row), and the crossing is reported as
// the rod's collision (penetration beyond the tip radius: the rod ends at the tip centre).
TEST(Sidedness, PressedThroughAMeshSheetIsACollisionNeverAPull) {
  TempDir tmp;
  const fs::path obj = tmp.path() / "sheet.obj";
  std::ofstream(obj) << "v 0 -1.5 0\nv 0 1.5 0\nv 0 1.5 3\nv 0 -1.5 3\nf 1 2 3\nf 1 3 4\n";
  const std::string mesh = "  meshes:\n    - {file: " + obj.string() + ", name: sheet, position: [1.5, 0, 0]}\n";
  const Flight f = runWallPress(
      tmp, "sheet", "",
      {{"tool: \\{enabled: true\\}", "tool: {enabled: true, stiffness: 500}"},
       {"position: \\[1.14, 0.0, 1.0\\]", "position: [2.5, 0.0, 1.0]"},
       {"world:\n  primitives:\n    - \\{type: box, name: wall, position: \\[1.55, 0.0, 1.5\\], size: \\[0.1, 3.0, 3.0\\]\\}\n",
        "world:\n  stop_on_collision: false\n" + mesh}});
  ASSERT_TRUE(f.summary.is_object()) << f.output;
  std::ifstream csv(f.out / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) head.push_back(cell);
  }
  const auto col = [&](const std::string& n) { return static_cast<int>(std::find(head.begin(), head.end(), n) - head.begin()); };
  const int fx = col("fc_x"), pen = col("penetration");
  ASSERT_LT(fx, static_cast<int>(head.size()));
  double deepest = 0.0;
  int rows = 0;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
    EXPECT_LE(v[fx], 1e-9) << "row " << rows;
    deepest = std::max(deepest, v[pen]);
    ++rows;
  }
  EXPECT_GT(rows, 100);
  EXPECT_GT(deepest, 0.01);  // beyond the tip radius: the centre crossed
  EXPECT_GE(f.summary["collisions_total"].get<long>(), 1) << f.output;
  ASSERT_FALSE(f.summary["collisions"].empty()) << f.output;
  EXPECT_EQ(f.summary["collisions"][0]["part"], "tool_rod") << f.summary["collisions"].dump();
}

// A 1 cm pole across the path of a flight at 4 m/s, logged at 2 Hz (rows 2 m apart): the
// collision is reported (status collision, the body or a rotor against the pole) at a time
// between the log rows, where the vehicle's position is at the pole.
TEST(CollisionSweep, PoleCrossedBetweenTwoLogRowsIsReported) {
  TempDir tmp;
  const std::string yaml = R"(name: pole_crossing
duration: 4.0
vehicle:
  file: )" + (kSourceDir / "scenarios" / "vehicles" / "morpheus.yaml").string() + R"(
initial_state:
  position: [0.0, 0.0, 1.0]
  velocity: [4.0, 0.0, 0.0]
controller:
  type: geometric
  rate: 1000
trajectory:
  type: poses
  points:
    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0, 0, 0]}
    - {t: 4.0, position: [16.0, 0.0, 1.0], rpy: [0, 0, 0]}
world:
  primitives:
    - {type: cylinder, name: pole, position: [7.9, 0.0, 1.0], radius: 0.005, length: 4.0}
output:
  log_rate: 2
)";
  const fs::path file = tmp.path() / "pole.yaml";
  std::ofstream(file) << yaml;
  const fs::path out = tmp.path() / "out";
  const std::string cmd = shellQuote(MORPHEUS_SIM_EXE) + " " + shellQuote(file.string()) + " --quiet --out " +
                          shellQuote(out.string()) + " >/dev/null 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const nlohmann::json s = nlohmann::json::parse(readFile(out / "summary.json"));
  EXPECT_EQ(s["status"], "collision");
  ASSERT_GE(s["collisions"].size(), 1u) << s.dump();
  const auto& c = s["collisions"][0];
  EXPECT_EQ(c["object"], "pole");
  const double t = c["time"].get<double>();
  EXPECT_GT(t, 1.5);
  EXPECT_LT(t, 2.0);  // between the rows at 1.5 and 2.0 s
  EXPECT_NEAR(c["position"][0].get<double>(), 7.9, 0.5);
}

// ---- Coherence between clearance queries ---------------------------------------------------------

// World::clearance carries each (part, object) pair's distance bound from one query to the next
// (lowered by motionBound): along random walks round the lamp post mesh beside a box and a ground
// plane (steps of 1 mm to 10 cm with turns and gimbal moves, and jumps), the coherent world gives
// the same clearance, nearest part and object as a world queried afresh each time: the same exact
// FCL queries decide both, so the distances agree to rounding (1e-12 m).
TEST(WorldCoherence, SameClearanceAsAFreshQuery) {
  VehicleParams v;
  v.tool.contact.enabled = true;
  WorldConfig cfg = lampPostAndCrate();
  cfg.primitives.push_back(planeAt("ground", Vector3d::Zero(), Vector3d::UnitZ()));
  World coherent(cfg, v), fresh(cfg, v);
  std::mt19937 rng(988);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  StateVector x = bodyState(Vector3d(0.6, 0.0, 2.0), Vector3d::Zero());
  int pruned_cases = 0, queries = 0;
  for (int walk = 0; walk < 20; ++walk) {
    const double step = std::pow(10.0, -3.0 + 2.0 * (u(rng) + 1.0) / 2.0);  // 1 mm .. 10 cm
    for (int k = 0; k < 100; ++k) {
      StateVector y = x;
      y.segment<3>(idx::kP) += step * Vector3d(u(rng), u(rng), u(rng));
      const Vector3d p = y.segment<3>(idx::kP);
      const double rho = std::hypot(p.x(), p.y());
      if (rho < 0.35 || rho > 1.5 || p.z() < 0.3 || p.z() > 4.5) y.segment<3>(idx::kP) = Vector3d(0.6 * u(rng) > 0 ? 0.6 : -0.6, 0.3 * u(rng), 1.0 + 3.0 * (u(rng) + 1.0) / 2.0);
      const Eigen::Quaterniond q(y[idx::kQ], y[idx::kQ + 1], y[idx::kQ + 2], y[idx::kQ + 3]);
      const Eigen::Quaterniond q1 = (q * Eigen::Quaterniond(Eigen::AngleAxisd(step * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized()))).normalized();
      y.segment<4>(idx::kQ) << q1.w(), q1.x(), q1.y(), q1.z();
      for (int a = 0; a < 4; ++a) y[idx::kAlpha + a] += step * u(rng), y[idx::kBeta + a] += step * u(rng);
      for (const bool exclude_tip : {true, false}) {
        ClearanceResult a, b;
        coherent.clearance(y, exclude_tip, a);
        fresh.forgetCoherence();
        fresh.clearance(y, exclude_tip, b);
        ++queries;
        ASSERT_NEAR(a.distance, b.distance, 1e-12) << walk << " " << k;
        ASSERT_EQ(a.part, b.part) << walk << " " << k;
        ASSERT_EQ(a.object, b.object) << walk << " " << k;
        ASSERT_EQ(a.collision, b.collision);
        EXPECT_LT((a.p_part_W - b.p_part_W).norm(), 1e-9);
        pruned_cases += a.distance < 0.3;
      }
      x = y;
    }
  }
  EXPECT_GT(pruned_cases, 100);  // many queries near the post, where the pairs compete
  std::printf("%d queries compared, %d within 0.3 m of the world\n", queries, pruned_cases);
}

// The collision watch and the log sample share their tip-excluded clearance at a tick's state
// (Simulation::sampleClearance): along a random walk round the lamp post and a crate, sampled at
// every 10th check,
// whenever the watch's last check ended with an exact query (exactAt) it is the clearance a fresh
// world gives at that state (distance to rounding, part, object); otherwise the sample's own query,
// handed to the watch (knownAt), becomes its bound. The bound never exceeds the true clearance,
// so no later collision is missed; at any other state exactAt declines.
TEST(WorldCoherence, CollisionWatchSharesItsExactClearance) {
  VehicleParams v;
  WorldConfig cfg = lampPostAndCrate();
  World w(cfg, v), fresh(cfg, v);
  CollisionWatch watch;
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  StateVector x = bodyState(Vector3d(0.8, 0.3, 1.1), Vector3d::Zero());
  int shared = 0, handed = 0;
  for (int k = 0; k < 3000; ++k) {
    StateVector y = x;
    const double step = k % 500 < 250 ? 5e-3 : 3e-2;
    y.segment<3>(idx::kP) += step * Vector3d(u(rng), u(rng), u(rng));
    const Vector3d p = y.segment<3>(idx::kP);
    // over the crate's top (z 0.6 m) and beside the post
    if ((p - Vector3d(0.8, 0.3, 0.95)).cwiseAbs().maxCoeff() > 0.3) y.segment<3>(idx::kP) = x.segment<3>(idx::kP);
    SweepResult sw;
    if (watch.check(w, y, sw)) {  // touching: start again above
      x = bodyState(Vector3d(0.8, 0.3, 1.1), Vector3d::Zero());
      watch = CollisionWatch();
      continue;
    }
    ClearanceResult truth;
    fresh.forgetCoherence();
    fresh.clearance(y, true, truth);
    ClearanceResult a;
    if (k % 10 != 0) {  // a log sample at every 10th tick
      ASSERT_LE(watch.lowerBound(), truth.distance + 1e-12) << k;
      x = y;
      continue;
    }
    if (watch.exactAt(y, a)) {
      ++shared;
      ASSERT_NEAR(a.distance, truth.distance, 1e-12) << k;
      ASSERT_EQ(a.part, truth.part) << k;
      ASSERT_EQ(a.object, truth.object) << k;
    } else {
      ++handed;
      w.clearance(y, true, a);
      watch.knownAt(y, a);
      ASSERT_NEAR(watch.lowerBound(), truth.distance, 1e-12) << k;
      ClearanceResult b;
      ASSERT_TRUE(watch.exactAt(y, b));
      EXPECT_EQ(b.distance, a.distance);
    }
    ASSERT_LE(watch.lowerBound(), truth.distance + 1e-12) << k;
    StateVector other = y;
    other[idx::kP] += 1e-9;
    ASSERT_FALSE(watch.exactAt(other, a));
    x = y;
  }
  EXPECT_GT(shared, 10);  // both paths exercised
  EXPECT_GT(handed, 100);
  std::printf("%d samples shared from the watch, %d handed to it\n", shared, handed);
}

// The mesh traversal's own bounds (fcl_query.hpp BoundedNode): a rotor-sized disc (and a long rod)
// at random poses 2 mm to 1 m from the lamp post's sliver triangles and a 64-sided tank, each
// query seeded at random above or below the true distance. The ball tests skip GJK calls and RSS
// tests, never a nearer triangle: the result is FCL's plain traversal's (distance to 1e-12 m when
// below the seed, else the seed kept); and the frontier returned bounds the true distance from
// below (the exact distance when the seed was beaten).
TEST(WorldCoherence, BoundedTraversalIsFclsAndItsFrontierABound) {
  std::vector<std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>> meshes;
  const TriangleMesh post = loadMesh((kSourceDir / "meshes" / "lamp_post.glb").string(), "test");
  TriangleMesh tank;  // radius 1 m, 2 m tall, 64 sides, open
  for (int i = 0; i < 64; ++i) {
    const double a = 2 * M_PI * i / 64;
    tank.vertices.push_back(Vector3d(std::cos(a), std::sin(a), 0.0));
    tank.vertices.push_back(Vector3d(std::cos(a), std::sin(a), 2.0));
  }
  for (int i = 0; i < 64; ++i) {
    const int j = (i + 1) % 64;
    tank.triangles.push_back(Eigen::Vector3i(2 * i, 2 * j, 2 * j + 1));
    tank.triangles.push_back(Eigen::Vector3i(2 * i, 2 * j + 1, 2 * i + 1));
  }
  for (const TriangleMesh* m : {&post, static_cast<const TriangleMesh*>(&tank)}) {
    auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Vector3d> v(m->vertices.begin(), m->vertices.end());
    std::vector<fcl::Triangle> t;
    for (const auto& tri : m->triangles) t.emplace_back(tri[0], tri[1], tri[2]);
    bvh->beginModel(static_cast<int>(t.size()), static_cast<int>(v.size()));
    bvh->addSubModel(v, t);
    bvh->endModel();
    meshes.push_back(bvh);
  }
  const fclq::Solver solver = fclq::solver();
  const fcl::DistanceRequestd req = fclq::request();
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int cases = 0, beaten = 0;
  for (const fcl::Cylinderd& shape : {fcl::Cylinderd(0.11, 0.01), fcl::Cylinderd(0.005, 0.3)}) {
    fcl::OBBRSSd bv_P;
    fcl::computeBV(shape, fcl::Transform3d::Identity(), bv_P);
    for (int m = 0; m < 2; ++m) {
      const double r_obj = m == 0 ? 0.3 : 1.0;
      for (int k = 0; k < 300; ++k) {
        // a pose 2 mm .. 1 m outside the object's radius, random attitude
        const double a = M_PI * u(rng), gap = std::pow(10.0, -2.7 + 2.7 * (u(rng) + 1.0) / 2.0);
        const double rho = r_obj + gap + std::hypot(shape.radius, shape.lz / 2);  // outside its bounding ball
        fcl::Transform3d X_WP = fcl::Transform3d::Identity();
        X_WP.translation() = Vector3d(rho * std::cos(a), rho * std::sin(a), 1.0 + 0.8 * u(rng));
        X_WP.linear() = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized()))
                            .toRotationMatrix();
        const fcl::Transform3d X_WO = fcl::Transform3d::Identity();
        // FCL's plain traversal, unseeded: the true distance
        fcl::DistanceResultd plain;
        fcl::detail::MeshShapeDistanceTraversalNodeOBBRSS<fcl::Cylinderd, fclq::Solver> node;
        node.request = req;
        node.result = &plain;
        node.model1 = meshes[m].get();
        node.tf1 = X_WO;
        node.model2 = &shape;
        node.tf2 = X_WP;
        node.nsolver = &solver;
        node.model2_bv = fclq::placeBv(bv_P, X_WP);
        node.vertices = meshes[m]->vertices;
        node.tri_indices = meshes[m]->tri_indices;
        fcl::detail::distanceRecurse(&node, 0, 0, nullptr);
        const double truth = plain.min_distance;
        if (!(truth > 0.0)) continue;  // the post's lamp head reaches out: touching poses left out
        const double seed = truth * (0.5 + 1.5 * (u(rng) + 1.0) / 2.0);  // 0.5 .. 2 times it
        fcl::DistanceResultd r;
        r.min_distance = seed;
        double lower = 0.0;
        fclq::meshShapeDistance(*meshes[m], X_WO, shape, bv_P, X_WP, solver, req, r, &lower);
        ++cases;
        if (seed > truth) {
          ++beaten;
          ASSERT_NEAR(r.min_distance, truth, 1e-12) << k;
          ASSERT_NEAR(lower, truth, 1e-12) << k;
        } else {
          ASSERT_EQ(r.min_distance, seed) << k;
          ASSERT_GE(lower, seed) << k;
          ASSERT_LE(lower, truth + 1e-12) << k;
        }
      }
    }
  }
  EXPECT_GT(cases, 1000);
  EXPECT_GT(beaten, cases / 4);
  EXPECT_LT(beaten, cases);
}
}  // namespace test_world_composition
