#include "morpheus/control/allocation.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace morpheus {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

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

// The weighted minimum-norm map on a subspace: arm i's block of t is confined to the plane
// n . t_i = 0 for the constraints in `mask`, and the excluded arm to 0. With D = W^-1/2 and
// P the projection that removes c = D n from each constrained block, t = D P y and
//   t = Q M^T (M Q M^T)^-1 w,   Q = D P D
// (the pseudo-inverse of M Q M^T when the constraints leave it singular: least squares).
bool Allocator::subspaceMap(const Vector12& winv, const int* arm, const Eigen::Vector3d* n, int k, int mask,
                            int excluded, bool pseudo_inverse, Matrix12x6* H, const Vector6* w, Vector12* t) const {
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  Matrix12x6 G;
  Matrix6 A = Matrix6::Zero();
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
    if (i != excluded) {
      const Eigen::Vector3d d = winv.segment<3>(3 * i).cwiseSqrt();
      Q = winv.segment<3>(3 * i).asDiagonal();
      for (int c = 0; c < k; ++c) {
        if (arm[c] != i || !((mask >> c) & 1)) continue;
        const Eigen::Vector3d dc = d.cwiseProduct(d.cwiseProduct(n[c]));  // D (D n)
        Q -= dc * dc.transpose() / d.cwiseProduct(n[c]).squaredNorm();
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
    const auto piv = ldlt.vectorD().cwiseAbs();
    if (ldlt.info() != Eigen::Success || !(piv.minCoeff() > 1e-10 * piv.maxCoeff())) return false;
    if (t) *t = G * ldlt.solve(*w);
    if (H) *H = G * ldlt.solve(Matrix6::Identity());
    return true;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6> es(A);
  const auto& lam = es.eigenvalues();
  Eigen::Matrix<double, 6, 1> inv;
  for (int j = 0; j < 6; ++j) inv[j] = lam[j] > 1e-12 * lam.maxCoeff() ? 1.0 / lam[j] : 0.0;
  *H = G * (es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose());
  return true;
}

struct Allocator::Constrained {
  Vector12 t = Vector12::Zero();
  Matrix12x6 H = Matrix12x6::Zero();  // t = H w on the active set found (saturation scales through it)
  bool active = false;                // a side constraint is active
};

// min t' W t subject to M t = w and n_i . t_i >= 0 for the held arms (at most 4 half spaces):
// each active set's equality problem is solved and the cheapest primal-feasible one kept, which
// for this convex problem is the optimum. None feasible: every constraint active, least squares.
bool Allocator::solveConstrained(const Vector6& w, const Vector12& winv, const int* side, int excluded,
                                 Constrained& out) const {
  int arm[4];
  Eigen::Vector3d n[4];
  int k = 0;
  for (int i = 0; i < 4; ++i) {
    if (side[i] == 0 || i == excluded) continue;
    arm[k] = i;
    n[k++] = sideNormal(side[i]);
  }
  const double tol_w = 1e-9 * (1.0 + w.norm());
  double best = INFINITY;
  int best_mask = -1, n_feasible = 0;
  int feasible_masks[16];
  for (int mask = 0; mask < (1 << k); ++mask) {
    // A superset of a feasible active set is never cheaper (a more constrained equality problem).
    bool superset = false;
    for (int f = 0; f < n_feasible; ++f) superset = superset || (mask & feasible_masks[f]) == feasible_masks[f];
    Vector12 t;
    if (superset || !subspaceMap(winv, arm, n, k, mask, excluded, false, nullptr, &w, &t)) continue;
    if (!t.allFinite() || (M_ * t - w).norm() > tol_w) continue;
    bool feasible = true;
    for (int c = 0; c < k; ++c) {
      const Eigen::Vector3d ti = t.segment<3>(3 * arm[c]);
      const double nt = n[c].dot(ti);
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
    subspaceMap(winv, arm, n, k, best_mask, excluded, false, &out.H, nullptr, nullptr);
    return true;
  }
  subspaceMap(winv, arm, n, k, (1 << k) - 1, excluded, true, &out.H, nullptr, nullptr);
  out.t = out.H * w;
  out.active = k > 0;
  return false;
}
void Allocator::updateTransit(const StateVector& x, const ActuatorCommand* previous, SeamState& seam) const {
  const int j = seam.transit_arm;
  if (j < 0) return;
  if (!previous) {  // no command to continue from
    seam.transit_arm = -1;
    return;
  }
  const ServoParams& sv = model_.params.servo;
  const double target = seam.target > 0 ? sv.alpha_max : sv.alpha_min;
  if (seam.phase == SeamState::kSpinDown) {
    const double w1 = x[idx::kOmega + 2 * j], w2 = x[idx::kOmega + 2 * j + 1];
    const double thrust = model_.params.rotor.thrust_coefficient * (w1 * w1 + w2 * w2);
    if (thrust <= config_.transit_thrust_fraction * t_max_) seam.phase = SeamState::kRamp;
  } else if (seam.phase == SeamState::kRamp) {
    if (previous->alpha[j] == target) seam.phase = SeamState::kSettle;
  } else if (std::abs(x[idx::kAlpha + j] - target) <= kTransitSettle) {
    seam.transit_arm = -1;  // there: the arm rejoins the allocation this tick, held on its new side
    ++seam.transits;
  }
}

void Allocator::transitCommand(const ActuatorCommand& previous, const SeamState& seam, AllocationResult& res) const {
  const int j = seam.transit_arm;
  const ServoParams& sv = model_.params.servo;
  const double target = seam.target > 0 ? sv.alpha_max : sv.alpha_min;
  double a = previous.alpha[j];
  if (seam.phase != SeamState::kSpinDown) {
    const double step = sv.rate_max * config_.control_period;  // the servo's own pace
    a += std::min(std::max(target - a, -step), step);
  }
  res.cmd.alpha[j] = a;
  res.cmd.beta[j] = previous.beta[j];
  res.cmd.omega[2 * j] = res.cmd.omega[2 * j + 1] = model_.params.rotor.speed_min;
}

void Allocator::startTransit(const int* side, const bool* at_end, SeamState& seam) {
  int n_up = 0, n_lo = 0;
  for (int i = 0; i < 4; ++i) {
    if (!at_end[i]) return;  // an arm away from the ends still gives both signs
    n_up += side[i] > 0;
    n_lo += side[i] < 0;
  }
  const int crowded = n_up >= 3 ? +1 : n_lo >= 3 ? -1 : 0;
  if (crowded == 0) return;
  for (int i = 0; i < 4; ++i) {
    if (side[i] == crowded && preferredEnd(i) != crowded) {
      seam.transit_arm = i;
      seam.phase = SeamState::kSpinDown;
      seam.target = -crowded;
      return;
    }
  }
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

AllocationResult Allocator::allocate(const Vector6& w_d, const StateVector& x, const ActuatorCommand* previous,
                                     SeamState* seam) const {
  AllocationResult res;
  double a_ref[4], b_ref[4];
  for (int i = 0; i < 4; ++i) {
    a_ref[i] = previous ? previous->alpha[i] : x[idx::kAlpha + i];
    b_ref[i] = previous ? previous->beta[i] : x[idx::kBeta + i];
  }
  if (seam && config_.seam_guard) updateTransit(x, previous, *seam);
  const int excluded = seam && config_.seam_guard ? seam->transit_arm : -1;
  res.transit_arm = excluded;
  // 1. Minimum-norm thrust vectors.
  Vector12 t0 = (config_.use_closed_form && closed_form_exact_) ? closedFormAllocation(lx_, ly_, w_d) : Vector12(N_ * w_d);
  // 2. Gimbal-lock blend weights from the unconstrained solution.
  double s[4] = {0, 0, 0, 0};
  bool weighted = false;
  if (config_.gimbal_lock_hybrid) {
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d ti = t0.segment<3>(3 * i);
      const double n = ti.norm();
      if (n < 1e-9) continue;
      const double b = std::asin(std::min(1.0, std::abs(ti.y()) / n));
      s[i] = smoothstep((b - config_.blend_start) / (config_.blend_full - config_.blend_start));
      weighted = weighted || s[i] > 0.0;
      res.lock_blend = std::max(res.lock_blend, s[i]);
      res.arm_blend[i] = s[i];
    }
  }
  // Weighted minimum norm: t = W^-1 M^T (M W^-1 M^T)^-1 w, applied by solves with one LDLT
  // factorisation rather than by forming the 12 x 6 matrix. Each locked arm's x component is
  // penalised: yaw then comes from differential thrust along y_B; a force along x_B, which has
  // no alternative, is still allocated.
  Vector12 winv = Vector12::Ones();
  for (int i = 0; i < 4; ++i) winv[3 * i] = 1.0 / (1.0 + config_.lock_penalty * s[i]);
  Matrix12x6 WMt;
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> A_ldlt;
  if (weighted) {
    WMt = winv.asDiagonal() * M_.transpose();
    A_ldlt.compute(M_ * WMt);
    t0 = WMt * A_ldlt.solve(w_d);
  }
  // 3. The seam: held arms stay on their side (redistribution), the arm in transit is out.
  int pick[4];
  bool at_end[4];
  seamSides(t0, a_ref, excluded, res.side, pick, at_end);
  bool constrain = excluded >= 0;
  for (int i = 0; i < 4; ++i) {
    constrain = constrain || (res.side[i] != 0 && sideNormal(res.side[i]).dot(t0.segment<3>(3 * i)) < 0.0);
  }
  Constrained con;
  if (constrain) {
    solveConstrained(w_d, winv, res.side, excluded, con);
    t0 = con.t;
    res.seam_constrained = con.active;
  }
  // 4. Saturation.
  const Vector12 t = saturate(w_d, t0, constrain ? &con.H : nullptr, weighted ? &WMt : nullptr, &A_ldlt, res);
  res.t_B = t;
  // 5. Per-arm IK and the wrench the commands actually produce.
  const double ct = model_.params.rotor.thrust_coefficient;
  Eigen::Vector3d u[4];
  for (int i = 0; i < 4; ++i) {
    if (i == excluded) continue;  // in transit: transitCommand sets its command below
    double al = 0, be = 0, om = 0;
    inverseKinematics(t.segment<3>(3 * i), a_ref[i], b_ref[i], s[i], al, be, om, &u[i], pick[i]);
    res.cmd.alpha[i] = al;
    res.cmd.beta[i] = be;
    res.cmd.omega[2 * i] = om;
    res.cmd.omega[2 * i + 1] = om;
  }
  if (excluded >= 0) {
    transitCommand(*previous, *seam, res);
    u[excluded] = thrustDirection(res.cmd.alpha[excluded], res.cmd.beta[excluded]);
  }
  Vector12 t_ach;
  for (int i = 0; i < 4; ++i) {
    const double om = res.cmd.omega[2 * i];
    t_ach.segment<3>(3 * i) = 2.0 * ct * om * om * u[i];
  }
  res.wrench_achieved = M_ * t_ach;
  res.residual = (res.wrench_achieved - w_d).norm();
  // 6. A transit starts at the next tick when the held arms crowd one end.
  if (seam && config_.seam_guard && seam->transit_arm < 0 && previous) startTransit(res.side, at_end, *seam);
  return res;
}

}  // namespace morpheus
