// Tool-tip compliant contact (model/contact.hpp, docs/contact.md) inside the dynamics and the
// integrators: onset by root finding, the pressed equilibrium, Hunt-Crossley restitution,
// friction (sliding and sticking), energy, patch refresh, agreement between methods, the
// contact-free path unchanged, and (built as morpheus_contact_noalloc_tests with
// MORPHEUS_COUNT_ALLOCATIONS) no heap allocation in a contact tick.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "morpheus/integrate/integrator.hpp"
#include "morpheus/model/contact.hpp"
#include "morpheus/model/dynamics.hpp"

#ifdef MORPHEUS_COUNT_ALLOCATIONS
// malloc/calloc/realloc interposed for this executable (as in tests/test_no_alloc.cpp).
#include "alloc_counter.hpp"
#endif
namespace test_contact {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using Eigen::Vector3d;

namespace {

constexpr double kDt = 1e-3;  // s, control tick
constexpr double kG = 9.81;   // m/s^2

// The analytic plane {x : n . (x - x0) = 0}, outward normal n. The patch is the plane itself
// (exact), centred on the tip, with a validity ball of `ball` (inf: never refreshed by events).
class PlaneSurface : public ContactSurface {
 public:
  PlaneSurface(const Vector3d& point_W, const Vector3d& normal_W, double ball = INFINITY)
      : x0_(point_W), n_(normal_W.normalized()), ball_(ball) {}
  void refreshPatch(const Vector3d& p_T_W, double /*tip_radius*/, ContactPatch& patch) const override {
    patch.valid = true;
    patch.setPlane(p_T_W - n_.dot(p_T_W - x0_) * n_, n_, 0);  // the tip's foot on the plane
    patch.centre_W = p_T_W;
    patch.radius = ball_;
    ++refreshes;
  }
  mutable long refreshes = 0;

