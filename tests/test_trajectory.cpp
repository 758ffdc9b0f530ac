// Trajectory segments (control/trajectory.hpp), read from YAML as a user writes them:
//  - every position and attitude type: v, a, jerk and w_d, w_d' equal central finite differences
//    of p and R_d;
//  - look_at and surface_normal point the stated body axis where they say (sphere, cylinders,
//    plane), also near and at the poles of the parameterisation (target straight above/below);
//  - continuity across segment joins; the minimum-snap pieces are C6 at interior waypoints;
//  - pressing: the law is the unchanged geometric law with the feed-forward zero, and adds exactly
//    f_ff otherwise (Must show 5); a helix with look-at flown closed loop keeps Psi within the bound
//    of the error dynamics under the zero-order hold.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "morpheus/control/controller.hpp"
#include "morpheus/control/trajectory.hpp"
#include "test_util.hpp"
#include "trajectory_cases.hpp"
namespace test_trajectory {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using morpheus::test::kCorkscrew;
using morpheus::test::kPoles;
using morpheus::test::kTower;
using morpheus::test::loadWithTrajectory;

namespace {

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// Maximum norms of each quantity along the trajectory (the scale of the relative tolerance).
struct Scales {
  double v = 0, a = 0, j = 0, w = 0, dw = 0;
};

Scales scalesOf(const Trajectory& tr, double t_end) {
  Scales s;
  for (double t = 0.0; t <= t_end; t += 1e-3) {
    const DesiredState d = tr.at(t);
    s.v = std::max(s.v, d.v_W.norm());
    s.a = std::max(s.a, d.a_W.norm());
    s.j = std::max(s.j, d.j_W.norm());
    s.w = std::max(s.w, d.w_D.norm());
    s.dw = std::max(s.dw, d.dw_D.norm());
  }
  return s;
}

// Central differences with step h = 1e-5 s at random times (away from joins by > h): the error
// is h^2/6 |x'''| (trajectory time scales >= 1 s: <~ 1e-10 of the scale) plus rounding
// eps |x| / h (<~ 1e-10 for |p| ~ 5 m): 1e-6 of each quantity's maximum along the trajectory
// leaves three orders of margin, and a wrong term (a factor, a missing product-rule term) is
// off by O(1) of the scale.
void expectDerivativesMatch(const Trajectory& tr, int samples, unsigned seed) {
  const double T = tr.endTime();
  const Scales sc = scalesOf(tr, T);
  ASSERT_GT(sc.v, 0.0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ut(2e-5, T - 2e-5);
  const double h = 1e-5;
  double worst[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < samples; ++i) {
    const double t = ut(rng);
    bool near_join = false;  // snap is discontinuous at joins: keep the stencil inside a segment
    for (const Segment& seg : tr.segments) near_join = near_join || std::abs(t - seg.t0) < 2 * h;
    if (near_join) continue;
    const DesiredState m = tr.at(t - h), d = tr.at(t), p = tr.at(t + h);
    const Eigen::Vector3d v_fd = (p.p_W - m.p_W) / (2 * h), a_fd = (p.v_W - m.v_W) / (2 * h),
                          j_fd = (p.a_W - m.a_W) / (2 * h);
    // w_D = vee(R^T R'): log(R(t-h)^T R(t+h)) / 2h, expressed in D at t (R(t)^T R(t-h) rotates it).
    const Eigen::Vector3d w_fd = d.R_WD.transpose() * m.R_WD * logSO3(m.R_WD.transpose() * p.R_WD) / (2 * h);
    const Eigen::Vector3d dw_fd = (p.w_D - m.w_D) / (2 * h);
    const double e[5] = {(d.v_W - v_fd).norm() / sc.v, (d.a_W - a_fd).norm() / std::max(sc.a, 1e-300),
                         (d.j_W - j_fd).norm() / std::max(sc.j, 1e-300), (d.w_D - w_fd).norm() / std::max(sc.w, 1e-300),
                         (d.dw_D - dw_fd).norm() / std::max(sc.dw, 1e-300)};
    for (int k = 0; k < 5; ++k) worst[k] = std::max(worst[k], e[k]);
  }
  std::printf("finite differences, worst relative error: v %.1e a %.1e j %.1e w %.1e w' %.1e\n", worst[0], worst[1],
              worst[2], worst[3], worst[4]);
  for (double w : worst) EXPECT_LT(w, 1e-6);
  // And every quantity is exercised (a type with a zero derivative would make its check vacuous).
  EXPECT_GT(sc.a, 0.0);
  EXPECT_GT(sc.j, 0.0);
  EXPECT_GT(sc.w, 0.0);
  EXPECT_GT(sc.dw, 0.0);
}

}  // namespace

TEST(TrajectorySegments, CorkscrewDerivativesMatchFiniteDifferences) {
  const Scenario s = loadWithTrajectory(kCorkscrew);
  ASSERT_EQ(s.trajectory.segments.size(), 3u);
  expectDerivativesMatch(s.trajectory, 3000, 1);
}

TEST(TrajectorySegments, TowerDerivativesMatchFiniteDifferences) {
  const Scenario s = loadWithTrajectory(kTower);
  expectDerivativesMatch(s.trajectory, 3000, 2);
}

TEST(TrajectorySegments, PolesDerivativesMatchFiniteDifferences) {
  const Scenario s = loadWithTrajectory(kPoles);
  expectDerivativesMatch(s.trajectory, 4000, 3);
}

// Each attitude type alone (the sums above could hide one type in another's scale).
TEST(TrajectorySegments, EachTypeAloneMatchesFiniteDifferences) {
  const Scenario cork = loadWithTrajectory(kCorkscrew), tower = loadWithTrajectory(kTower),
                 poles = loadWithTrajectory(kPoles);
  const std::pair<const Trajectory*, std::size_t> cases[] = {
      {&cork.trajectory, 0},  // waypoints + interpolate
      {&cork.trajectory, 1},  // helix + look_at + yaw
      {&tower.trajectory, 3},  // waypoints + surface_normal (vertical cylinder)
      {&poles.trajectory, 0},  // sphere over the pole + yaw
      {&poles.trajectory, 2},  // horizontal cylinder
      {&poles.trajectory, 4},  // look_at straight above
      {&poles.trajectory, 6},  // look_at straight below
  };
  for (const auto& [tr, i] : cases) {
    SCOPED_TRACE("segment " + std::to_string(i));
    Trajectory one = *tr;
    one.segments = {tr->segments[i]};
    one.segments[0].t0 = 0.0;
    one.press_runs.clear();
    expectDerivativesMatch(one, 1500, 10 + static_cast<unsigned>(i));
  }
}

// The stated axis points where the attitude says, to rounding, at every millisecond; the second
// axis is the projection of `up` (the roll rule); and R_d never jumps (no flip): consecutive
// samples differ by no more than the angular rate allows.
TEST(TrajectorySegments, PointingAxesWhereStatedIncludingPoles) {
  const Scenario poles = loadWithTrajectory(kPoles), cork = loadWithTrajectory(kCorkscrew),
                 tower = loadWithTrajectory(kTower);
  for (const Trajectory* tr : {&poles.trajectory, &cork.trajectory, &tower.trajectory}) {
    double max_axis_err = 0.0, max_ref_err = 0.0, max_step_excess = 0.0, min_angle_to_up = M_PI;
    int pointing_samples = 0;
    DesiredState prev = tr->at(0.0);
    for (double t = 1e-3; t <= tr->endTime(); t += 1e-3) {
      const DesiredState d = tr->at(t);
      const double step = Eigen::AngleAxisd(prev.R_WD.transpose() * d.R_WD).angle();
      max_step_excess = std::max(max_step_excess, step - 1e-3 * 1.01 * std::max(prev.w_D.norm(), d.w_D.norm()) - 1e-12);
      prev = d;
      auto it = std::upper_bound(tr->segments.begin(), tr->segments.end(), t,
                                 [](double tt, const Segment& s) { return tt < s.t0; });
      const Segment& seg = *(it - 1);
      const AttitudeSegment& att = seg.attitude;
      if (att.kind != AttitudeSegment::Kind::kLookAt && att.kind != AttitudeSegment::Kind::kSurfaceNormal) continue;
      // Independent expectation of the direction: the target, or the nearest surface point.
      Eigen::Vector3d want;
      const Surface& sf = att.surface;
      if (att.kind == AttitudeSegment::Kind::kLookAt) {
        want = att.target_W - d.p_W;
      } else if (sf.kind == Surface::Kind::kPlane) {
        want = -sf.dir_W;
      } else if (sf.kind == Surface::Kind::kSphere) {
        want = (sf.point_W + sf.radius * (d.p_W - sf.point_W).normalized()) - d.p_W;
      } else {
        const Eigen::Vector3d rel = d.p_W - sf.point_W;
        const Eigen::Vector3d radial = rel - rel.dot(sf.dir_W) * sf.dir_W;
        want = (sf.point_W + rel.dot(sf.dir_W) * sf.dir_W + sf.radius * radial.normalized()) - d.p_W;
      }
      want.normalize();
      max_axis_err = std::max(max_axis_err, (d.R_WD * att.axis_B - want).norm());
      min_angle_to_up = std::min(min_angle_to_up, std::acos(std::min(1.0, std::abs(want.dot(att.ref_W)))));
      if (att.yaw.psi0 == 0.0 && att.yaw.psi1 == 0.0) {
        const Eigen::Vector3d ref = (att.ref_W - att.ref_W.dot(want) * want).normalized();
        max_ref_err = std::max(max_ref_err, (d.R_WD * att.ref_B - ref).norm());
      }
      ++pointing_samples;
    }
    std::printf("pointing: %d samples, axis error %.1e, roll-rule error %.1e, step excess %.1e, closest to up %.1f deg\n",
                pointing_samples, max_axis_err, max_ref_err, max_step_excess, min_angle_to_up * 180 / M_PI);
    EXPECT_GT(pointing_samples, 1000);
    EXPECT_LT(max_axis_err, 1e-12);
    EXPECT_LT(max_ref_err, 1e-12);
    EXPECT_LE(max_step_excess, 0.0);
  }
}

// At the poles: the sphere's top point and the targets straight above and below are passed
// exactly (the direction is -z, +z, -z there) without a flip (previous test) and with the axis on.
TEST(TrajectorySegments, StraightAboveAndBelowAreReached) {
  const Scenario s = loadWithTrajectory(kPoles);
  const Trajectory& tr = s.trajectory;
  auto closestToVertical = [&](std::size_t i, const Eigen::Vector3d& dir) {
    const Segment& seg = tr.segments[i];
    double best = 1.0;
    for (double tau = 0.0; tau <= seg.duration; tau += 1e-3) {
      const DesiredState d = tr.at(seg.t0 + tau);
      best = std::min(best, (d.R_WD * seg.attitude.axis_B - dir).norm());
    }
    return best;
  };
  EXPECT_LT(closestToVertical(0, -Eigen::Vector3d::UnitZ()), 0.07);  // over the sphere's top
  EXPECT_LT(closestToVertical(4, Eigen::Vector3d::UnitZ()), 0.01);   // target straight above
  EXPECT_LT(closestToVertical(6, -Eigen::Vector3d::UnitZ()), 0.01);  // target straight below
}

// Joins: p, v, a, jerk, R_d and w_d continuous (one side evaluated at the previous segment's end,
// the other at the next one's start); at rest at every join.
TEST(TrajectorySegments, ContinuousAcrossJoins) {
  for (const char* text : {kCorkscrew, kTower, kPoles}) {
    const Scenario s = loadWithTrajectory(text);
    const auto& segs = s.trajectory.segments;
    for (std::size_t i = 1; i < segs.size(); ++i) {
      const PositionSample a = samplePosition(segs[i - 1], segs[i - 1].duration), b = samplePosition(segs[i], 0.0);
      const RotationJet ra = sampleAttitude(segs[i - 1], segs[i - 1].duration, a), rb = sampleAttitude(segs[i], 0.0, b);
      Eigen::Vector3d wa, dwa, wb, dwb;
      angularRates(ra, wa, dwa);
      angularRates(rb, wb, dwb);
      EXPECT_LT((a.p - b.p).norm(), 1e-9) << i;
      EXPECT_LT(a.v.norm() + b.v.norm() + a.a.norm() + b.a.norm() + a.j.norm() + b.j.norm(), 1e-9) << i;
      EXPECT_LT((ra.R - rb.R).norm(), 1e-9) << i;
      EXPECT_LT((ra.R * wa - rb.R * wb).norm(), 1e-9) << i;
      // Through at(): just before and after the join.
      const double t = segs[i].t0;
      const DesiredState m = s.trajectory.at(t - 1e-7), p = s.trajectory.at(t + 1e-7);
      EXPECT_LT((m.p_W - p.p_W).norm(), 1e-9) << i;
      EXPECT_LT((m.R_WD - p.R_WD).norm(), 1e-6) << i;
    }
  }
}

// The minimum-snap pieces pass through their waypoints and are continuous to the 6th derivative at
// interior waypoints (the optimality condition of min integral |p''''|^2), at rest at both ends.
TEST(TrajectorySegments, MinimumSnapIsC6AtInteriorWaypoints) {
  const std::vector<double> times = {1.0, 2.5, 3.0, 5.0};
  const std::vector<Eigen::Vector3d> pts = {{1, 0, 0}, {1, 2, 1}, {0, 2, 1.5}, {-1, 0, 2}};
  const auto pieces = minimumSnapPieces(Eigen::Vector3d::Zero(), times, pts);
  ASSERT_EQ(pieces.size(), 4u);
  auto deriv = [](const PolyPiece& pc, double u, int m) {  // m-th time derivative
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (int k = m; k < 8; ++k) {
      double f = 1.0;
      for (int i = 0; i < m; ++i) f *= (k - i);
      r += f * std::pow(u, k - m) * pc.c.row(k).transpose();
    }
    return Eigen::Vector3d(r / std::pow(pc.T, m));
  };
  for (std::size_t i = 0; i < pieces.size(); ++i) EXPECT_LT((deriv(pieces[i], 1.0, 0) - pts[i]).norm(), 1e-12);
  for (int m = 1; m <= 3; ++m) {
    EXPECT_LT(deriv(pieces[0], 0.0, m).norm(), 1e-9);
    EXPECT_LT(deriv(pieces[3], 1.0, m).norm(), 1e-9);
  }
  for (std::size_t i = 1; i < pieces.size(); ++i) {
    for (int m = 1; m <= 6; ++m) {
      const double scale = std::max(1.0, deriv(pieces[i], 0.0, m).norm());
      EXPECT_LT((deriv(pieces[i - 1], 1.0, m) - deriv(pieces[i], 0.0, m)).norm() / scale, 1e-9) << i << " " << m;
    }
  }
}

// The legacy types are unchanged: `poses` still gives its quintic (and now its jerk).
TEST(TrajectorySegments, LegacyPosesUnchangedAndJerkMatches) {
  Trajectory tr;
  tr.type = Trajectory::Type::kPoses;
  tr.poses = {{0.0, Eigen::Vector3d(0, 0, 1), Eigen::Matrix3d::Identity()},
              {2.0, Eigen::Vector3d(1, 2, 3), Eigen::Matrix3d(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()))}};
  const double t = 0.7, u = 0.35;
  const DesiredState d = tr.at(t);
  const double s = u * u * u * (10 - 15 * u + 6 * u * u);
  EXPECT_LT((d.p_W - (Eigen::Vector3d(0, 0, 1) + s * Eigen::Vector3d(1, 2, 2))).norm(), 1e-15);
  const double h = 1e-5;
  EXPECT_LT((d.j_W - (tr.at(t + h).a_W - tr.at(t - h).a_W) / (2 * h)).norm(), 1e-6 * d.j_W.norm());
  EXPECT_EQ(d.f_ff_W, Eigen::Vector3d::Zero());
}

// ---- pressing: the law with and without the feed-forward (Must show 5) -------------------------

namespace {

Scenario closedLoop(const char* trajectory, double duration) {
  Scenario s = loadWithTrajectory(trajectory, "actuators: {ideal: true}\n");
  s.duration = duration;
  s.output.log_rate = s.control_rate;
  const DesiredState d0 = s.trajectory.at(0.0);
  s.initial.p_W = d0.p_W;
  s.initial.q_WB = Eigen::Quaterniond(d0.R_WD);
  return s;
}

// The documented law (docs/control.md), written out independently of controller.cpp.
WrenchCommand documentedLaw(const Model& m, const ControllerGains& k, const StateVector& x, const DesiredState& d) {
  const Eigen::Matrix3d R = rotationWB(x);
  const Eigen::Vector3d w = x.segment<3>(idx::kW);
  const Eigen::Vector3d e_p = x.segment<3>(idx::kP) - d.p_W, e_v = x.segment<3>(idx::kV) - d.v_W;
  const Eigen::Matrix3d E = d.R_WD.transpose() * R - R.transpose() * d.R_WD;
  const Eigen::Vector3d e_R = 0.5 * Eigen::Vector3d(E(2, 1), E(0, 2), E(1, 0));
  const Eigen::Vector3d wd = R.transpose() * d.R_WD * d.w_D, dwd = R.transpose() * d.R_WD * d.dw_D;
  WrenchCommand u;
  u.f_B = R.transpose() * (-k.kp.cwiseProduct(e_p) - k.kv.cwiseProduct(e_v) - m.mass * m.g_W + m.mass * d.a_W);
  u.tau_B = -k.kR.cwiseProduct(e_R) - k.kw.cwiseProduct(w - wd) + w.cross(m.J_B * w) - m.J_B * (w.cross(wd) - dwd);
  return u;
}

}  // namespace

// With the feed-forward zero the wrench is the documented geometric law, bit for bit up to
// rounding; with a feed-forward f the force is that plus R^T f and the torque is unchanged.
TEST(Pressing, LawUnchangedWithContactOffAndFeedForwardAddsExactly) {
  Scenario s = closedLoop(kTower, 1.0);
  s.gains.kp = Eigen::Vector3d(10, 12, 14);
  s.gains.kR = Eigen::Vector3d(1.2, 1.5, 1.0);
  const Model m(s.vehicle);
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto vec = [&] { return Eigen::Vector3d(n01(rng), n01(rng), n01(rng)); };
  for (int i = 0; i < 200; ++i) {
    StateVector x = StateVector::Zero();
    x.segment<3>(idx::kP) = vec();
    x.segment<3>(idx::kV) = vec();
    const Eigen::Quaterniond q(Eigen::Vector4d(vec().x(), vec().y(), vec().z(), n01(rng)).normalized());
    x[idx::kQ] = q.w();
    x.segment<3>(idx::kQ + 1) = q.vec();
    x.segment<3>(idx::kW) = vec();
    const DesiredState d = s.trajectory.at(0.5 + i * 0.1);  // through approach, touch and ascent
    DesiredState d0 = d;
    d0.f_ff_W.setZero();
    const WrenchCommand ref = documentedLaw(m, s.gains, x, d0), u0 = geometricControl(m, s.gains, x, d0),
                        u = geometricControl(m, s.gains, x, d);
    EXPECT_LT((u0.f_B - ref.f_B).norm(), 1e-12 * (1 + ref.f_B.norm()));
    EXPECT_LT((u0.tau_B - ref.tau_B).norm(), 1e-12 * (1 + ref.tau_B.norm()));
    // The expected contact (docs/control.md, "Pressing"): -f_c in the force, the torque unchanged;
    // its normal part is exactly f_ff (f_c = -f_ff + friction, the friction tangential to f_ff).
    const ExpectedContact c = expectedContact(m, d, rotationWB(x));
    EXPECT_LT((u.f_B - u0.f_B + rotationWB(x).transpose() * c.f_W).norm(), 1e-12 * (1 + ref.f_B.norm()));
    EXPECT_EQ(u.tau_B, u0.tau_B);
    // With the moment fed forward: the force the same, the torque exactly -tau_c more.
    ControllerGains km = s.gains;
    km.contact_moment = true;
    const WrenchCommand um = geometricControl(m, km, x, d);
    EXPECT_EQ(um.f_B, u.f_B);
    EXPECT_LT((um.tau_B - u.tau_B + c.tau_B).norm(), 1e-12 * (1 + ref.tau_B.norm()));
    const double F = d.f_ff_W.norm();
    if (F > 0.0 && m.params.tool.contact.enabled) {
      const Eigen::Vector3d n = -d.f_ff_W / F;
      EXPECT_NEAR(c.f_W.dot(n), F, 1e-12 * F);
      EXPECT_LE((c.f_W - F * n).norm(), m.params.tool.contact.friction * F * (1 + 1e-12));
    } else {  // without a tool: the normal force alone, exactly f_ff (the law before)
      EXPECT_LT((u.f_B - u0.f_B - rotationWB(x).transpose() * d.f_ff_W).norm(), 1e-12 * (1 + ref.f_B.norm()));
      EXPECT_EQ(u.tau_B, u0.tau_B);
    }
  }
}

// The expected contact wrench against the contact model itself (model/contact.hpp, an
// independent computation): at a state in the steady slide the phase commands (the tip pressed
// into a plane of normal n = -f_ff / F to the depth where the Hunt-Crossley force is F, moving at
// v_d along the plane, no rotation) the model's force and moment about the centre of mass equal
// expectedContact's, for a tilted actual attitude too (the normal force then has a moment). And
// the sign by hand: with the tool along -n (R = R_d) the normal force passes through the centre of
// mass (no moment) and the friction's moment |p_BC| mu F |v| / sqrt(|v|^2 + v_s^2) turns the tool
// back against the slide (tau x a_tool along -v_t): the friction drags the tip behind.
TEST(Pressing, ExpectedWrenchIsTheContactModelsInSteadySlide) {
  Scenario s = closedLoop(kTower, 1.0);
  const Model m(s.vehicle);
  const ContactParams& cp = m.params.tool.contact;
  ASSERT_TRUE(cp.enabled);
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto vec = [&] { return Eigen::Vector3d(n01(rng), n01(rng), n01(rng)); };
  const Eigen::Vector3d a_tool = cp.p_BT.normalized();
  for (int i = 0; i < 100; ++i) {
    DesiredState d;
    d.R_WD = Eigen::Quaterniond(Eigen::Vector4d(vec().x(), vec().y(), vec().z(), n01(rng)).normalized()).matrix();
    const double F = 2.0 + 10.0 * (i % 10) / 9.0;  // 2..12 N
    d.f_ff_W = F * d.R_WD * a_tool;
    const Eigen::Vector3d n = -d.f_ff_W / F;
    Eigen::Vector3d v = vec();
    v = (0.05 + 0.3 * (i % 7) / 6.0) * (v - n.dot(v) * n).normalized();  // along the plane, 5-35 cm/s
    d.v_W = v;
    const Eigen::Matrix3d R =
        i % 2 == 0 ? d.R_WD : Eigen::Matrix3d(d.R_WD * Eigen::AngleAxisd(0.2, vec().normalized()).matrix());
    const ExpectedContact c = expectedContact(m, d, R);
    // The plane: the tip centre at r - delta above it, delta = (F / k)^(1 / e).
    const Eigen::Vector3d p_W = vec();
    const Eigen::Vector3d p_T = p_W + R * cp.p_BT;
    const double delta = std::pow(F / cp.stiffness, 1.0 / cp.exponent);
    ContactPatch patch;
    patch.valid = true;
    patch.radius = INFINITY;
    patch.setPlane(p_T - (cp.tip_radius - delta) * n, n, 0);
    ContactSample cs;
    contactSample(cp, patch, p_W, v, R, Eigen::Vector3d::Zero(), cs);
    ASSERT_TRUE(cs.in_contact);
    EXPECT_NEAR(cs.normal_force, F, 1e-9 * F);
    EXPECT_LT((cs.f_W - c.f_W).norm(), 1e-9 * F);
    EXPECT_LT((cs.tau_B - c.tau_B).norm(), 1e-9 * F);
    if (i % 2 == 0) {  // R = R_d: the closed form and the sign
      const Eigen::Vector3d v_B = R.transpose() * v;
      const double p_BC = cp.p_BT.norm() + cp.tip_radius;
      const double mag = p_BC * cp.friction * F * v.norm() / std::hypot(v.norm(), cp.stiction_velocity);
      EXPECT_NEAR(c.tau_B.norm(), mag, 1e-12 * mag);
      EXPECT_NEAR(c.tau_B.dot(a_tool), 0.0, 1e-12 * mag);
      EXPECT_LT((c.tau_B.cross(a_tool) / mag + v_B.normalized()).norm(), 1e-12);
    }
  }
}

// Closed loop on the tower path with ideal actuators and no world (contact off): at every tick
// the plant obeys m e_v' = -K_p e_p - K_v e_v + f_ff and J e_w' = -K_R e_R - K_w e_w, with f_ff
// zero outside the contact phase (where the law is the unchanged one) and 5 N along the desired
// tool axis inside it, ramped.
static void pressingClosedLoop(bool with_moment);

TEST(Pressing, ClosedLoopErrorDynamicsWithFeedForward) {
  for (const bool with_moment : {false, true}) {
    SCOPED_TRACE(with_moment ? "contact moment fed forward" : "force only");
    pressingClosedLoop(with_moment);
  }
}

// The closed loop above, with or without the contact moment fed forward: without a world the
// plant shows the feed-forward itself, -f_c in the force and (with_moment) -tau_c in the torque.
static void pressingClosedLoop(bool with_moment) {
  Scenario s = closedLoop(kTower, 25.0);
  s.gains.contact_moment = with_moment;
  Simulation sim(s);
  const Model& m = sim.model();
  double max_f = 0, max_t = 0, max_ff_off = 0, max_ff = 0, max_dir_err = 0, max_tau_c = 0;
  const PressRun run = s.trajectory.press_runs.at(0);
  for (long k = 0; k < s.numTicks(); ++k) {
    ASSERT_TRUE(sim.prepareTick());
    ASSERT_FALSE(sim.allocation().saturated);
    const StateVector& x = sim.state();
    const DesiredState& d = sim.desired();
    StateVector xdot;
    rhs(m, sim.allocation().cmd, x.data(), xdot.data());
    const TrackingErrors e = trackingErrors(x, d);
    const Eigen::Matrix3d R = rotationWB(x);
    const Eigen::Vector3d wB = x.segment<3>(idx::kW), wd_B = R.transpose() * d.R_WD * d.w_D;
    const Eigen::Vector3d dwd_B = -wB.cross(wd_B) + R.transpose() * d.R_WD * d.dw_D;
    // No world: no contact force, so the plant shows the feed-forward -f_c itself.
    const ExpectedContact c = expectedContact(m, d, R);
    max_f = std::max(max_f, (m.mass * (xdot.segment<3>(idx::kV) - d.a_W) + s.gains.kv.cwiseProduct(e.e_v) +
                             s.gains.kp.cwiseProduct(e.e_p) + c.f_W)
                                .norm());
    max_t = std::max(max_t, (m.J_B * (xdot.segment<3>(idx::kW) - dwd_B) + s.gains.kR.cwiseProduct(e.e_R) +
                             s.gains.kw.cwiseProduct(e.e_w) + (with_moment ? c.tau_B : Eigen::Vector3d::Zero()))
                                .norm());
    if (with_moment) max_tau_c = std::max(max_tau_c, c.tau_B.norm());
    const double t = sim.time();
    if (t <= run.t0 || t >= run.t1) max_ff_off = std::max(max_ff_off, d.f_ff_W.norm());
    if (t > run.t0 + run.ramp && t < run.t1 - run.ramp) {
      max_dir_err = std::max(max_dir_err, (d.f_ff_W - 5.0 * d.R_WD * s.trajectory.tool_axis_B).norm());
    }
    max_ff = std::max(max_ff, d.f_ff_W.norm());
    ASSERT_TRUE(sim.integrateTick());
  }
  std::printf("pressing closed loop: residual %.1e N, %.1e N m; f_ff max %.3f N; tau_c max %.3f N m\n", max_f,
              max_t, max_ff, max_tau_c);
  // The tower path slides: the friction's moment mu F |p_BC| (0.3 5 N 0.46 m = 0.69 N m) is felt.
  if (with_moment) {
    EXPECT_GT(max_tau_c, 0.5 * s.vehicle.tool.contact.friction * 5.0 * 0.46);
  }
  EXPECT_LT(max_f, 1e-9);
  EXPECT_LT(max_t, 1e-9);
  EXPECT_EQ(max_ff_off, 0.0);
  EXPECT_LT(max_dir_err, 1e-12);
  EXPECT_NEAR(max_ff, 5.0, 1e-12);
}

// ---- closed loop: the corkscrew with look-at keeps Psi within the zero-order-hold bound --------
//
// With ideal actuators and an exact allocation the attitude error obeys J e_w' + K_w e_w + K_R e_R
// = delta(t) between ticks, where delta = tau_ff(t) - tau_ff(t_k) is the change of the reference
// torque tau_ff = w_d x J w_d + J w_d' (the law at zero error) since the last tick: |delta| <=
// dt max |tau_ff'|. Linearised per body axis (e_R ~ theta), the L-infinity gain from delta to theta
// is the L1 norm of the impulse response of J_i s^2 + k_w s + k_R, computed below; so
// theta <= G dt max|tau_ff'| and Psi = 1 - cos theta <= theta^2 / 2.
TEST(TrajectoryClosedLoop, CorkscrewLookAtKeepsPsiWithinTheHoldBound) {
  Scenario s = closedLoop(kCorkscrew, 25.0);
  const double dt = 1.0 / s.control_rate;
  const Eigen::Matrix3d J = s.vehicle.inertia;
  double G = 0.0;
  for (int i = 0; i < 3; ++i) {  // L1 norm of the impulse response (semi-implicit Euler, 1e-5 s)
    double th = 0.0, om = 1.0 / J(i, i), l1 = 0.0;
    for (double t = 0.0; t < 20.0; t += 1e-5) {
      om += 1e-5 * (-s.gains.kw[i] * om - s.gains.kR[i] * th) / J(i, i);
      th += 1e-5 * om;
      l1 += 1e-5 * std::abs(th);
    }
    G = std::max(G, l1);
  }
  auto tauFF = [&](double t) {
    const DesiredState d = s.trajectory.at(t);
    return Eigen::Vector3d(d.w_D.cross(J * d.w_D) + J * d.dw_D);
  };
  double max_dtau = 0.0;
  for (double t = 1e-3; t < s.trajectory.endTime(); t += 1e-3) {
    max_dtau = std::max(max_dtau, (tauFF(t + 1e-5) - tauFF(t - 1e-5)).norm() / 2e-5);
  }
  const double theta_bound = G * dt * max_dtau;
  const double psi_bound = 0.5 * theta_bound * theta_bound;
  Simulation sim(s);
  double max_psi = 0.0;
  for (long k = 0; k < s.numTicks(); ++k) {
    ASSERT_TRUE(sim.prepareTick());
    ASSERT_FALSE(sim.allocation().saturated);
    max_psi = std::max(max_psi, sim.errors().psi);
    ASSERT_TRUE(sim.integrateTick());
  }
  std::printf("corkscrew closed loop: max Psi %.2e, bound %.2e (G %.3f rad/(N m), max |tau_ff'| %.3f N m/s)\n", max_psi,
              psi_bound, G, max_dtau);
  EXPECT_LE(max_psi, psi_bound);
  EXPECT_LT(psi_bound, 0.0035 * 1e-3);  // far inside the paper's figure
}
}  // namespace test_trajectory
