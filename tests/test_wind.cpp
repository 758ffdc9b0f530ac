// Wind (docs/wind.md): the Dryden generator's spectra and variances against the handbook's PSDs,
// the body drag, the closed-loop hover bound in a mean wind with turbulence, and byte-for-byte
// reproducibility by seed.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "cli_util.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/model/wind.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/scenario/wind_yaml.hpp"
#include "morpheus/sim/simulation.hpp"
namespace test_wind {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;

namespace {

using cd = std::complex<double>;

// In-place iterative radix-2 FFT (n a power of two).
void fft(std::vector<cd>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const cd wl = std::polar(1.0, -2.0 * M_PI / static_cast<double>(len));
    for (std::size_t i = 0; i < n; i += len) {
      cd w = 1.0;
      for (std::size_t k = 0; k < len / 2; ++k) {
        const cd u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        w *= wl;
      }
    }
  }
}

// Autocorrelation of the sampled Dryden component at lag k (samples dt apart at airspeed V).
double drydenCorrelation(int component, double sigma, double L, double V, double dt, long k) {
  const double x = V * dt * static_cast<double>(std::labs(k)) / L;
  return component == 0 ? sigma * sigma * std::exp(-x) : sigma * sigma * std::exp(-x) * (1.0 - 0.5 * x);
}

// The sampled process's one-sided PSD in omega (rad/s): (dt / pi) sum_k R_k e^{-i w k dt}, in
// closed form (docs/wind.md): u: (1 - a^2) / (1 - 2 a cos th + a^2); v, w: that minus
// c 2 Re[z / (1 - z)^2], z = a e^{i th}, c = V dt / (2 L).
double sampledPsd(int component, double sigma, double L, double V, double dt, double omega) {
  const double a = std::exp(-V * dt / L), th = omega * dt;
  double s = (1.0 - a * a) / (1.0 - 2.0 * a * std::cos(th) + a * a);
  if (component != 0) {
    const cd z = std::polar(a, th);
    s -= V * dt / (2.0 * L) * 2.0 * std::real(z / ((1.0 - z) * (1.0 - z)));
  }
  return dt / M_PI * sigma * sigma * s;
}

struct Record {
  std::vector<double> x[3];
};

// The generator's turbulence (T frame) over n ticks of dt at rest in a mean wind of V along x.
Record generate(const WindConfig& cfg, std::uint64_t seed, double dt, long n) {
  WindField field(cfg, seed);
  Record r;
  for (auto& c : r.x) c.reserve(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k) {
    field.step(k, static_cast<double>(k) * dt, dt, Eigen::Vector3d::Zero());
    for (int c = 0; c < 3; ++c) r.x[c].push_back(field.turbulence_T()[c]);
  }
  return r;
}

WindConfig moderateAt(double h, double V) {
  WindConfig w;
  w.enabled = true;
  w.mean_W = Eigen::Vector3d(V, 0.0, 0.0);
  w.turbulence.enabled = true;
  w.turbulence.intensity = "moderate";
  w.turbulence.w20 = intensityW20("moderate");
  w.turbulence.altitude = h;
  w.turbulence.sigma = drydenSigmas(h, w.turbulence.w20);
  w.turbulence.scale_length = drydenScaleLengths(h);
  return w;
}

TEST(Wind, HandbookIntensitiesAndScaleLengths) {
  // MIL-F-8785C at h = 10 ft, w20 = 30 kt: sigma_w = 3 kt, sigma_u = sigma_w / 0.18523^0.4,
  // L_u = 10 ft / 0.18523^1.2, L_w = 10 ft (the numbers by hand in docs/wind.md).
  const double h = 3.048, w20 = intensityW20("moderate");
  EXPECT_NEAR(w20, 30.0 * 1852.0 / 3600.0, 1e-12);
  const Eigen::Vector3d s = drydenSigmas(h, w20), L = drydenScaleLengths(h);
  EXPECT_NEAR(s[2], 0.1 * w20, 1e-12);
  EXPECT_NEAR(s[0], s[2] / std::pow(0.18523, 0.4), 1e-9);
  EXPECT_NEAR(s[1], s[0], 0.0);
  EXPECT_NEAR(L[0], h / std::pow(0.18523, 1.2), 1e-9);
  EXPECT_NEAR(L[2], h, 0.0);
  // Each PSD integrates to sigma^2 over [0, inf) (substitution Omega = tan(t) / L, midpoint rule).
  for (int c = 0; c < 3; ++c) {
    double sum = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double t = (i + 0.5) * (M_PI / 2) / n, Om = std::tan(t) / L[c];
      sum += drydenSpatialPsd(c, s[c], L[c], Om) * (1.0 / (L[c] * std::cos(t) * std::cos(t))) * (M_PI / 2) / n;
    }
    EXPECT_NEAR(sum / (s[c] * s[c]), 1.0, 1e-6) << "component " << c;
  }
}