 private:
  Vector3d x0_, n_;
  double ball_;
};

// A vehicle with a tool pointing down its z axis (the tip below the centre of mass), rotors off.
VehicleParams toolVehicle(double damping = 0.5, double exponent = 1.5, double inertia_scale = 1.0) {
  VehicleParams p;
  p.tool.contact.enabled = true;
  p.tool.contact.p_BT = Vector3d(0.0, 0.0, -0.2);
  p.tool.contact.damping = damping;
  p.tool.contact.exponent = exponent;
  p.inertia *= inertia_scale;
  return p;
}

// Rotors at rest and servos at zero (the command and the actuator states all zero).
StateVector bodyState(const Vector3d& p_W, const Vector3d& v_W, const Eigen::Quaterniond& q_WB = Eigen::Quaterniond::Identity(),
                      const Vector3d& w_B = Vector3d::Zero()) {
  StateVector x = StateVector::Zero();
  x.segment<3>(idx::kP) = p_W;
  x.segment<3>(idx::kV) = v_W;
  x[idx::kQ] = q_WB.w();
  x[idx::kQ + 1] = q_WB.x();
  x[idx::kQ + 2] = q_WB.y();
  x[idx::kQ + 3] = q_WB.z();
  x.segment<3>(idx::kW) = w_B;
  return x;
}

struct Method {
  const char* name;
  IntegratorMethod method;
  bool exact_actuators;  // CVODE/ARKODE: the 13-state path (false: the full 37 states)
};
const Method kMethods[] = {{"cvode_adams_reduced", IntegratorMethod::kCvodeAdams, true},
                           {"cvode_adams_full", IntegratorMethod::kCvodeAdams, false},
                           {"cvode_bdf_reduced", IntegratorMethod::kCvodeBdf, true},
                           {"arkode_erk_reduced", IntegratorMethod::kArkodeErk, true},
                           {"arkode_erk_full", IntegratorMethod::kArkodeErk, false},
                           {"rk4", IntegratorMethod::kRk4, false}};

IntegratorConfig configOf(const Method& m) {
  IntegratorConfig c;
  c.method = m.method;
  c.exact_actuators = m.exact_actuators;
  return c;
}

// Integrates `ticks` ticks with the zero command, calling obs(k, x) after each.
void simulate(Integrator& integ, StateVector& x, long ticks,
              const std::function<void(long, const StateVector&)>& obs = nullptr) {
  const ActuatorCommand cmd;
  for (long k = 0; k < ticks; ++k) {
    ASSERT_TRUE(integ.advance(static_cast<double>(k) * kDt, static_cast<double>(k + 1) * kDt, cmd, x)) << integ.error();
    if (obs) obs(k + 1, x);
  }
}

[[maybe_unused]] ContactSample sampleOf(const Model& model, const Integrator& integ, const StateVector& x) {
  ContactSample s;
  contactSampleAt(model, integ.contactPatch(), x.data(), s);
  return s;
}

// The Hunt-Crossley rebound speed for f = k d^e (1 + c d') (docs/contact.md): the root in
// (0, 1/c) of c v_out + ln(1 - c v_out) = -(c v_in - ln(1 + c v_in)), by bisection.
[[maybe_unused]] double huntCrossleyReboundSpeed(double c, double v_in) {
  const double rhs = -(c * v_in - std::log1p(c * v_in));
  double lo = 0.0, hi = 1.0 / c;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (c * mid + std::log1p(-c * mid) > rhs ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Kinetic + gravitational + the contact's elastic energy k d^(e+1) / (e + 1) (rotors off).
[[maybe_unused]] double mechanicalEnergy(const Model& m, const ContactPatch* patch, const StateVector& x) {
  const Vector3d v = x.segment<3>(idx::kV), w = x.segment<3>(idx::kW);
  ContactSample s;
  contactSampleAt(m, patch, x.data(), s);
  const ContactParams& c = m.params.tool.contact;
  const double elastic = c.stiffness * std::pow(s.penetration, c.exponent + 1.0) / (c.exponent + 1.0);
  return 0.5 * m.mass * v.squaredNorm() + 0.5 * w.dot(m.J_B * w) - m.mass * m.g_W.dot(x.segment<3>(idx::kP)) +
         elastic;
}

// Velocity (W) of the vehicle's point at the contact p_C = p_T - r n.
[[maybe_unused]] Vector3d contactPointVelocity(const Model& m, const Vector3d& n, const StateVector& x) {
  const Eigen::Matrix3d R = rotationWB(x);
  const ContactParams& c = m.params.tool.contact;
  const Vector3d p_BC = c.p_BT - c.tip_radius * (R.transpose() * n);
  return x.segment<3>(idx::kV) + R * Vector3d(x.segment<3>(idx::kW)).cross(p_BC);
}

}  // namespace

#ifndef MORPHEUS_COUNT_ALLOCATIONS

// The force law itself at hand-made states: continuity at onset, never pulling, the wrench's
// point of application and frames.
TEST(ContactLaw, HuntCrossleyCoulombAtTheContactPoint) {
  ContactParams c = toolVehicle().tool.contact;
  ContactPatch patch;
  patch.valid = true;
  patch.setPlane(Vector3d::Zero(), Vector3d::UnitZ(), 0);
  patch.radius = INFINITY;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.3, Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Vector3d p_T_wanted(0.1, -0.2, c.tip_radius - 1e-3);  // 1 mm penetration
  const Vector3d p_W = p_T_wanted - R * c.p_BT;
  const Vector3d w_B(0.0, 0.0, 0.0);
  ContactSample s;
  contactSample(c, patch, p_W, Vector3d(0.5, 0.0, -0.1), R, w_B, s);
  ASSERT_TRUE(s.in_contact);
  EXPECT_NEAR(s.penetration, 1e-3, 1e-15);
  const double fn = c.stiffness * std::pow(1e-3, c.exponent) * (1.0 + c.damping * 0.1);
  EXPECT_NEAR(s.normal_force, fn, 1e-12 * fn);
  EXPECT_NEAR(s.f_W.z(), fn, 1e-12 * fn);
  // Sliding along +x at 0.5 m/s >> v_s: friction -mu f_n / sqrt(1 + (v_s/v)^2) along x.
  EXPECT_NEAR(s.f_W.x(), -c.friction * fn * 0.5 / std::hypot(0.5, c.stiction_velocity), 1e-12 * fn);
  EXPECT_NEAR((R * s.f_B - s.f_W).norm(), 0.0, 1e-12 * fn);
  // The moment about the centre of mass of f_W at p_C = p_T - r n.
  const Vector3d p_C = p_T_wanted - c.tip_radius * Vector3d::UnitZ();
  EXPECT_NEAR((s.p_C_W - p_C).norm(), 0.0, 1e-15);
  EXPECT_NEAR((R * s.tau_B - (p_C - p_W).cross(s.f_W)).norm(), 0.0, 1e-12 * fn);
  // Separating fast (1 + c d' < 0): no pull.
  contactSample(c, patch, p_W, Vector3d(0.0, 0.0, 3.0), R, w_B, s);
  EXPECT_TRUE(s.in_contact);
  EXPECT_EQ(s.normal_force, 0.0);
  EXPECT_EQ(s.f_W.norm(), 0.0);
  // At onset the force is continuous: a penetration of 1e-12 m gives k d^e (1 + c d') ~ 2e-14 N.
  contactSample(c, patch, p_W + Vector3d(0, 0, 1e-3 - 1e-12), Vector3d(0, 0, -1.0), R, w_B, s);
  EXPECT_TRUE(s.in_contact);
  EXPECT_LT(s.normal_force, 1e-13);
  // Without a patch, or without the tool: nothing.
  patch.valid = false;
  contactSample(c, patch, p_W, Vector3d::Zero(), R, w_B, s);
  EXPECT_FALSE(s.in_contact);
  EXPECT_TRUE(std::isinf(s.gap));
}

// (a) Constant-velocity approach, gravity off, rotors off: the first event is the gap's zero,
// falling, at the analytic time (z_T0 - r) / |v|, to 1e-9 s, for every method; and the same
// under gravity, at the root of h0 - v t - g t^2 / 2.
TEST(ContactEvents, OnsetTimeByRootFinding) {
  for (const double g : {0.0, kG}) {
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(std::string(meth.name) + " g=" + std::to_string(g));
    const Model model(toolVehicle(), false, Vector3d(0, 0, -g));
    const PlaneSurface plane(Vector3d::Zero(), Vector3d::UnitZ());
    Integrator integ(model, configOf(meth));
    integ.setContactSurface(&plane);
    const double z0 = 0.5003456789, speed = 1.3;  // the tip's lowest point at z0 - 0.2 - 0.01
    const double h0 = z0 - 0.2 - model.params.tool.contact.tip_radius;
    const double t_onset = g == 0.0 ? h0 / speed : (-speed + std::sqrt(speed * speed + 2.0 * g * h0)) / g;
    StateVector x = bodyState(Vector3d(0.1, 0.2, z0), Vector3d(0.0, 0.0, -speed));
    simulate(integ, x, 500);
    const ContactEventLog& log = integ.contactEventLog();
    ASSERT_GE(log.size(), 2);
    EXPECT_EQ(log.at(0).function, 0);
    EXPECT_EQ(log.at(0).direction, -1);
    EXPECT_NEAR(log.at(0).t, t_onset, 1e-9);
    // ... and a release (the gap rising through zero) after it.
    bool released = false;
    for (int i = 1; i < log.size(); ++i) released = released || (log.at(i).function == 0 && log.at(i).direction == 1);
    EXPECT_TRUE(released);
    EXPECT_GE(integ.stats().contact_events, 2);
  }
  }
}

// Event [1]: pulled off the plane faster than 1/c (here by an upward acceleration of 1000 m/s^2),
// the Hunt-Crossley force reaches zero (1 + c d' falling through 0) before the gap opens, and
// stays zero (never pulling) until the release.
TEST(ContactEvents, ForceReachesZeroBeforeReleaseWhenPulledOff) {
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    const Model model(toolVehicle(0.5), false, Vector3d(0, 0, 1000.0));
    const ContactParams& c = model.params.tool.contact;
    const PlaneSurface plane(Vector3d::Zero(), Vector3d::UnitZ());
    Integrator integ(model, configOf(meth));
    integ.setContactSurface(&plane);
    StateVector x = bodyState(Vector3d(0.0, 0.0, 0.2 + c.tip_radius - 0.01), Vector3d::Zero());  // 1 cm in
    double min_force = INFINITY;
    simulate(integ, x, 10, [&](long, const StateVector& xk) { min_force = std::min(min_force, sampleOf(model, integ, xk).normal_force); });
    const ContactEventLog& log = integ.contactEventLog();
    ASSERT_GE(log.size(), 2);
    EXPECT_EQ(log.at(0).function, 1);
    EXPECT_EQ(log.at(0).direction, -1);
    EXPECT_EQ(log.at(1).function, 0);
    EXPECT_EQ(log.at(1).direction, 1);
    EXPECT_LT(log.at(0).t, log.at(1).t);
    EXPECT_GE(min_force, 0.0);
    EXPECT_GT(x[idx::kV + 2], 1.0 / c.damping);
  }
}

// (b) Resting on the tip under gravity (the push m g along the tip's line through the centre of
// mass): the steady normal force equals m g to 1e-6 relative, the penetration (m g / k)^(1/e).
TEST(ContactPhysics, PressedTipSteadyForceAndPenetration) {
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    const Model model(toolVehicle(/*damping=*/5.0), false, Vector3d(0, 0, -kG));
    const ContactParams& c = model.params.tool.contact;
    const PlaneSurface plane(Vector3d::Zero(), Vector3d::UnitZ());
    Integrator integ(model, configOf(meth));
    integ.setContactSurface(&plane);
    StateVector x = bodyState(Vector3d(0.0, 0.0, 0.2 + c.tip_radius + 1e-3), Vector3d::Zero());
    simulate(integ, x, 2000);
    const ContactSample s = sampleOf(model, integ, x);
    const double push = model.mass * kG;
    ASSERT_TRUE(s.in_contact);
    EXPECT_NEAR(s.normal_force, push, 1e-6 * push);
    const double d = std::pow(push / c.stiffness, 1.0 / c.exponent);
    EXPECT_NEAR(s.penetration, d, 1e-6 * d);
    // The body wrench includes the contact force (fx..tz: the total non-gravity wrench).
    StateVector xdot;
    BodyWrench w;
    rhs(model, ActuatorCommand{}, x.data(), xdot.data(), &w, nullptr, integ.contactPatch());
    EXPECT_NEAR((w.f_contact_B - s.f_B).norm(), 0.0, 1e-12 * push);
    EXPECT_NEAR((w.f_B - s.f_B).norm(), 0.0, 1e-12 * push);  // rotors off: all of it
    EXPECT_NEAR(xdot.segment<3>(idx::kV).norm(), 0.0, 1e-6 * kG);
  }
}

