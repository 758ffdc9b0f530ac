#include "morpheus/control/allocation.hpp"

#include "morpheus/control/linalg.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace morpheus {

namespace {

double smoothstep(double x) {
  const double c = std::min(1.0, std::max(0.0, x));
  return c * c * (3.0 - 2.0 * c);
}

constexpr double kAngleTol = 1e-12;
constexpr double kTransitSettle = 0.02;  // rad, a transit ends when the servo is this close to its end

bool inRange(double v, double lo, double hi) { return v >= lo - kAngleTol && v <= hi + kAngleTol; }

// d wrapped into [-pi, pi], for |d| <= 2 pi: the difference of two angles in [-pi, pi] (servo
// ranges and atan2 results). A branch instead of std::remainder, which was 5.5 % of a closed-loop
// hover's instructions (callgrind), spent in the seam check at every tick.
double wrapPi(double d) { return d > M_PI ? d - 2.0 * M_PI : d < -M_PI ? d + 2.0 * M_PI : d; }

// The alpha that points the thrust at azimuth a_star, reached from a_ref the short way.
double shortWay(double a_ref, double a_star) { return a_ref + wrapPi(a_star - a_ref); }

}  // namespace

Vector12 closedFormAllocation(double lx, double ly, const Vector6& w) {
  const double r2 = lx * lx + ly * ly;
  const Eigen::Vector3d f = w.head<3>();
  const double tx = w[3], ty = w[4], tz = w[5];
  // Arm signs (x_i, y_i) = (+,+), (+,-), (-,-), (-,+); the paper's roll, pitch and yaw terms.
  const double sx[4] = {1, 1, -1, -1};
  const double sy[4] = {1, -1, -1, 1};
  Vector12 t;
  for (int i = 0; i < 4; ++i) {
    const double x = sx[i] * lx, y = sy[i] * ly;
    Eigen::Vector3d ti = f / 4.0;
    ti.z() += sy[i] * tx / (4.0 * ly) - sx[i] * ty / (4.0 * lx);
    ti += (tz / (4.0 * r2)) * Eigen::Vector3d(-y, x, 0.0);  // (tau_z / 4 r) t_psi_i
    t.segment<3>(3 * i) = ti;
  }
  return t;
}

Allocator::Allocator(const Model& model, const AllocatorConfig& config) : model_(model), config_(config) {
  M_.setZero();
  for (int i = 0; i < 4; ++i) {
    M_.block<3, 3>(0, 3 * i).setIdentity();
    M_.block<3, 3>(3, 3 * i) = skew(model.p_BA[i]);
  }
  const Eigen::Matrix<double, 6, 6> MMt = M_ * M_.transpose();
  N_ = M_.transpose() * MMt.ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  const auto& p = model.p_BA;
  lx_ = p[0].x();
  ly_ = p[0].y();
  closed_form_exact_ = lx_ > 0 && ly_ > 0;
  const Eigen::Vector3d ref[4] = {{lx_, ly_, 0}, {lx_, -ly_, 0}, {-lx_, -ly_, 0}, {-lx_, ly_, 0}};
  for (int i = 0; i < 4; ++i) closed_form_exact_ = closed_form_exact_ && (p[i] - ref[i]).norm() <= 1e-12;
  const RotorParams& r = model.params.rotor;
  t_max_ = 2.0 * r.thrust_coefficient * r.speed_max * r.speed_max;
}