TEST(Wind, GaussianDrawsAreStandardNormal) {
  // Mean, variance and fourth moment of 1e6 draws: standard errors 1e-3, 1.4e-3, 9.8e-3 (8 / n
  // for the variance of x^4 estimates: Var(x^4) = 96); 5 standard errors.
  const int n = 1000000;
  double m1 = 0, m2 = 0, m4 = 0;
  for (int i = 0; i < n; ++i) {
    const double g = gaussianDraw(7, 1, static_cast<std::uint64_t>(i));
    m1 += g;
    m2 += g * g;
    m4 += g * g * g * g;
  }
  EXPECT_NEAR(m1 / n, 0.0, 5e-3);
  EXPECT_NEAR(m2 / n, 1.0, 5 * std::sqrt(2.0 / n));
  EXPECT_NEAR(m4 / n, 3.0, 5 * std::sqrt(96.0 / n));
  EXPECT_NE(gaussianDraw(1, 1, 0), gaussianDraw(2, 1, 0));
}

TEST(Wind, SampledPsdIsTheAliasedDrydenPsd) {
  // Two forms of the sampled process's spectrum: the closed form above and the continuous
  // Dryden PSD (Phi_t(w) = Phi(w / V) / V) summed over its aliases w + 2 pi j / dt.
  const WindConfig cfg = moderateAt(5.0, 5.0);
  const double V = 5.0, dt = 0.05;
  for (int c = 0; c < 3; ++c) {
    const double s = cfg.turbulence.sigma[c], L = cfg.turbulence.scale_length[c];
    for (double f : {0.001, 0.01, 0.1, 1.0, 5.0, 9.9}) {
      const double w = 2 * M_PI * f;
      double aliased = 0.0;
      for (int j = -200000; j <= 200000; ++j) {
        const double wj = std::abs(w + 2 * M_PI * j / dt);
        aliased += drydenSpatialPsd(c, s, L, wj / V) / V;
      }
      EXPECT_NEAR(sampledPsd(c, s, L, V, dt, w) / aliased, 1.0, 2e-4) << "component " << c << " f " << f;
    }
  }
}