// (c) A throw onto the plane (gravity off: the impact alone), tip under the centre of mass so the
// motion stays 1-D: the rebound speed obeys the Hunt-Crossley relation
//   c v_out + ln(1 - c v_out) = -(c v_in - ln(1 + c v_in)),
// whatever k, e and m, for linear and Hertz exponents.
TEST(ContactPhysics, ReboundSpeedFollowsHuntCrossleyRestitution) {
  for (double e : {1.0, 1.5}) {
    for (double v_in : {0.2, 0.8}) {
      for (const Method& meth : kMethods) {
        SCOPED_TRACE(std::string(meth.name) + " e=" + std::to_string(e) + " v_in=" + std::to_string(v_in));
        const Model model(toolVehicle(0.5, e), false, Vector3d::Zero());
        const PlaneSurface plane(Vector3d::Zero(), Vector3d::UnitZ());
        Integrator integ(model, configOf(meth));
        integ.setContactSurface(&plane);
        StateVector x = bodyState(Vector3d(0.0, 0.0, 0.2 + 0.01 + 0.002), Vector3d(0.0, 0.0, -v_in));
        simulate(integ, x, 200);
        ASSERT_FALSE(sampleOf(model, integ, x).in_contact);
        const double v_out = huntCrossleyReboundSpeed(model.params.tool.contact.damping, v_in);
        // The damped rebound is slower; to first order e_r = 1 - (2/3) c v_in.
        EXPECT_LT(v_out, v_in);
        // The global error of the ~0.05 s impact: CVODE Adams at its automatic order 3 (exact
        // actuators) leaves 1.6e-7 relative at rtol 1e-10 (measured), RK4 with 1e-4 s steps less.
        EXPECT_NEAR(x[idx::kV + 2], v_out, 5e-7 * v_in);
        EXPECT_NEAR(x[idx::kV], 0.0, 1e-12);
      }
    }
  }
  // ... and that error is the integrator's: it shrinks with the tolerance (measured 5e-9).
  const Model model(toolVehicle(0.5, 1.5), false, Vector3d::Zero());
  const PlaneSurface plane(Vector3d::Zero(), Vector3d::UnitZ());
  IntegratorConfig tight;
  tight.rtol = tight.atol = 1e-12;
  Integrator integ(model, tight);
  integ.setContactSurface(&plane);
  StateVector x = bodyState(Vector3d(0.0, 0.0, 0.2 + 0.01 + 0.002), Vector3d(0.0, 0.0, -0.2));
  simulate(integ, x, 200);
  EXPECT_NEAR(x[idx::kV + 2], huntCrossleyReboundSpeed(0.5, 0.2), 2e-8 * 0.2);
}