void Allocator::inverseKinematics(const Eigen::Vector3d& t, double a0, double b0, double hold, double& alpha,
                                  double& beta, double& omega, Eigen::Vector3d* u_B, int side) const {
  const ServoParams& sv = model_.params.servo;
  const RotorParams& ro = model_.params.rotor;
  const double mag = t.norm();
  omega = std::sqrt(mag / (2.0 * ro.thrust_coefficient));
  omega = std::min(std::max(omega, ro.speed_min), ro.speed_max);
  if (mag < 1e-12) {  // no direction to point: hold the servos
    alpha = a0;
    beta = b0;
    if (u_B) *u_B = thrustDirection(alpha, beta);
    return;
  }
  // The direction the chosen angles give, when known without new sines and cosines.
  Eigen::Vector3d u_known;
  bool known = false;
  const double r_xz = std::sqrt(t.x() * t.x() + t.z() * t.z());  // |t| ~ N: no overflow
  const double a_star = std::atan2(t.x(), t.z());
  const double b_star = std::atan2(-t.y(), r_xz);
  // Equivalent (alpha, beta): (a* + 2k pi, b*), (a* + pi + 2k pi, pi - b*), (a* + pi + 2k pi, -pi - b*).
  const double a_pick = side > 0 ? sv.alpha_max : side < 0 ? sv.alpha_min : a0;  // nearest to this
  double best = INFINITY;
  double a_best = std::min(std::max(a_star, sv.alpha_min), sv.alpha_max);
  double b_best = std::min(std::max(b_star, sv.beta_min), sv.beta_max);
  for (int k = -2; k <= 2; ++k) {
    const double cands[3][2] = {{a_star + 2 * k * M_PI, b_star},
                                {a_star + M_PI + 2 * k * M_PI, M_PI - b_star},
                                {a_star + M_PI + 2 * k * M_PI, -M_PI - b_star}};
    for (const auto& c : cands) {
      if (!inRange(c[0], sv.alpha_min, sv.alpha_max) || !inRange(c[1], sv.beta_min, sv.beta_max)) continue;
      const double d = (c[0] - a_pick) * (c[0] - a_pick) + (c[1] - b0) * (c[1] - b0);
      if (d < best) {
        best = d;
        a_best = c[0];
        b_best = c[1];
      }
    }
  }
  if (config_.seam_guard) {
    // Short-way clamp: never the long way round (more than pi) to an in-range solution when the
    // short way is blocked by an end: stop at the end (the allocation's side constraints make
    // this a rounding-level clamp; it is the safety net).
    // (a_short may also be in range by the angle tolerance while its 2 pi sibling the loop saw
    // was not: a direction on the seam itself.)
    const double a_short = shortWay(a_pick, a_star);
    if (best == INFINITY || std::abs(a_best - a_pick) > M_PI + 1e-9) {
      a_best = a_short;
      b_best = b_star;
      // Exact when in range; otherwise the direction comes from the clamped angles.
      if (!inRange(a_short, sv.alpha_min, sv.alpha_max)) best = INFINITY;
    }
  }
  if (hold <= 0.0) {
    alpha = a_best;
    beta = b_best;
    // Every candidate points along t: (sin(a* + pi), cos(a* + pi)) = -(sin a*, cos a*) and
    // cos(+-pi - b*) = -cos b* cancel in u; sin(+-pi - b*) = sin b*.
    if (best < INFINITY) {
      u_known = t / mag;
      known = true;
    }
  } else {
    // Near lock alpha barely changes the thrust direction but the nearest solution can jump:
    // limit the alpha step per control tick to rate_max dt / hold (continuous in hold; at full
    // lock no faster than the servo), then the beta that best points the thrust for that alpha.
    const double max_step = sv.rate_max * config_.control_period / hold;
    alpha = a0 + std::min(std::max(a_best - a0, -max_step), max_step);
    const double sa = std::sin(alpha), ca = std::cos(alpha);
    const double along = sa * t.x() + ca * t.z();
    beta = std::atan2(-t.y(), along);
    if (!inRange(beta, sv.beta_min, sv.beta_max)) {
      if (inRange(beta - 2 * M_PI, sv.beta_min, sv.beta_max)) {
        beta -= 2 * M_PI;
      } else if (inRange(beta + 2 * M_PI, sv.beta_min, sv.beta_max)) {
        beta += 2 * M_PI;
      }
    }
    // beta = atan2(-t_y, along) (2 pi shifts change neither sine nor cosine).
    const double rho = std::sqrt(t.y() * t.y() + along * along);
    if (rho > 0.0) {
      const double sb = -t.y() / rho, cb = along / rho;
      u_known = Eigen::Vector3d(sa * cb, -sb, ca * cb);
      known = true;
    }
  }
  const double a_free = alpha, b_free = beta;
  alpha = std::min(std::max(alpha, sv.alpha_min), sv.alpha_max);
  beta = std::min(std::max(beta, sv.beta_min), sv.beta_max);
  if (u_B) *u_B = (known && alpha == a_free && beta == b_free) ? u_known : thrustDirection(alpha, beta);
}

Eigen::Vector3d Allocator::sideNormal(int side) const {
  const ServoParams& sv = model_.params.servo;
  // sin(a_e - a) >= 0 at the upper end, sin(a - a_e) >= 0 at the lower, for u = (sin a, ., cos a).
  if (side > 0) return {-std::cos(sv.alpha_max), 0.0, std::sin(sv.alpha_max)};
  return {std::cos(sv.alpha_min), 0.0, -std::sin(sv.alpha_min)};
}