// Welch estimate vs the model: Hann segments of n_seg with 50 % overlap; the expected estimate
// is the exact sampled PSD seen through the window (E[P_j] = (dt / (pi sum w^2)) sum_k R_k r_w(k)
// e^{-i w_j k dt}, r_w the window's autocorrelation), so no leakage bias is left to argue. Each
// bin of the average of K segments is ~ chi^2_nu / nu with nu = 2 K / (1 + 2 rho^2) (Welch 1967;
// rho = 0.1667 the Hann window's correlation at half overlap): per bin |P / E P - 1| <= 6
// sqrt(2 / nu), and the mean ratio over each octave band within 5 of its standard error (adjacent
// Hann bins correlated: at most n / 2 independent bins per band).
TEST(Wind, WelchSpectraMatchTheDrydenPsds) {
  const double V = 5.0, dt = 0.05;
  const WindConfig cfg = moderateAt(5.0, V);
  const int n_seg = 4096, K = 128;
  const long n = static_cast<long>(n_seg / 2) * (K + 1);
  const Record rec = generate(cfg, 20261216, dt, n);
  std::vector<double> w(n_seg);
  double sw2 = 0.0;
  for (int i = 0; i < n_seg; ++i) {
    w[i] = 0.5 * (1.0 - std::cos(2 * M_PI * i / n_seg));
    sw2 += w[i] * w[i];
  }
  std::vector<double> rw(n_seg, 0.0);
  for (int k = 0; k < n_seg; ++k) {
    for (int i = 0; i + k < n_seg; ++i) rw[k] += w[i] * w[i + k];
  }
  const double rho = 0.1667;
  const double nu = 2.0 * K / (1.0 + 2.0 * rho * rho);
  const double sd = std::sqrt(2.0 / nu);
  // chi^2_nu / nu quantiles at 6 standard normal deviates (Wilson-Hilferty).
  const double wh = 2.0 / (9.0 * nu);
  const double r_lo = std::pow(1.0 - wh - 6.0 * std::sqrt(wh), 3), r_hi = std::pow(1.0 - wh + 6.0 * std::sqrt(wh), 3);
  for (int c = 0; c < 3; ++c) {
    const double s = cfg.turbulence.sigma[c], L = cfg.turbulence.scale_length[c];
    std::vector<double> R(n_seg);
    for (int k = 0; k < n_seg; ++k) R[k] = drydenCorrelation(c, s, L, V, dt, k);
    std::vector<double> P(n_seg / 2 + 1, 0.0);
    for (int seg = 0; seg < K; ++seg) {
      std::vector<cd> a(n_seg);
      for (int i = 0; i < n_seg; ++i) a[i] = w[i] * rec.x[c][static_cast<std::size_t>(seg) * (n_seg / 2) + static_cast<std::size_t>(i)];
      fft(a);
      for (int j = 0; j <= n_seg / 2; ++j) P[j] += dt / (M_PI * sw2) * std::norm(a[j]) / K;
    }
    double worst = 0.0;
    for (int lo = 2; lo < n_seg / 2; lo *= 2) {
      const int hi = std::min(2 * lo, n_seg / 2);
      double ratio_sum = 0.0;
      for (int j = lo; j < hi; ++j) {
        const double om = 2 * M_PI * j / (n_seg * dt);
        double expected = rw[0] * R[0];
        for (int k = 1; k < n_seg; ++k) expected += 2.0 * rw[k] * R[k] * std::cos(om * k * dt);
        expected *= dt / (M_PI * sw2);
        const double r = P[j] / expected;
        worst = std::max(worst, std::abs(r - 1.0));
        ASSERT_TRUE(r >= r_lo && r <= r_hi) << "component " << c << " bin " << j << " ratio " << r;
        ratio_sum += r;
        // The window-smoothed expectation is the analytic PSD where the PSD is smooth on the
        // scale of a bin (past the first octaves): within 3 %.
        if (j >= 64) {
          EXPECT_NEAR(expected / sampledPsd(c, s, L, V, dt, om), 1.0, 0.03) << c << " " << j;
        }
      }
      const double m = hi - lo;
      EXPECT_NEAR(ratio_sum / m, 1.0, 5.0 * sd / std::sqrt(m / 2.0)) << "component " << c << " band " << lo;
    }
    // The variance against sigma^2: Var(s^2) = (2 / T) int R^2 d tau: 2 L / (V T) sigma^4 for u,
    // 5 L / (4 V T) sigma^4 for v and w (docs/wind.md); 5 standard errors.
    double m1 = 0, m2 = 0;
    for (double x : rec.x[c]) {
      m1 += x;
      m2 += x * x;
    }
    const double T = static_cast<double>(n) * dt;
    const double var = m2 / static_cast<double>(n) - (m1 / static_cast<double>(n)) * (m1 / static_cast<double>(n));
    const double rel_sd = std::sqrt((c == 0 ? 2.0 : 1.25) * L / (V * T));
    EXPECT_NEAR(var / (s * s), 1.0, 5.0 * rel_sd) << "component " << c;
    std::printf("component %d: sigma %.4f m/s, L %.3f m, variance / sigma^2 = %.4f (5 sd = %.4f), worst bin |P/EP - 1| = %.3f (bounds %.3f, %.3f)\n",
                c, s, L, var / (s * s), 5.0 * rel_sd, worst, r_lo, r_hi);
  }
}