// (d) Sliding: resting on the tip at the equilibrium penetration, moving at 0.5 m/s along x on a
// level plane: |f_t| / f_n = mu while |v_t| >> v_s (the law's deficit (v_s / v)^2 / 2 < 1e-5
// here), and the body decelerates at mu g. (Inertia scaled up so that the friction's moment
// about the centre of mass does not turn the body measurably in the 0.1 s.)
TEST(ContactPhysics, SlidingFrictionRatioIsMu) {
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    const Model model(toolVehicle(0.5, 1.5, 1e6), false, Vector3d(0, 0, -kG));
    const ContactParams& c = model.params.tool.contact;
    const PlaneSurface plane(Vector3d::Zero(), Vector3d::UnitZ());
    Integrator integ(model, configOf(meth));
    integ.setContactSurface(&plane);
    const double d = std::pow(model.mass * kG / c.stiffness, 1.0 / c.exponent);
    const double v0 = 0.5;
    StateVector x = bodyState(Vector3d(0.0, 0.0, 0.2 + c.tip_radius - d), Vector3d(v0, 0.0, 0.0));
    double worst = 0.0;
    simulate(integ, x, 100, [&](long, const StateVector& xk) {
      const ContactSample s = sampleOf(model, integ, xk);
      ASSERT_TRUE(s.in_contact);
      const double ft = std::hypot(s.f_W.x(), s.f_W.y());
      worst = std::max(worst, std::abs(ft / s.normal_force - c.friction));
    });
    EXPECT_LT(worst, 1e-4 * c.friction);
    const double t = 100 * kDt;
    EXPECT_NEAR(x[idx::kV], v0 - c.friction * kG * t, 1e-4 * v0);
  }
}