void Allocator::seamSides(const Vector12& t0, const double* a_ref, int excluded, int* side, int* pick,
                          bool* at_end) const {
  const ServoParams& sv = model_.params.servo;
  const double m = config_.seam_margin;
  for (int i = 0; i < 4; ++i) {
    side[i] = pick[i] = 0;
    at_end[i] = false;
    if (!config_.seam_guard || i == excluded) continue;
    const double up = sv.alpha_max - a_ref[i], lo = a_ref[i] - sv.alpha_min;
    const Eigen::Vector3d ti = t0.segment<3>(3 * i);
    const bool has_dir = ti.x() * ti.x() + ti.z() * ti.z() > 1e-18;
    if (up <= m || lo <= m) {  // (a) at an end: hold that side
      side[i] = up <= lo ? +1 : -1;
      at_end[i] = true;
      continue;
    }
    if (!has_dir) continue;
    const double a_star = std::atan2(ti.x(), ti.z());
    const double a_short = shortWay(a_ref[i], a_star);
    if (a_short > sv.alpha_max || a_short < sv.alpha_min) {  // (b) the short way crosses an end
      side[i] = a_short > sv.alpha_max ? +1 : -1;
    } else if (up > M_PI / 2 && lo > M_PI / 2) {
      // (c) From the middle of the range to a direction clearly nearer an end (by the margin)
      // than the middle: go to the preferred end when both ends are as near (a full-circle
      // range: the same direction). Near lock, where the azimuth is ill-defined, t_x dominates
      // t_z and this does not fire.
      const double reach = M_PI / 2 - m;
      const bool near_up = std::abs(wrapPi(a_star - sv.alpha_max)) < reach;
      const bool near_lo = std::abs(wrapPi(a_star - sv.alpha_min)) < reach;
      side[i] = near_up && near_lo ? preferredEnd(i) : near_up ? +1 : near_lo ? -1 : 0;
      pick[i] = side[i];
    }
  }
}

// The weighted minimum-norm map on a subspace: arm i's block of t is confined to the planes
// n . t_i = 0 of the constraints in `mask`, and the excluded arm to 0. With D = W^-1/2 and P_i
// the projection that removes the span of the D n of arm i's active constraints (orthonormalised
// in turn: an arm can have two, its rate-limit plane and the positivity of its in-plane part),
// t = D P y and
//   t = Q M^T (M Q M^T)^-1 w,   Q = D P D
// (the pseudo-inverse of M Q M^T when the constraints leave it singular: least squares).
bool Allocator::subspaceMap(const Vector12& winv, const ArmConstraint* con, int k, int mask, int excluded,
                            bool pseudo_inverse, Matrix12x6* H, const Vector6* w, Vector12* t) const {
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  Matrix12x6 G;
  Matrix6 A = Matrix6::Zero();
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
    if (i != excluded) {
      const Eigen::Vector3d d = winv.segment<3>(3 * i).cwiseSqrt();
      Q = winv.segment<3>(3 * i).asDiagonal();
      Eigen::Vector3d e[3];
      int ne = 0;
      for (int c = 0; c < k; ++c) {
        if (con[c].arm != i || !((mask >> c) & 1)) continue;
        Eigen::Vector3d v = d.cwiseProduct(con[c].n);  // D n, orthogonalised against the earlier ones
        for (int b = 0; b < ne; ++b) v -= e[b].dot(v) * e[b];
        const double nv = v.norm();
        if (nv <= 1e-12 * d.cwiseProduct(con[c].n).norm() || ne == 3) continue;
        e[ne++] = v / nv;
      }
      for (int b = 0; b < ne; ++b) {
        const Eigen::Vector3d dc = d.cwiseProduct(e[b]);  // D e
        Q -= dc * dc.transpose();
      }
    }
    const Eigen::Matrix<double, 6, 3> Mi = M_.block<6, 3>(0, 3 * i);
    G.block<3, 6>(3 * i, 0) = Q * Mi.transpose();
    A += Mi * G.block<3, 6>(3 * i, 0);
  }
  if (!pseudo_inverse) {
    const Eigen::LDLT<Matrix6> ldlt(A);
    // A (nearly) singular A means the constraints leave some wrench direction unreachable: the
    // equality problem has no exact solution (rounding would make one up).
    if (!ldltFullRank<6>(ldlt)) return false;
    if (t) *t = G * ldlt.solve(*w);
    if (H) *H = G * ldlt.solve(Matrix6::Identity());
    return true;
  }
  *H = G * psdPseudoInverse<6>(A);
  return true;
}

struct Allocator::Constrained {
  Vector12 t = Vector12::Zero();
  Matrix12x6 H = Matrix12x6::Zero();  // t = H w on the active set found (saturation scales through it)
  bool active = false;                // a side constraint is active
};