TEST(Wind, SameSeedSameFieldOtherSeedOther) {
  const WindConfig cfg = moderateAt(5.0, 5.0);
  const Record a = generate(cfg, 3, 0.001, 2000), b = generate(cfg, 3, 0.001, 2000), c = generate(cfg, 4, 0.001, 2000);
  EXPECT_EQ(a.x[0], b.x[0]);
  EXPECT_EQ(a.x[2], b.x[2]);
  EXPECT_NE(a.x[0], c.x[0]);
}

TEST(Wind, OneCosineGust) {
  WindConfig cfg;
  cfg.enabled = true;
  cfg.mean_W = Eigen::Vector3d(1.0, 0.0, 0.0);
  Gust g;
  g.t0 = 2.0;
  g.duration = 4.0;
  g.amplitude_W = Eigen::Vector3d(0.0, 3.0, 0.0);
  cfg.gusts.push_back(g);
  WindField f(cfg, 1);
  EXPECT_EQ(f.step(0, 1.99, 0.01, Eigen::Vector3d::Zero()), Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_NEAR(f.step(1, 4.0, 0.01, Eigen::Vector3d::Zero()).y(), 3.0, 1e-12);  // the peak at t0 + D / 2
  EXPECT_NEAR(f.step(2, 3.0, 0.01, Eigen::Vector3d::Zero()).y(), 1.5, 1e-12);  // half way up
  EXPECT_NEAR(f.step(3, 6.0, 0.01, Eigen::Vector3d::Zero()).y(), 0.0, 1e-12);
}

TEST(Wind, BodyDragForceAndMoment) {
  VehicleParams p;
  p.drag.linear_B = Eigen::Vector3d(0.1, 0.2, 0.3);
  p.drag.quadratic_B = Eigen::Vector3d(0.03, 0.04, 0.05);
  p.drag.p_BCp = Eigen::Vector3d(0.0, 0.0, 0.05);
  Model m(p, true);
  const Eigen::Vector3d wind(5.0, -1.0, 0.5);
  m.wind_W = &wind;
  StateVector x = StateVector::Zero();
  // Yawed by 90 degrees: x_B = y_W, y_B = -x_W.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  x[idx::kQ] = q.w();
  x[idx::kQ + 3] = q.z();
  x.segment<3>(idx::kV) = Eigen::Vector3d(1.0, 2.0, 0.0);
  StateVector xdot;
  BodyWrench wr;
  rhs(m, ActuatorCommand{}, x.data(), xdot.data(), &wr);
  // v_rel_W = (-4, 3, -0.5); in B: (3, 4, -0.5).
  const Eigen::Vector3d v(3.0, 4.0, -0.5);
  const Eigen::Vector3d f(-(0.1 + 0.03 * 3.0) * 3.0, -(0.2 + 0.04 * 4.0) * 4.0, -(0.3 + 0.05 * 0.5) * -0.5);
  EXPECT_LT((wr.f_aero_B - f).norm(), 1e-12);
  EXPECT_LT((wr.tau_aero_B - p.drag.p_BCp.cross(f)).norm(), 1e-12);
  // Gravity plus the drag alone (no thrust): v_W' = g + R f / m.
  const Eigen::Vector3d a = m.g_W + q * f / m.mass;
  EXPECT_LT((Eigen::Vector3d(xdot.segment<3>(idx::kV)) - a).norm(), 1e-12);
  (void)v;
}


// E[X |X|] and E[X^4] for X ~ N(mu, sigma^2).
double meanXAbsX(double mu, double sigma) {
  const double a = mu / sigma;
  const double phi = std::exp(-0.5 * a * a) / std::sqrt(2 * M_PI);
  return (mu * mu + sigma * sigma) * std::erf(a / std::sqrt(2.0)) + 2.0 * mu * sigma * phi;
}
double fourthMoment(double mu, double sigma) {
  return std::pow(mu, 4) + 6 * mu * mu * sigma * sigma + 3 * std::pow(sigma, 4);
}

// The closed-loop position error under the drag of the wind (docs/wind.md, "Hover in wind"):
// with the force tracked (f = f_d) the error obeys m e'' + kv e' + kp e = f_aero (the controller
// has no integral action and no wind feed-forward), so
//   mean offset    E[e_i] = E[f_i] / kp_i,
//   fluctuation    sd(e_i) <= ||G_i||_inf sd(f_i),  G_i(s) = 1 / (m s^2 + kv_i s + kp_i)
//                  (E e^2 = int |G|^2 Phi_f <= ||G||^2 int Phi_f; the vehicle's own velocity
//                  through the air only adds damping and is left out: an upper bound),
// with f_i the drag of the wind on a vehicle at rest: along the wind f_x = c_x X |X|,
// X = W + u ~ N(W, sigma_u^2); across it f_y = c_y v |v|, f_z = c_z w |w| (mean 0, sd sqrt(3) c sigma^2).
struct HoverBound {
  Eigen::Vector3d mean_e, sd_e;  // m
  double hinf;                   // ||G||_inf kp (>= 1)
};
HoverBound hoverBound(const Scenario& s) {
  const double m = s.vehicle.mass, kp = s.gains.kp.x(), kv = s.gains.kv.x();
  const double zeta = kv / (2.0 * std::sqrt(kp * m));
  HoverBound b;
  b.hinf = zeta < std::sqrt(0.5) ? 1.0 / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta)) : 1.0;
  const Eigen::Vector3d& c = s.vehicle.drag.quadratic_B;
  const Eigen::Vector3d& sg = s.wind.turbulence.sigma;
  const double W = s.wind.mean_W.norm();
  const double fx_mean = c.x() * meanXAbsX(W, sg[0]);
  const double fx_sd = c.x() * std::sqrt(fourthMoment(W, sg[0]) - std::pow(meanXAbsX(W, sg[0]), 2));
  b.mean_e = Eigen::Vector3d(fx_mean / kp, 0.0, 0.0);
  b.sd_e = b.hinf / kp * Eigen::Vector3d(fx_sd, std::sqrt(3.0) * c.y() * sg[1] * sg[1], std::sqrt(3.0) * c.z() * sg[2] * sg[2]);
  return b;
}