// (d) Sticking: on a plane tilted by theta with tan(theta) = rho mu (rho = 0.5), the push
// m g sin(theta) is below mu f_n = mu m g cos(theta): the tip creeps at the regularised law's
// steady speed v_s rho / sqrt(1 - rho^2) (docs/contact.md) and never faster.
TEST(ContactPhysics, PushBelowCoulombLimitDoesNotSlide) {
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    const Model model(toolVehicle(5.0, 1.5, 1e6), false, Vector3d(0, 0, -kG));
    const ContactParams& c = model.params.tool.contact;
    const double rho = 0.5, theta = std::atan(rho * c.friction);
    const Vector3d n(std::sin(theta), 0.0, std::cos(theta));
    const PlaneSurface plane(Vector3d::Zero(), n);
    Integrator integ(model, configOf(meth));
    integ.setContactSurface(&plane);
    // Body z along n, resting at the equilibrium penetration of the normal load.
    const Eigen::Quaterniond q(Eigen::AngleAxisd(theta, Vector3d::UnitY()));
    const double d = std::pow(model.mass * kG * std::cos(theta) / c.stiffness, 1.0 / c.exponent);
    StateVector x = bodyState((0.2 + c.tip_radius - d) * n, Vector3d::Zero(), q);
    const double v_creep = c.stiction_velocity * rho / std::sqrt(1.0 - rho * rho);
    double v_max = 0.0;
    simulate(integ, x, 500, [&](long, const StateVector& xk) {
      const Vector3d v = contactPointVelocity(model, n, xk);
      v_max = std::max(v_max, (v - n.dot(v) * n).norm());
    });
    const Vector3d v = contactPointVelocity(model, n, x);
    EXPECT_NEAR((v - n.dot(v) * n).norm(), v_creep, 1e-3 * v_creep);
    EXPECT_LT(v_max, v_creep * (1.0 + 1e-3));
    EXPECT_LT(v_creep, c.stiction_velocity);
  }
}

