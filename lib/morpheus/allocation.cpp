#include "morpheus/allocation.hpp"

#include <Eigen/Cholesky>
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

bool inRange(double v, double lo, double hi) { return v >= lo - kAngleTol && v <= hi + kAngleTol; }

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
                                  double& beta, double& omega, Eigen::Vector3d* u_B) const {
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
  double best = INFINITY;
  double a_best = std::min(std::max(a_star, sv.alpha_min), sv.alpha_max);
  double b_best = std::min(std::max(b_star, sv.beta_min), sv.beta_max);
  for (int k = -2; k <= 2; ++k) {
    const double cands[3][2] = {{a_star + 2 * k * M_PI, b_star},
                                {a_star + M_PI + 2 * k * M_PI, M_PI - b_star},
                                {a_star + M_PI + 2 * k * M_PI, -M_PI - b_star}};
    for (const auto& c : cands) {
      if (!inRange(c[0], sv.alpha_min, sv.alpha_max) || !inRange(c[1], sv.beta_min, sv.beta_max)) continue;
      const double d = (c[0] - a0) * (c[0] - a0) + (c[1] - b0) * (c[1] - b0);
      if (d < best) {
        best = d;
        a_best = c[0];
        b_best = c[1];
      }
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

AllocationResult Allocator::allocate(const Vector6& w_d, const StateVector& x, const ActuatorCommand* previous) const {
  AllocationResult res;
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
    }
  }
  // Weighted minimum norm: t = W^-1 M^T (M W^-1 M^T)^-1 w, applied by solves with one LDLT
  // factorisation rather than by forming the 12 x 6 matrix.
  Matrix12x6 WMt;
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> A_ldlt;
  if (weighted) {
    // Penalise each locked arm's x component: yaw then comes from differential thrust along
    // y_B; a force along x_B, which has no alternative, is still allocated.
    Vector12 winv = Vector12::Ones();
    for (int i = 0; i < 4; ++i) winv[3 * i] = 1.0 / (1.0 + config_.lock_penalty * s[i]);
    WMt = winv.asDiagonal() * M_.transpose();
    A_ldlt.compute(M_ * WMt);
    t0 = WMt * A_ldlt.solve(w_d);
  }
  // 3. Saturation.
  Vector12 t = t0;
  double worst = 0.0;
  for (int i = 0; i < 4; ++i) worst = std::max(worst, t.segment<3>(3 * i).norm());
  if (worst > t_max_ * (1.0 + 1e-12)) {
    res.saturated = true;
    Vector6 wf = w_d, wt = w_d;
    wf.tail<3>().setZero();
    wt.head<3>().setZero();
    const Vector12 a = weighted ? Vector12(WMt * A_ldlt.solve(wf)) : Vector12(N_ * wf);
    const Vector12 b = weighted ? Vector12(WMt * A_ldlt.solve(wt)) : Vector12(N_ * wt);
    if (config_.saturation == SaturationStrategy::kScaleWrench) {
      const double k = t_max_ / worst;
      t = k * t0;
      res.force_scale = k;
    } else {
      double bmax = 0.0;
      for (int i = 0; i < 4; ++i) bmax = std::max(bmax, b.segment<3>(3 * i).norm());
      if (bmax > t_max_) {  // the torque alone is infeasible: drop the force, scale the torque
        t = (t_max_ / bmax) * b;
        res.force_scale = 0.0;
      } else {
        double sc = 1.0;
        for (int i = 0; i < 4; ++i) {
          const Eigen::Vector3d ai = a.segment<3>(3 * i), bi = b.segment<3>(3 * i);
          const double A2 = ai.squaredNorm(), AB = ai.dot(bi), C = bi.squaredNorm() - t_max_ * t_max_;
          if (A2 <= 0.0) continue;
          const double disc = std::max(0.0, AB * AB - A2 * C);
          sc = std::min(sc, (-AB + std::sqrt(disc)) / A2);
        }
        sc = std::max(0.0, std::min(1.0, sc));
        t = sc * a + b;
        res.force_scale = sc;
      }
    }
  }
  res.t_B = t;
  // 4. Per-arm IK and the wrench the commands actually produce.
  const double ct = model_.params.rotor.thrust_coefficient;
  Vector12 t_ach;
  for (int i = 0; i < 4; ++i) {
    double al = 0, be = 0, om = 0;
    const double a_ref = previous ? previous->alpha[i] : x[idx::kAlpha + i];
    const double b_ref = previous ? previous->beta[i] : x[idx::kBeta + i];
    Eigen::Vector3d u;
    inverseKinematics(t.segment<3>(3 * i), a_ref, b_ref, s[i], al, be, om, &u);
    res.cmd.alpha[i] = al;
    res.cmd.beta[i] = be;
    res.cmd.omega[2 * i] = om;
    res.cmd.omega[2 * i + 1] = om;
    t_ach.segment<3>(3 * i) = 2.0 * ct * om * om * u;
  }
  res.wrench_achieved = M_ * t_ach;
  res.residual = (res.wrench_achieved - w_d).norm();
  return res;
}

}  // namespace morpheus