// Hover in a 5 m/s mean wind with moderate turbulence (scenarios/gusty_hover.yaml without its
// gust) at 250 Hz, four seeds of 300 s after a 5 s settling time (the error's decay rate kv / 2m = 1.3 /s).
// The sample mean and standard deviation are estimates over a record of T = 1180 s of a process
// with correlation time tau = L / V (7.3 s along the wind, 1 s vertically): the mean's standard
// error sd sqrt(2 tau / T), the sample variance's relative one sqrt(2 tau / T); asserted within 4
// of them.
TEST(Wind, HoverInWindHoldsPositionWithinTheDerivedBound) {
  Scenario s = loadScenario(std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/gusty_hover.yaml");
  s.wind.gusts.clear();
  s.duration = 300.0;
  s.output.csv = false;
  // 250 Hz control (4 ms): the closed loop (2 rad/s) and the turbulence (below 1 rad/s) are far
  // slower than either rate, and the test runs four times faster than at the scenario's 1 kHz.
  s.control_rate = 250.0;
  s.allocator.control_period = 1.0 / s.control_rate;
  const HoverBound b = hoverBound(s);
  const double settle = 5.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  double max_ep = 0.0;
  long n = 0;
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    s.seed = seed;
    Simulation sim(s);
    for (long k = 0; k < s.numTicks(); ++k) {
      ASSERT_TRUE(sim.prepareTick()) << sim.failure();
      if (sim.time() >= settle) {
        const Eigen::Vector3d e = sim.errors().e_p;
        sum += e;
        sum2 += e.cwiseProduct(e);
        max_ep = std::max(max_ep, e.norm());
        ++n;
      }
      ASSERT_TRUE(sim.integrateTick()) << sim.failure();
    }
  }
  const Eigen::Vector3d mean = sum / double(n);
  const Eigen::Vector3d sd = (sum2 / double(n) - mean.cwiseProduct(mean)).cwiseSqrt();
  const double T = 4 * (s.duration - settle);
  const Eigen::Vector3d& L = s.wind.turbulence.scale_length;
  const double V = s.wind.mean_W.norm();
  const double rms_bound = std::sqrt(b.mean_e.squaredNorm() + b.sd_e.squaredNorm());
  const double rms = std::sqrt((sum2 / double(n)).sum());
  std::printf("hover in wind: ||G||_inf kp = %.4f; mean e = [%.4f %.4f %.4f] m (predicted [%.4f 0 0]); "
              "sd e = [%.4f %.4f %.4f] m (bound [%.4f %.4f %.4f]); rms |e| = %.4f m (bound %.4f); max |e| = %.4f m\n",
              b.hinf, mean.x(), mean.y(), mean.z(), b.mean_e.x(), sd.x(), sd.y(), sd.z(), b.sd_e.x(), b.sd_e.y(),
              b.sd_e.z(), rms, rms_bound, max_ep);
  for (int i = 0; i < 3; ++i) {
    const double rel = std::sqrt(2.0 * L[i] / V / T);
    EXPECT_NEAR(mean[i], b.mean_e[i], 4.0 * b.sd_e[i] * rel + 1e-4) << "axis " << i;
    EXPECT_LE(sd[i], b.sd_e[i] * std::sqrt(1.0 + 4.0 * rel)) << "axis " << i;
  }
  EXPECT_LE(rms, rms_bound * std::sqrt(1.0 + 4.0 * std::sqrt(2.0 * L[0] / V / T)));
}