// (e) Random impacts (positions, orientations, velocities toward the plane, spins), gravity on,
// rotors off: the mechanical energy never rises from one tick to the next beyond the
// integration tolerance (damping and friction only dissipate).
TEST(ContactPhysics, RandomImpactsNeverCreateEnergy) {
  std::mt19937 rng(20261216);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Method methods[] = {kMethods[0], kMethods[1], kMethods[5]};
  for (int trial = 0; trial < 24; ++trial) {
    const Method& meth = methods[trial % 3];
    SCOPED_TRACE(std::string(meth.name) + " trial " + std::to_string(trial));
    VehicleParams p = toolVehicle(0.5 + 2.0 * (u(rng) + 1.0));
    p.tool.contact.p_BT = Vector3d(0.45 * u(rng), 0.2 * u(rng), -0.2 + 0.05 * u(rng));
    p.tool.contact.friction = 0.6 * (u(rng) + 1.0);
    // Tips up to 5 cm and spins up to 15 rad/s: the contact point's velocity differs from the tip
    // centre's by w x r n, which the friction law must use (its power is f_t . v_C).
    p.tool.contact.tip_radius = 0.03 + 0.02 * u(rng);
    const Model model(p, false, Vector3d(0, 0, -kG));
    const Vector3d n = Vector3d(0.3 * u(rng), 0.3 * u(rng), 1.0).normalized();
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * u(rng), Vector3d(u(rng), u(rng), u(rng)).normalized()));
    const Vector3d p_T0 = Vector3d(u(rng), u(rng), 0.0);
    const Vector3d p_W = p_T0 + (p.tool.contact.tip_radius + 0.003) * n - q * p.tool.contact.p_BT;
    const Vector3d w_B = 15.0 * Vector3d(u(rng), u(rng), u(rng));
    // The tip centre heads into the plane at 0.5..2 m/s, with a random tangential part.
    const Vector3d v_T = -(0.5 + 0.75 * (u(rng) + 1.0)) * n + 0.8 * Vector3d(u(rng), u(rng), u(rng)).cross(n);
    const Vector3d v_W = v_T - q * w_B.cross(p.tool.contact.p_BT);
    const PlaneSurface plane(p_T0, n);
    Integrator integ(model, configOf(meth));
    integ.setContactSurface(&plane);
    StateVector x = bodyState(p_W, v_W, q, w_B);
    double e_prev = mechanicalEnergy(model, nullptr, x);
    const double scale = e_prev + model.mass * kG;  // J
    const double tol = meth.method == IntegratorMethod::kRk4 ? 1e-8 * scale : 1e-9 * scale;
    double worst_rise = -INFINITY, e0 = e_prev;
    long contact_ticks = 0;
    simulate(integ, x, 150, [&](long, const StateVector& xk) {
      const double e = mechanicalEnergy(model, integ.contactPatch(), xk);
      worst_rise = std::max(worst_rise, e - e_prev);
      e_prev = e;
      contact_ticks += sampleOf(model, integ, xk).in_contact ? 1 : 0;
    });
    EXPECT_GT(contact_ticks, 0);
    EXPECT_LT(worst_rise, tol);
    EXPECT_LT(e_prev, e0);  // something was dissipated
  }
}