// min t' W t subject to M t = w, n_c . t_i = 0 for the equality constraints and n_c . t_i >= 0
// for the inequalities (at most 4 half spaces): each active set's equality problem is solved and
// the cheapest primal-feasible one kept, which for this convex problem is the optimum. None
// feasible: every constraint active, least squares.
bool Allocator::solveConstrained(const Vector6& w, const Vector12& winv, const ArmConstraint* con, int k,
                                 int excluded, Constrained& out) const {
  int eq_mask = 0, ineq[8], ni = 0;
  for (int c = 0; c < k; ++c) {
    if (con[c].equality) {
      eq_mask |= 1 << c;
    } else {
      ineq[ni++] = c;
    }
  }
  const double tol_w = 1e-9 * (1.0 + w.norm());
  double best = INFINITY;
  int best_mask = -1, n_feasible = 0;
  int feasible_masks[16];
  for (int sub = 0; sub < (1 << ni); ++sub) {
    int mask = eq_mask;
    for (int j = 0; j < ni; ++j) mask |= ((sub >> j) & 1) << ineq[j];
    // A superset of a feasible active set is never cheaper (a more constrained equality problem).
    bool superset = false;
    for (int f = 0; f < n_feasible; ++f) superset = superset || (mask & feasible_masks[f]) == feasible_masks[f];
    Vector12 t;
    if (superset || !subspaceMap(winv, con, k, mask, excluded, false, nullptr, &w, &t)) continue;
    if (!t.allFinite() || (M_ * t - w).norm() > tol_w) continue;
    bool feasible = true;
    for (int j = 0; j < ni; ++j) {
      const int c = ineq[j];
      const Eigen::Vector3d ti = t.segment<3>(3 * con[c].arm);
      const double nt = con[c].n.dot(ti);
      feasible = feasible && (((mask >> c) & 1) ? std::abs(nt) <= 1e-9 * ti.norm() : nt >= -1e-12 * ti.norm());
    }
    if (!feasible) continue;
    feasible_masks[n_feasible++] = mask;
    double cost = 0.0;
    for (int j = 0; j < 12; ++j) cost += winv[j] > 0.0 ? t[j] * t[j] / winv[j] : 0.0;
    if (cost < best) {
      best = cost;
      best_mask = mask;
      out.t = t;
      out.active = mask != 0;
    }
  }
  if (best_mask >= 0) {  // the map of the active set found, for the saturation step
    subspaceMap(winv, con, k, best_mask, excluded, false, &out.H, nullptr, nullptr);
    return true;
  }
  // None feasible: least squares on the equalities (the rate-limit planes) and the seam sides.
  int fallback = eq_mask;
  for (int j = 0; j < ni; ++j) {
    const int c = ineq[j];
    const bool plane_arm = [&] {
      for (int e = 0; e < k; ++e) {
        if (con[e].equality && con[e].arm == con[c].arm) return true;
      }
      return false;
    }();
    if (!plane_arm) fallback |= 1 << c;
  }
  subspaceMap(winv, con, k, fallback, excluded, true, &out.H, nullptr, nullptr);
  out.t = out.H * w;
  out.active = k > 0;
  return false;
}

void Allocator::transitCommand(const ActuatorCommand& previous, const SeamState& seam, AllocationResult& res) const {
  const int j = seam.transit_arm;
  const ServoParams& sv = model_.params.servo;
  const double target = seam.target > 0 ? sv.alpha_max : sv.alpha_min;
  double a = previous.alpha[j];
  if (seam.phase != SeamState::Phase::kSpinDown) {
    const double step = sv.rate_max * config_.control_period;  // the servo's own pace
    a += std::min(std::max(target - a, -step), step);
  }
  res.cmd.alpha[j] = a;
  res.cmd.beta[j] = previous.beta[j];
  res.cmd.omega[2 * j] = res.cmd.omega[2 * j + 1] = model_.params.rotor.speed_min;
}

double Allocator::seamLookahead() const {
  if (config_.seam_lookahead > 0.0) return config_.seam_lookahead;
  const ServoParams& sv = model_.params.servo;
  // The fade-out and the full ramp: an arm started this long before its direction reaches its end
  // is at the other end by then (docs/control.md, "Planning across the seam").
  return config_.transit_fade + (sv.alpha_max - sv.alpha_min) / sv.rate_max;
}

double Allocator::transitFade(const SeamState& seam) const {
  const double p = config_.transit_fade > 0.0
                       ? static_cast<double>(seam.phase_ticks) * config_.control_period / config_.transit_fade
                       : 1.0;
  return seam.phase == SeamState::Phase::kSpinUp ? smoothstep(p) : 1.0 - smoothstep(p);
}