// Byte for byte: the same seed gives the same trajectory.csv, another seed another one.
TEST(Wind, SameSeedSameRunBytesOtherSeedOther) {
  test::TempDir tmp("morpheus_wind");
  auto run = [&](const std::string& dir, const std::string& seed) {
    const test::CliResult r =
        test::runCommand(MORPHEUS_SIM_EXE, {std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/gusty_hover.yaml", "--quiet", "--out",
                                            (tmp.path() / dir).string(), "--set", "duration=3", "--set", "seed=" + seed},
                         tmp);
    // 0, or 1 when the 3 s run misses the scenario's 40 s expectations (rms_ep over the start-up);
    // the files are written either way.
    EXPECT_TRUE(r.code == 0 || r.code == 1) << r.output;
    return test::readFile(tmp.path() / dir / "trajectory.csv");
  };
  const std::string a = run("a", "7"), b = run("b", "7"), c = run("c", "8");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
  EXPECT_NE(a.find("wind_x,wind_y,wind_z"), std::string::npos);
}

// Bad input: an InputError naming file:line:column and the expected form.
TEST(Wind, BadInputNamesWhereAndWhat) {
  const std::string f = std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/gusty_hover.yaml";
  auto message = [&](const std::vector<std::string>& sets) {
    try {
      loadScenario(f, sets);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({"vehicle.drag.quadratic=[0, 0, 0]"}).find("gusty_hover.yaml:16:5: environment.wind: the wind acts"),
            std::string::npos);
  EXPECT_NE(message({"environment.wind.turbulence.w20=5"}).find("expected exactly one of `intensity"), std::string::npos);
  EXPECT_NE(message({"environment.wind.turbulence.altitude=1"}).find("expected a number in [3.048, 304.8] m"),
            std::string::npos);
  EXPECT_NE(message({"environment.wind.gusts.0.duration=2"}).find("gusty_hover.yaml:19:9"), std::string::npos);
  EXPECT_NE(message({"vehicle.drag.linear=[-1, 0, 0]"}).find("drag.linear"), std::string::npos);
  EXPECT_NE(message({"environment.wind.turbulence.model=karman"}).find("expected one of dryden"), std::string::npos);
  // Times and amplitudes settable (sweeps): the gust's start, the seed.
  const Scenario s = loadScenario(f, {"environment.wind.gusts.0.t=5", "seed=9"});
  EXPECT_EQ(s.wind.gusts.at(0).t0, 5.0);
  EXPECT_EQ(s.wind.gusts.at(0).duration, 4.0);  // 2 d_m / V = 2 x 10 m / 5 m/s
  EXPECT_EQ(s.seed, 9u);
}

}  // namespace
}  // namespace test_wind