// The patch refreshed at the events where the tip leaves a finite validity ball (and at tick
// starts outside it) gives the same trajectory as the one patch valid everywhere: exact for a
// plane whatever the point chosen on it.
TEST(ContactEvents, FiniteValidityBallRefreshesAtItsEdge) {
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    const Model model(toolVehicle(0.5, 1.5, 1e4), false, Vector3d(0, 0, -kG));
    const ContactParams& c = model.params.tool.contact;
    const double d = std::pow(model.mass * kG / c.stiffness, 1.0 / c.exponent);
    const StateVector x0 = bodyState(Vector3d(0.0, 0.0, 0.2 + c.tip_radius - d), Vector3d(1.0, 0.3, 0.0));
    StateVector x_inf = x0, x_ball = x0;
    const PlaneSurface everywhere(Vector3d::Zero(), Vector3d::UnitZ());
    const PlaneSurface local(Vector3d::Zero(), Vector3d::UnitZ(), 0.02);
    Integrator a(model, configOf(meth)), b(model, configOf(meth));
    a.setContactSurface(&everywhere);
    b.setContactSurface(&local);
    simulate(a, x_inf, 100);
    simulate(b, x_ball, 100);
    // About 0.1 m slid: one ball of 2 cm after another; each refresh at an event [2].
    EXPECT_EQ(everywhere.refreshes, 1);
    EXPECT_GE(local.refreshes, 4);
    EXPECT_EQ(b.stats().patch_refreshes, local.refreshes);
    long ball_events = 0;
    for (int i = 0; i < b.contactEventLog().size(); ++i) ball_events += b.contactEventLog().at(i).function == 2;
    EXPECT_GE(ball_events, 3);
    const double tol = meth.method == IntegratorMethod::kRk4 ? 1e-9 : 1e-8;
    EXPECT_NEAR((x_inf.segment<13>(0) - x_ball.segment<13>(0)).norm(), 0.0, tol);
  }
}

// The same impact (spin, oblique, friction) under RK4 and CVODE agrees within their tolerances.
// RK4 needs steps well below the friction regularisation's time constant m v_s / (mu f_n)
// (~1e-4 s here): 20 substeps per 1 ms tick (measured 9e-9 from a tight CVODE reference; 10
// substeps leave 3e-6, docs/contact.md).
TEST(ContactEvents, Rk4AndCvodeAgree) {
  const Model model(toolVehicle(1.0), false, Vector3d(0, 0, -kG));
  const PlaneSurface plane(Vector3d::Zero(), Vector3d(0.1, -0.2, 1.0));
  const StateVector x0 = bodyState(Vector3d(0.05, 0.0, 0.22), Vector3d(0.4, -0.2, -0.7),
                                   Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Vector3d(1, 1, 0).normalized())),
                                   Vector3d(1.0, -2.0, 0.5));
  StateVector ref = x0;
  {
    Integrator integ(model, configOf(kMethods[0]));
    integ.setContactSurface(&plane);
    simulate(integ, ref, 200);
    EXPECT_GE(integ.stats().contact_events, 2);
  }
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    StateVector x = x0;
    IntegratorConfig config = configOf(meth);
    config.substeps = 20;
    Integrator integ(model, config);
    integ.setContactSurface(&plane);
    simulate(integ, x, 200);
    const double tol = 1e-7;
    EXPECT_NEAR((x.segment<13>(0) - ref.segment<13>(0)).norm(), 0.0, tol);
  }
}