// Arm i's desired direction d (the unconstrained t0_i) turns as d' = d x w; its alpha rate is
// a' = (d_z d'_x - d_x d'_z) / r^2 = (d_y (d_x w_x + d_z w_z) - w_y r^2) / r^2, r^2 = d_x^2 + d_z^2.
// The time at which a_s + a' tau (a_s: the desired alpha reached the short way from the
// reference) passes the end it heads for; within the horizon the arm needs the other end. Arms
// near lock (in the hybrid's blend), where alpha is ill-defined and walks freely, are skipped.
void Allocator::lookAhead(const Vector12& t0, const double* a_ref, const double* s, int excluded,
                          const Eigen::Vector3d& w, SeamReport& rep) const {
  const ServoParams& sv = model_.params.servo;
  const double horizon = seamLookahead();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d d = t0.segment<3>(3 * i);
    const double r2 = d.x() * d.x() + d.z() * d.z();
    if (i == excluded || s[i] > 0.0 || !(r2 > 1e-6 * d.squaredNorm()) || r2 <= 1e-18) continue;
    const double rate = (d.y() * (d.x() * w.x() + d.z() * w.z()) - w.y() * r2) / r2;
    if (std::abs(rate) < config_.lookahead_min_rate) continue;
    const double a_s = shortWay(a_ref[i], std::atan2(d.x(), d.z()));
    const double tc = rate > 0.0 ? (sv.alpha_max - a_s) / rate : (sv.alpha_min - a_s) / rate;
    if (tc >= horizon) continue;
    rep.need[i] = rate > 0.0 ? -1 : +1;  // past alpha_max the direction continues from alpha_min
    rep.cross_time[i] = tc;
  }
}

// Lead of the servo commands: a first-order servo (time constant T_s) lags a ramp by T_s a'.
// The commanded direction u = u(alpha, beta) turns as u' = u x w; a' as above, and for
// beta = atan2(-u_y, c), c = sin(a) u_x + cos(a) u_z (= cos beta): b' = -u_y' c + u_y c' (|u| = 1,
// c' = sin(a) u_x' + cos(a) u_z', the a' term vanishes on u). The leads are T_s a' and T_s b';
// near lock the alpha lead fades with the blend weight (1 - s_i); a' and b' are capped at rate_max.
void Allocator::servoLead(const Eigen::Vector3d& u, const Eigen::Vector3d& w, double blend, double alpha,
                          double& lead_a, double& lead_b) const {
  const ServoParams& sv = model_.params.servo;
  const double tau = sv.response == ServoResponse::kFirstOrder ? sv.time_constant : 2.0 * sv.damping / sv.natural_frequency;
  const Eigen::Vector3d du = u.cross(w);
  const double r2 = u.x() * u.x() + u.z() * u.z();
  lead_a = 0.0;
  if (r2 > 1e-6) {
    const double da = (u.z() * du.x() - u.x() * du.z()) / r2;
    lead_a = tau * std::min(std::max(da, -sv.rate_max), sv.rate_max) * (1.0 - blend);
  }
  const double sa = std::sin(alpha), ca = std::cos(alpha);
  const double c = sa * u.x() + ca * u.z(), dc = sa * du.x() + ca * du.z();
  const double db = -du.y() * c + u.y() * dc;
  lead_b = tau * std::min(std::max(db, -sv.rate_max), sv.rate_max);
}

Vector12 Allocator::saturate(const Vector6& w_d, const Vector12& t0, const Matrix12x6* H, const Matrix12x6* WMt,
                             const Eigen::LDLT<Eigen::Matrix<double, 6, 6>>* A_ldlt, AllocationResult& res) const {
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) worst = std::max(worst, t0.segment<3>(3 * i).norm());
  if (worst <= t_max_ * (1.0 + 1e-12)) return t0;
  res.saturated = true;
  if (config_.saturation == SaturationStrategy::kScaleWrench) {
    const double k = t_max_ / worst;
    res.force_scale = k;
    return k * t0;
  }
  // The same linear map as t0 (for the constrained solve: its active set, which scaling keeps).
  auto map = [&](const Vector6& w) -> Vector12 {
    if (H) return *H * w;
    if (WMt) return *WMt * A_ldlt->solve(w);
    return N_ * w;
  };
  Vector6 wf = w_d, wt = w_d;
  wf.tail<3>().setZero();
  wt.head<3>().setZero();
  const Vector12 a = map(wf), b = map(wt);
  double bmax = 0.0;
  for (int i = 0; i < 4; ++i) bmax = std::max(bmax, b.segment<3>(3 * i).norm());
  if (bmax > t_max_) {  // the torque alone is infeasible: drop the force, scale the torque
    res.force_scale = 0.0;
    return (t_max_ / bmax) * b;
  }
  double sc = 1.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d ai = a.segment<3>(3 * i), bi = b.segment<3>(3 * i);
    const double A2 = ai.squaredNorm(), AB = ai.dot(bi), C = bi.squaredNorm() - t_max_ * t_max_;
    if (A2 <= 0.0) continue;
    const double disc = std::max(0.0, AB * AB - A2 * C);
    sc = std::min(sc, (-AB + std::sqrt(disc)) / A2);
  }
  sc = std::max(0.0, std::min(1.0, sc));
  res.force_scale = sc;
  return sc * a + b;
}

