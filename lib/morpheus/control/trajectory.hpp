// Reference trajectories with analytic derivatives (p, v, a, jerk in W; R_WD, w_D, w_D' in D).
//
//   setpoints:     piecewise-constant poses (steps): zero derivatives.
//   poses:         rest-to-rest quintic between consecutive poses: p(s) = p0 + s(t) (p1 - p0),
//                  R(s) = R0 exp(s(t) theta [k]x) with theta k = log(R0^T R1), so that
//                  w_D = s' theta k and w_D' = s'' theta k (constant axis in D); s(t) the quintic
//                  10 u^3 - 15 u^4 + 6 u^5 of u = (t - t0) / (t1 - t0).
//   constant_rate: a fixed position and R_WD(t) = R0 exp(t [w]x), w_D = w constant, w_D' = 0.
//   segments:      a list of segments, each starting where the previous one ended (position and
//                  attitude), with times relative to its start; every segment starts and ends at
//                  rest (v = a = jerk = 0), so joins are continuous in p, v, a, jerk. Position:
//                  pause, waypoints (minimum snap: degree-7 pieces, C6 at interior waypoints), helix
//                  (septic time scaling). Attitude: hold, fixed, interpolate (septic about a fixed
//                  axis), look_at (a body axis at a world point), surface_normal (a body axis along
//                  the inward normal of a plane, sphere, cylinder or a world mesh's smoothed normal
//                  field, surface_field.hpp), each with an optional yaw about
//                  the locked axis. R_WD and its first two derivatives are built by the chain rule
//                  from (p, v, a) (second-order jets, below); w_D = vee(R^T R'),
//                  w_D' = vee(R'^T R' + R^T R''). Pressing: f_ff_W = F(t) R_WD tool_axis_B during
//                  the segments marked `press`, F ramped in and out by the septic. docs/control.md.
// Before the first time and after the last the pose is held (at rest).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "morpheus/control/controller.hpp"
#include "morpheus/control/surface_field.hpp"