// Contact that cannot act (no tool, or no surface) leaves every method's trajectory bitwise
// that of the contact-free integrator, on a flight with the actuators moving.
TEST(ContactEvents, DisabledContactIsBitwiseUnchanged) {
  ActuatorCommand cmd;
  for (int i = 0; i < kNumArms; ++i) {
    cmd.alpha[i] = 0.1 * (i + 1);
    cmd.beta[i] = -0.05 * i;
    cmd.omega[2 * i] = 600.0 + 10.0 * i;
    cmd.omega[2 * i + 1] = 590.0;
  }
  const StateVector x0 = bodyState(Vector3d(0, 0, 0.2), Vector3d(0.1, 0.0, -0.5));
  const PlaneSurface plane(Vector3d::Zero(), Vector3d::UnitZ());
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    VehicleParams no_tool;
    VehicleParams tool = toolVehicle();
    tool.tool.contact.enabled = false;
    const Model plain(no_tool, false), off(tool, false), no_surface(toolVehicle(), false);
    StateVector a = x0, b = x0, c = x0;
    Integrator ia(plain, configOf(meth)), ib(off, configOf(meth)), ic(no_surface, configOf(meth));
    ib.setContactSurface(&plane);  // no tool: the surface is ignored
    for (long k = 0; k < 50; ++k) {
      const double t0 = static_cast<double>(k) * kDt, t1 = static_cast<double>(k + 1) * kDt;
      ASSERT_TRUE(ia.advance(t0, t1, cmd, a));
      ASSERT_TRUE(ib.advance(t0, t1, cmd, b));
      ASSERT_TRUE(ic.advance(t0, t1, cmd, c));
    }
    for (int k = 0; k < idx::kSize; ++k) {
      EXPECT_EQ(a[k], b[k]) << k;
      EXPECT_EQ(a[k], c[k]) << k;
    }
    EXPECT_EQ(ib.contactPatch(), nullptr);
    EXPECT_EQ(ib.stats().rhs_evals, ia.stats().rhs_evals);
  }
}

#else  // MORPHEUS_COUNT_ALLOCATIONS

// A tick with the tip in contact, and ticks with patch refreshes at events [2] and at tick
// starts, allocate nothing (after setContactSurface, which allocates the root finders' memory).
TEST(ContactNoAllocation, ContactTicksWithRefreshes) {
  for (const Method& meth : kMethods) {
    SCOPED_TRACE(meth.name);
    const Model model(toolVehicle(0.5, 1.5, 1e4), false, Vector3d(0, 0, -kG));
    const ContactParams& c = model.params.tool.contact;
    const double d = std::pow(model.mass * kG / c.stiffness, 1.0 / c.exponent);
    const PlaneSurface local(Vector3d::Zero(), Vector3d::UnitZ(), 0.005);
    Integrator integ(model, configOf(meth));
    integ.setContactSurface(&local);
    StateVector x = bodyState(Vector3d(0.0, 0.0, 0.2 + c.tip_radius - d + 1e-4), Vector3d(1.0, 0.0, -0.01));
    simulate(integ, x, 5);  // warm-up
    const long refreshes0 = local.refreshes;
    g_allocations = 0;
    g_counting = true;
    simulate(integ, x, 50);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_GE(local.refreshes - refreshes0, 5);
    ContactSample s;
    contactSampleAt(model, integ.contactPatch(), x.data(), s);
    EXPECT_TRUE(s.in_contact);
  }
}

#endif
}  // namespace test_contact