// The command of an arm whose alpha is held at a_lim (its rate limit): t lies in the plane of
// a_lim (the constrained solve put it there), beta points it, T = max(0, t . u) (= |t| in the
// plane with a non-negative in-plane part).
void Allocator::heldArm(const Eigen::Vector3d& t, double a_lim, double& alpha, double& beta, double& omega,
                        Eigen::Vector3d& u) const {
  const ServoParams& sv = model_.params.servo;
  const RotorParams& ro = model_.params.rotor;
  alpha = a_lim;
  beta = std::atan2(-t.y(), std::sin(alpha) * t.x() + std::cos(alpha) * t.z());
  beta = std::min(std::max(beta, sv.beta_min), sv.beta_max);
  u = thrustDirection(alpha, beta);
  omega = std::sqrt(std::max(0.0, t.dot(u)) / (2.0 * ro.thrust_coefficient));
  omega = std::min(std::max(omega, ro.speed_min), ro.speed_max);
}

// The constraints of one pass: an arm held at a_lim by its rate limit gets its plane
// (cos a, 0, -sin a) . t = 0 and a non-negative in-plane part (sin a, 0, cos a) . t >= 0 (which
// implies its seam side, a_lim being in range); another arm held at an end its side.
int Allocator::armConstraints(const int* side, const bool* limited, const double* a_lim, int excluded,
                              ArmConstraint* con) const {
  int k = 0;
  for (int i = 0; i < 4; ++i) {
    if (i == excluded) continue;
    if (limited[i]) {
      const double sa = std::sin(a_lim[i]), ca = std::cos(a_lim[i]);
      con[k++] = {i, Eigen::Vector3d(ca, 0.0, -sa), true};
      con[k++] = {i, Eigen::Vector3d(sa, 0.0, ca), false};
    } else if (side[i] != 0) {
      con[k++] = {i, sideNormal(side[i]), false};
    }
  }
  return k;
}

struct Allocator::Arms {
  Eigen::Vector3d u[4];  // the IK's thrust directions (before the servo lead)
};

// Gimbal-lock blend weights s_i from the unconstrained solution t0 (allocation.hpp); true when any
// is positive.
bool Allocator::blendWeights(const Vector12& t0, double* s, AllocationResult& res) const {
  bool weighted = false;
  for (int i = 0; i < 4; ++i) {
    s[i] = 0.0;
    if (!config_.gimbal_lock_hybrid) continue;
    const Eigen::Vector3d ti = t0.segment<3>(3 * i);
    const double n = ti.norm();
    if (n < 1e-9) continue;
    const double b = std::asin(std::min(1.0, std::abs(ti.y()) / n));
    s[i] = smoothstep((b - config_.blend_start) / (config_.blend_full - config_.blend_start));
    weighted = weighted || s[i] > 0.0;
    res.lock_blend = std::max(res.lock_blend, s[i]);
    res.arm_blend[i] = s[i];
  }
  return weighted;
}

// One tick's inputs to solveArms and what its steps pass on to each other.
struct Allocator::Solve {
  // inputs
  Vector6 w;                                // the wrench the allocated arms are to give
  const double* a_ref = nullptr;            // the reference alphas and betas (previous command)
  const double* b_ref = nullptr;
  int excluded = -1, faded = -1;            // the arm out of the allocation, the arm fading
  double fade = 1.0;                        // the fading arm's share
  const Eigen::Vector3d* rate_B = nullptr;  // the trajectory's body rate (look-ahead, lead)
  bool guard = false;                       // the seam guard
  double step = INFINITY;                   // the alpha step limit, rad per tick
  const AlphaHolds* holds = nullptr;        // arms held at a stuck alpha
  // steps 1-3
  Vector12 t0 = Vector12::Zero();           // the (weighted) minimum-norm thrusts
  double s[4] = {0, 0, 0, 0};               // gimbal-lock blend weights
  bool weighted = false;
  Vector12 winv = Vector12::Ones();         // W^-1
  Matrix12x6 WMt = Matrix12x6::Zero();      // W^-1 M^T (weighted only)
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> A_ldlt{};
  int pick[4] = {0, 0, 0, 0};               // the IK's end preference (seamSides)
  bool side_violated = false;
  // steps 4-6: the arms held by the rate limit (or a stuck alpha)
  bool limited[4] = {false, false, false, false};
  double a_lim[4] = {0, 0, 0, 0}, a_cmd[4] = {0, 0, 0, 0};
  bool any_limited = false;
  bool lead = false;                        // servo lead on
};

