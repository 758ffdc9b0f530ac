// Compliant contact of the tool tip with the world, inside the dynamics (CONTRACT: interface
// fixed by the session lead; the implementation is in contact.cpp, the derivation in
// docs/contact.md).
//
// The tool tip is a sphere of radius r whose centre is p_BT in B. The world near the tip is a
// ContactPatch: a plane (a point on the surface and its outward unit normal, in W) that the
// world refreshes outside the right-hand side (ContactSurface below), with a validity region
// (a ball for the tip centre) outside which it must be refreshed. Given the patch:
//   gap        g = n . (p_T - x0) - r          (m; < 0 in contact)
//   penetration d = max(0, -g), its rate d' = -n . v_T (v_T the tip centre's velocity in W)
//   normal     f_n = max(0, k d^e (1 + c d'))  (Hunt-Crossley: continuous at onset, never pulls)
//   friction   f_t = -mu f_n v_t / sqrt(|v_t|^2 + v_s^2)   (smooth regularised Coulomb: |f_t| < mu f_n,
//              -> mu f_n for |v_t| >> v_s, no kink), v_t = v_C - (n . v_C) n the slip velocity of
//              the vehicle's material point at the contact, v_C = v_T + w x (-r n) (not the tip
//              centre's v_T: with a spinning tip only v_C keeps the friction's power f_t . v_C <= 0;
//              n . v_C = n . v_T, so d' is the same)
//   the force f_W = f_n n + f_t acts at the contact point p_C = p_T - r n on the vehicle:
//   f_B = R_WB^T f_W, tau_B = p_BC x f_B with p_BC = p_BT - r R_WB^T n.
// Nothing here allocates, reads YAML or formats strings.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <Eigen/Geometry>

namespace morpheus {

// Contact material and the tool tip's geometry (the vehicle's `tool` section and the scenario's
// `world.contact` section).
struct ContactParams {
  bool enabled = false;           // a tool tip that can touch the world
  Eigen::Vector3d p_BT = Eigen::Vector3d(0.45, 0.0, 0.0);  // m, tip sphere centre in B
  double tip_radius = 0.01;       // m, r
  double stiffness = 2.0e4;       // k, N/m^e
  double exponent = 1.5;          // e (1: linear spring; 1.5: Hertz), >= 1
  double damping = 0.5;           // c, s/m (Hunt-Crossley damping per unit penetration rate)
  double friction = 0.3;          // mu, Coulomb coefficient
  double stiction_velocity = 1e-3;  // v_s, m/s, regularisation of the Coulomb law
};

// One plane of a patch: a point of the surface and its outward unit normal, in W.
struct ContactPlane {
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();   // m, a point of the surface
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ(); // outward unit normal
  int feature = -1;               // the world's id of the object it approximates (diagnostics)
};

// At most this many planes act at once (an edge of two objects, a corner of three, and one more).
constexpr int kMaxContactPlanes = 4;

// The world around the tip as a set of planes (one per world object within reach, each with its
// own onset and release), valid while the tip centre stays in the ball
// |p_T - centre_W| < radius. Refreshed by a ContactSurface outside the right-hand side. The
// contact force is the sum of every plane's force (docs/contact.md "Several planes").
// clang-tidy 14 names the implicit copy's loop over `planes` (__i0) as if it were declared here:
// NOLINTNEXTLINE(bugprone-reserved-identifier)
struct ContactPatch {
  bool valid = false;             // false: no patch yet (or no world): no contact force
  int count = 0;                  // planes in use (0: nothing within reach of the ball)
  ContactPlane planes[kMaxContactPlanes];
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();  // m, centre of the validity ball
  double radius = 0.0;            // m, radius of the validity ball (> 0; inf: valid everywhere)
  // One plane (a single-surface patch).
  void setPlane(const Eigen::Vector3d& point_W, const Eigen::Vector3d& normal_W, int feature) {
    count = 1;
    planes[0] = ContactPlane{point_W, normal_W, feature};
  }
};

// What the contact does at one state (for the right-hand side, the CSV and the metrics).
// With several planes: the smallest gap, the deepest penetration, the sum of the normal forces,
// the total force and moment, the deepest plane's contact point.
struct ContactSample {
  double gap = INFINITY;          // m, g above (inf without a patch), the smallest over the planes
  double penetration = 0.0;       // m, max(0, -g)
  double normal_force = 0.0;      // N, f_n >= 0 (summed over the planes in contact)
  bool in_contact = false;        // g < 0
  int planes_in_contact = 0;      // how many planes have g < 0
  int deepest = -1;               // the plane of the smallest gap (index into patch.planes)
  Eigen::Vector3d f_W = Eigen::Vector3d::Zero();    // N, force on the vehicle, in W
  Eigen::Vector3d f_B = Eigen::Vector3d::Zero();    // N, the same in B
  Eigen::Vector3d tau_B = Eigen::Vector3d::Zero();  // N m, its moment about the centre of mass, in B
  Eigen::Vector3d p_C_W = Eigen::Vector3d::Zero();  // m, contact point
};

// The contact at a state (p_W, v_W, R_WB, w_B) and patch. With !params.enabled or !patch.valid
// the sample is empty (no force).
void contactSample(const ContactParams& params, const ContactPatch& patch, const Eigen::Vector3d& p_W,
                   const Eigen::Vector3d& v_W, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B,
                   ContactSample& out);

// Event functions of the contact (zero crossings that the integrator locates by root finding),
// for each plane i < kMaxContactPlanes:
//   [2 i]     its gap g_i (onset: downward, release: upward),
//   [2 i + 1] 1 + c d_i' while g_i < 0 (its Hunt-Crossley force reaching zero before release; else 1),
// and [2 kMaxContactPlanes] radius - |p_T - centre_W| (the tip leaving the validity ball: downward).
// A function without a zero (no patch, no tool, an unused plane, an infinite ball) is the constant
// 1, never an infinity (root finders interpolate between values).
constexpr int kNumContactEvents = 2 * kMaxContactPlanes + 1;
constexpr int kContactBallEvent = 2 * kMaxContactPlanes;
// What event function i is: 0 a gap, 1 a force zero, 2 the ball; and its plane (-1: the ball).
constexpr int contactEventKind(int i) { return i == kContactBallEvent ? 2 : i % 2; }
constexpr int contactEventPlane(int i) { return i == kContactBallEvent ? -1 : i / 2; }
void contactEvents(const ContactParams& params, const ContactPatch& patch, const Eigen::Vector3d& p_W,
                   const Eigen::Vector3d& v_W, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& w_B,
                   double* g);

// The world seen by the tip: refreshes the patch for a tip centre position (outside the
// right-hand side; may call a collision library, must not allocate).
class ContactSurface {
 public:
  virtual ~ContactSurface() = default;
  virtual void refreshPatch(const Eigen::Vector3d& p_T_W, double tip_radius, ContactPatch& patch) const = 0;
};

}  // namespace morpheus