namespace morpheus {

struct Pose {
  double t = 0.0;                                     // s
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();      // m
  Eigen::Matrix3d R_WD = Eigen::Matrix3d::Identity();
};

// One degree-7 polynomial piece of a waypoint segment: p(t0 + u T) = sum_k c.row(k) u^k, u in [0, 1].
struct PolyPiece {
  double t0 = 0.0;  // s, relative to the segment's start
  double T = 1.0;   // s
  Eigen::Matrix<double, 8, 3> c = Eigen::Matrix<double, 8, 3>::Zero();  // m
};

// p = centre + radius (cos phi e1 + sin phi e2) + pitch (phi - start_angle) / (2 pi) axis, with
// phi = start_angle + 2 pi turns s(tau / duration) and s the septic rest-to-rest scaling.
// e1 = the unit projection of x_W onto the plane normal to the axis (y_W when the axis is within
// 45 degrees of x_W), e2 = axis x e1.
struct Helix {
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitZ();   // unit
  Eigen::Vector3d e1_W = Eigen::Vector3d::UnitX(), e2_W = Eigen::Vector3d::UnitY();
  double radius = 1.0;       // m
  double pitch = 0.0;        // m per turn, along the axis
  double turns = 1.0;        // -, signed: > 0 counter-clockwise about the axis
  double start_angle = 0.0;  // rad, from e1 towards e2
  Eigen::Vector3d pointAt(double phi) const;  // the helix point at angle phi
};
// The basis (e1, e2) of a helix about the unit `axis` (the rule above).
void helixBasis(const Eigen::Vector3d& axis, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

struct PositionSegment {
  enum class Kind { kPause, kWaypoints, kHelix };
  Kind kind = Kind::kPause;
  Eigen::Vector3d p0_W = Eigen::Vector3d::Zero();  // m, the start (pause: held)
  std::vector<PolyPiece> pieces;                   // waypoints
  Helix helix;                                     // helix
};

// Surfaces for surface_normal: the inward normal at the projection of p onto the analytic ones;
// on a mesh, minus its smoothed normal field at p (surface_field.hpp).
struct Surface {
  enum class Kind { kPlane, kSphere, kCylinder, kMesh };
  Kind kind = Kind::kPlane;
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  // m: plane point, sphere or cylinder centre
  Eigen::Vector3d dir_W = Eigen::Vector3d::UnitZ();   // unit: plane's outward normal, cylinder axis
  double radius = 1.0;                                // m: sphere, cylinder
  std::shared_ptr<const SurfaceField> field;          // mesh: built at load, shared by copies
};

// A yaw psi(tau) about the locked body axis: psi0 before t0, psi1 after t1, the septic between.
struct YawProfile {
  double psi0 = 0.0, psi1 = 0.0;  // rad
  double t0 = 0.0, t1 = 0.0;      // s, relative to the segment's start (t1 > t0 when they differ)
};

struct AttitudeSegment {
  enum class Kind { kFixed, kInterpolate, kLookAt, kSurfaceNormal };
  Kind kind = Kind::kFixed;
  Eigen::Matrix3d R0_WD = Eigen::Matrix3d::Identity();  // fixed (hold: the previous end); interpolate: start
  Eigen::Vector3d phi_D = Eigen::Vector3d::Zero();      // interpolate: log(R0^T R1), rad
  double t0 = 0.0, t1 = 0.0;                            // interpolate: s, relative
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();   // look_at, m
  Surface surface;                                      // surface_normal
  // Pointing: R_WD axis_B = d (the direction), R_WD ref_B as close as possible to ref_W.
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitX();    // unit
  Eigen::Vector3d ref_B = Eigen::Vector3d::UnitZ();     // unit, orthogonal to axis_B
  Eigen::Vector3d ref_W = Eigen::Vector3d::UnitZ();     // unit
  YawProfile yaw;
};

struct Segment {
  double t0 = 0.0;        // s, absolute start
  double duration = 0.0;  // s
  PositionSegment position;
  AttitudeSegment attitude;
  double press = 0.0;     // N, desired normal force (0: no contact phase)
};

// A maximal run of consecutive pressing segments: F(t) = force x ramp(t).
struct PressRun {
  double t0 = 0.0, t1 = 0.0;  // s, absolute
  double force = 0.0;         // N
  double ramp = 0.5;          // s, septic ramp in after t0 and out before t1
};

// Position, velocity, acceleration and jerk at one time (W).
struct PositionSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero(),
                  j = Eigen::Vector3d::Zero();
};

// R_WD and its first two time derivatives.
struct RotationJet {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity(), dR = Eigen::Matrix3d::Zero(), ddR = Eigen::Matrix3d::Zero();
};

struct Trajectory {
  enum class Type { kSetpoints, kPoses, kConstantRate, kSegments };
  Type type = Type::kSetpoints;
  std::vector<Pose> poses;                          // setpoints / poses, t strictly increasing
  Eigen::Vector3d rate_D = Eigen::Vector3d::Zero();  // constant_rate, rad/s in D
  std::vector<Segment> segments;                    // segments, t0 increasing, joined end to start
  std::vector<PressRun> press_runs;                 // segments
  Eigen::Vector3d tool_axis_B = Eigen::Vector3d::UnitX();  // segments: the pressing direction, unit

  // Desired state at t. No allocation.
  DesiredState at(double t) const;
  double endTime() const;  // segments: the last segment's end (s)
};

// The pieces of a minimum-snap path from p0 (at relative time 0) through points[i] at times[i]
// (strictly increasing, > 0), at rest (v = a = jerk = 0) at both ends. Solved once (Eigen LU).
std::vector<PolyPiece> minimumSnapPieces(const Eigen::Vector3d& p0_W, const std::vector<double>& times,
                                         const std::vector<Eigen::Vector3d>& points_W);

// The septic rest-to-rest scaling s(u) = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7 on [0, 1] (0 before,
// 1 after) and its derivatives in u: out = {s, s', s'', s'''}.
void septic(double u, double out[4]);

// Segment-level evaluation (tau relative to the segment's start, clamped to [0, duration]).
PositionSample samplePosition(const Segment& seg, double tau);
RotationJet sampleAttitude(const Segment& seg, double tau, const PositionSample& ps);
// w_D = vee(R^T R'), w_D' = vee(R'^T R' + R^T R'').
void angularRates(const RotationJet& rj, Eigen::Vector3d& w_D, Eigen::Vector3d& dw_D);
// The direction that a pointing attitude locks its axis on, for load-time checks: look_at: the
// vector from p to the target (not normalised); surface_normal: the inward normal direction
// (plane: -normal; sphere: centre - p; cylinder: the component of centre - p normal to the axis;
// mesh: -N(p), the smoothed normal field).
Eigen::Vector3d pointingVector(const AttitudeSegment& att, const Eigen::Vector3d& p_W);
// The pressing force magnitude at absolute t (N).
double pressForce(const std::vector<PressRun>& runs, double t);

}  // namespace morpheus