// Steps 1-2: minimum-norm thrust vectors, then the gimbal-lock blend weights; weighted minimum
// norm t = W^-1 M^T (M W^-1 M^T)^-1 w, applied by solves with one LDLT factorisation. Each
// locked arm's x component is penalised: yaw then comes from differential thrust along y_B; a
// force along x_B, which has no alternative, is still allocated.
void Allocator::minimumNorm(Solve& q, AllocationResult& res) const {
  q.t0 = (config_.use_closed_form && closed_form_exact_) ? closedFormAllocation(lx_, ly_, q.w) : Vector12(N_ * q.w);
  q.weighted = blendWeights(q.t0, q.s, res) || q.faded >= 0;
  for (int i = 0; i < 4; ++i) q.winv[3 * i] = 1.0 / (1.0 + config_.lock_penalty * q.s[i]);
  if (q.faded >= 0) q.winv.segment<3>(3 * q.faded) *= q.fade;  // the fading arm's share: 0 at fade = 0
  if (q.weighted) {
    q.WMt = q.winv.asDiagonal() * M_.transpose();
    q.A_ldlt.compute(M_ * q.WMt);
    q.t0 = q.WMt * q.A_ldlt.solve(q.w);
  }
}

// Step 3, the seam: held arms stay on their side (redistribution), the arm in transit is out;
// the look-ahead reports the arms that will need the other end (a held arm never transits).
void Allocator::seamConstraints(Solve& q, AllocationResult& res) const {
  SeamReport& rep = res.seam;
  seamSides(q.t0, q.a_ref, q.excluded, res.side, q.pick, rep.at_end);
  for (int i = 0; i < 4; ++i) rep.side[i] = res.side[i];
  if (q.guard && q.rate_B) lookAhead(q.t0, q.a_ref, q.s, q.excluded, *q.rate_B, rep);
  for (int i = 0; q.holds && i < 4; ++i) {
    rep.held[i] = q.holds->held[i];
    if (q.holds->held[i]) rep.need[i] = 0;
  }
  for (int i = 0; i < 4; ++i) {
    q.side_violated = q.side_violated ||
                      (res.side[i] != 0 && sideNormal(res.side[i]).dot(q.t0.segment<3>(3 * i)) < 0.0);
  }
  for (int i = 0; q.holds && i < 4; ++i) {  // a stuck alpha is held from the first pass, at its angle
    if (!q.holds->held[i] || i == q.excluded) continue;
    q.limited[i] = q.any_limited = true;
    q.a_lim[i] = q.a_cmd[i] = q.holds->angle[i];
  }
}

// Steps 4-5 of one pass: the constrained solve (sides, held planes, the arm out) and saturation.
Vector12 Allocator::constrainedPass(Solve& q, AllocationResult& res) const {
  Vector12 tc = q.t0;
  Constrained con;
  const bool constrain = q.excluded >= 0 || q.side_violated || q.any_limited;
  if (constrain) {
    ArmConstraint cons[8];
    const int k = armConstraints(res.side, q.limited, q.a_lim, q.excluded, cons);
    solveConstrained(q.w, q.winv, cons, k, q.excluded, con);
    tc = con.t;
    res.seam_constrained = con.active;
  }
  res.saturated = false;
  res.force_scale = 1.0;
  return saturate(q.w, tc, constrain ? &con.H : nullptr, q.weighted ? &q.WMt : nullptr, &q.A_ldlt, res);
}

// Step 6 for arm i: the IK (or the held arm's command) and the servo lead. An arm whose alpha
// command would step more than q.step from its reference is held (its command a_ref +- step, its
// plane that of the angle the servo is expected at): true when it is newly held (another pass).
bool Allocator::armPass(Solve& q, int i, const Eigen::Vector3d& ti, AllocationResult& res, Arms& arms) const {
  const ServoParams& sv = model_.params.servo;
  double al = 0, be = 0, om = 0, la = 0, lb = 0;
  bool again = false;
  const bool led = q.lead && ti.squaredNorm() > 1e-18;
  if (q.limited[i]) {
    heldArm(ti, q.a_lim[i], al, be, om, arms.u[i]);
    if (led) servoLead(arms.u[i], *q.rate_B, 1.0, al, la, lb);
    al = q.a_cmd[i];
  } else {
    inverseKinematics(ti, q.a_ref[i], q.b_ref[i], q.s[i], al, be, om, &arms.u[i], q.pick[i]);
    if (led) servoLead(arms.u[i], *q.rate_B, q.s[i], al, la, lb);
    double cmd = al + la;
    // Near lock the IK's step limit rate_max dt / s_i holds for the led command too.
    if (q.s[i] > 0.0) {
      const double lim = sv.rate_max * config_.control_period / q.s[i];
      cmd = q.a_ref[i] + std::min(std::max(cmd - q.a_ref[i], -lim), lim);
    }
    if (std::abs(cmd - q.a_ref[i]) > q.step * (1.0 + 1e-12)) {
      q.limited[i] = q.any_limited = again = true;
      q.a_cmd[i] =
          std::min(std::max(q.a_ref[i] + (cmd > q.a_ref[i] ? q.step : -q.step), sv.alpha_min), sv.alpha_max);
      q.a_lim[i] = std::min(std::max(q.a_cmd[i] - la, sv.alpha_min), sv.alpha_max);
      cmd = q.a_cmd[i];
    }
    al = std::min(std::max(cmd, sv.alpha_min), sv.alpha_max);
  }
  res.cmd.alpha[i] = al;
  res.cmd.beta[i] = std::min(std::max(be + lb, sv.beta_min), sv.beta_max);
  res.cmd.omega[2 * i] = om;
  res.cmd.omega[2 * i + 1] = om;
  return again;
}

// Steps 1-6 of the allocation (allocation.hpp) for the arms other than `excluded`: the wrench w,
// the gimbal-lock weights, the seam's side constraints, the rate limit, saturation, the IK (and
// the servo lead). Steps 4-6 repeat while an arm's alpha command would step more than the
// servo's rate_max dt: that arm's command is a_ref +- step, its thrust is held in the plane of the
// angle the servo is expected at (the command less its lead) and the others carry the rest,
// exactly where the constraints leave rank 6 (docs/control.md, "Rate-limited allocation"). Each
// pass holds at least one more arm: at most 5.
void Allocator::solveArms(Solve& q, AllocationResult& res, Arms& arms) const {
  minimumNorm(q, res);
  seamConstraints(q, res);
  q.lead = config_.servo_lead && q.rate_B && !model_.ideal_actuators && q.rate_B->squaredNorm() > 0.0;
  Vector12 t;
  for (int pass = 0; pass < 5; ++pass) {
    t = constrainedPass(q, res);
    bool again = false;
    for (int i = 0; i < 4; ++i) {
      if (i != q.excluded) again = armPass(q, i, t.segment<3>(3 * i), res, arms) || again;
    }
    if (!again) break;
  }
  res.t_B = t;
}

AllocationResult Allocator::allocate(const Vector6& w_d, const StateVector& x, const ActuatorCommand* previous,
                                     const SeamState* seam, const Eigen::Vector3d* rate_B,
                                     const AlphaHolds* holds) const {
  AllocationResult res;
  double a_ref[4], b_ref[4];
  for (int i = 0; i < 4; ++i) {
    a_ref[i] = previous ? previous->alpha[i] : x[idx::kAlpha + i];
    b_ref[i] = previous ? previous->beta[i] : x[idx::kBeta + i];
  }
  const bool guard = config_.seam_guard && seam;
  // A transit whose arm is held (its alpha found stuck) is over: the machine abandons it next.
  const bool transit = guard && previous && seam->inTransit() && !(holds && holds->held[seam->transit_arm]);
  // The arm in transit: its share fades out while it spins down and in while it spins up (the
  // others take it over at their servos' pace), and it is out of the allocation in between.
  int excluded = -1, faded = -1;
  double fade = 1.0;
  if (transit) {
    const SeamState::Phase ph = seam->phase;
    if (ph == SeamState::Phase::kSpinDown || ph == SeamState::Phase::kSpinUp) {
      fade = transitFade(*seam);
      faded = seam->transit_arm;
    }
    if (fade <= 0.0 || (ph != SeamState::Phase::kSpinDown && ph != SeamState::Phase::kSpinUp)) {
      excluded = seam->transit_arm;
      faded = -1;
    }
  }
  res.transit_arm = transit ? seam->transit_arm : -1;
  res.seam.valid = guard;
  // The arm out of the allocation gives its measured thrust; the others carry the rest.
  const double ct = model_.params.rotor.thrust_coefficient;
  Eigen::Vector3d t_out = Eigen::Vector3d::Zero();
  Vector6 w = w_d;
  if (excluded >= 0) {
    const int j = excluded;
    const double w1 = x[idx::kOmega + 2 * j], w2 = x[idx::kOmega + 2 * j + 1];
    t_out = ct * (w1 * w1 + w2 * w2) * thrustDirection(x[idx::kAlpha + j], x[idx::kBeta + j]);
    w -= M_.block<6, 3>(0, 3 * j) * t_out;
  }
  // The alpha step limit: rate_max dt from the previous command (none at the first command).
  const double step = previous && config_.alpha_step_limit && !model_.ideal_actuators
                          ? model_.params.servo.rate_max * config_.control_period
                          : INFINITY;
  Arms arms;
  Solve q{w, a_ref, b_ref, excluded, faded, fade, rate_B, guard, step, holds};
  solveArms(q, res, arms);
  if (excluded >= 0) transitCommand(*previous, *seam, res);
  Vector12 t_ach;
  for (int i = 0; i < 4; ++i) {
    const double om = res.cmd.omega[2 * i];
    res.seam.thrust_cmd[i] = 2.0 * ct * om * om;
    t_ach.segment<3>(3 * i) = i == excluded ? t_out : Eigen::Vector3d(2.0 * ct * om * om * arms.u[i]);
  }
  res.wrench_achieved = M_ * t_ach;
  res.residual = (res.wrench_achieved - w_d).norm();
  return res;
}

}  // namespace morpheus
