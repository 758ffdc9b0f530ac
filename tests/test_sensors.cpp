// Sensors (docs/sensors.md): exact kinematics with the errors off (the accelerometer against finite
// differences of the logged mount position, on a tumbling and an accelerating flight with an
// offset, rotated mount; the gyroscope against the rotated body rate), the force/torque sensor
// against the contact wrench transformed in W, Allan deviation of long static runs against the
// configured noise density and bias random walk within the exact chi-square confidence, GNSS latency
// by cross-correlation, dropout rates within binomial bounds, seeding, and runs without sensors
// unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "cli_util.hpp"
#include "morpheus/model/wind.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sensors/sensors.hpp"
#include "morpheus/sim/run.hpp"
#include "morpheus/sim/simulation.hpp"

namespace morpheus {
namespace {

using namespace morpheus::test;
using ::testing::Test;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    out.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

Scenario scenarioFrom(const TempDir& tmp, const std::string& text, const std::string& name = "s.yaml") {
  const fs::path p = tmp.path() / name;
  std::ofstream(p) << text;
  return loadScenario(p.string());
}

struct Logged {
  std::vector<StateVector> x;      // x_k, before tick k's step
  std::vector<ImuSample> imu;      // tick k's sample
  std::vector<ForceTorqueSample> ft;
  std::vector<ContactSample> contact;
};

Logged fly(const Scenario& s) {
  Run run(s, RunOptions{});
  Logged L;
  while (!run.done()) {
    const StateVector x = run.simulation().state();
    run.step();
    L.x.push_back(x);
    const SensorSuite* su = run.simulation().sensors();
    L.imu.push_back(su->imu());
    L.ft.push_back(su->forceTorque());
    L.contact.push_back(run.simulation().contact());
  }
  run.finish();
  return L;
}

Eigen::Matrix3d R_of(const StateVector& x) {
  return Eigen::Quaterniond(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]).normalized().toRotationMatrix();
}

// R_BS from roll, pitch, yaw by quaternions (independent of rotationFromRpy's angle-axis product).
Eigen::Matrix3d R_BS_of(double roll, double pitch, double yaw) {
  const Eigen::Quaterniond qz(std::cos(yaw / 2), 0, 0, std::sin(yaw / 2));
  const Eigen::Quaterniond qy(std::cos(pitch / 2), 0, std::sin(pitch / 2), 0);
  const Eigen::Quaterniond qx(std::cos(roll / 2), std::sin(roll / 2), 0, 0);
  return (qz * qy * qx).toRotationMatrix();
}

const char* kMount = "position: [0.12, -0.05, 0.03], rpy: [0.3, -0.2, 1.0]";

std::string flightText(const std::string& omega, const std::string& alpha, const std::string& w0) {
  return std::string("name: k\nduration: 1.0\nvehicle:\n  inertia: [0.05, 0.07, 0.1]\n  sensors:\n    imu: {rate: 1000, ") +
         kMount +
         "}\ninitial_state:\n  position: [0, 0, 10]\n  angular_velocity: " + w0 +
         "\ncontroller:\n  type: open_loop\n  rate: 1000\n  schedule:\n    - {t: 0.0, alpha: " + alpha +
         ", beta: [0, 0, 0, 0], omega: " + omega + "}\nintegrator: {rtol: 1.0e-11, atol: 1.0e-12}\noutput: {csv: false}\n";
}

// With every error off: the accelerometer equals R_SW (a_S - g), a_S the second derivative of the
// mount's position p_W + R_WB p_BS, here by central differences of step h over the logged states.
// Their error: h^2 / 12 |p_S''''| (bounded by the fourth difference, with a factor 2), plus the
// integrator's position error e amplified 4 e / h^2 (e <= 1e-9 m at rtol 1e-11 over 10 m).
// The gyroscope equals R_BS^T w_B to rounding.
void checkKinematics(const Scenario& s) {
  const Logged L = fly(s);
  const Eigen::Vector3d r(0.12, -0.05, 0.03);
  const Eigen::Matrix3d R_BS = R_BS_of(0.3, -0.2, 1.0);
  const long h = 10;
  const double dt = 1.0 / s.control_rate, H = h * dt;
  auto pS = [&](long k) { return Eigen::Vector3d(L.x[k].segment<3>(idx::kP) + R_of(L.x[k]) * r); };
  double worst = 0.0, w_worst = 0.0;
  for (long k = 2 * h; k + 2 * h < static_cast<long>(L.x.size()); k += 7) {
    const Eigen::Vector3d a = (pS(k + h) - 2.0 * pS(k) + pS(k - h)) / (H * H);
    const Eigen::Vector3d d4 = (pS(k + 2 * h) - 4.0 * pS(k + h) + 6.0 * pS(k) - 4.0 * pS(k - h) + pS(k - 2 * h)) /
                               (H * H * H * H);
    const double tol = 2.0 * H * H / 12.0 * d4.norm() + 4.0 * 1e-9 / (H * H);
    const Eigen::Vector3d expect = R_BS.transpose() * R_of(L.x[k]).transpose() * (a - s.gravity_W);
    ASSERT_DOUBLE_EQ(L.imu[k].t, static_cast<double>(k) / s.control_rate);
    EXPECT_LT((L.imu[k].accel_S - expect).norm(), tol) << "tick " << k;
    worst = std::max(worst, (L.imu[k].accel_S - expect).norm() / tol);
    const Eigen::Vector3d w = R_BS.transpose() * L.x[k].segment<3>(idx::kW);
    EXPECT_LE((L.imu[k].gyro_S - w).norm(), 8e-16 * (1.0 + w.norm())) << "tick " << k;
    w_worst = std::max(w_worst, (L.imu[k].gyro_S - w).norm());
  }
  Test::RecordProperty("accel_error_over_tolerance_max", std::to_string(worst));
  Test::RecordProperty("gyro_error_max", std::to_string(w_worst));
}

TEST(SensorsKinematics, TumblingOffsetMountMatchesFiniteDifferences) {
  TempDir tmp;
  // Rotors off: free fall with torque-free Euler tumbling (w_B' = -J^-1 w x J w != 0 for J asymmetric).
  checkKinematics(scenarioFrom(tmp, flightText("[0, 0, 0, 0]", "[0, 0, 0, 0]", "[4.0, -3.0, 2.0]")));
}

TEST(SensorsKinematics, AcceleratingOffsetMountMatchesFiniteDifferences) {
  TempDir tmp;
  // 39 N of thrust tilted 0.3 rad about y_B against 29 N of weight, while turning.
  checkKinematics(scenarioFrom(tmp, flightText("[700, 700, 700, 700]", "[0.3, 0.3, 0.3, 0.3]", "[0.5, 0.3, -0.2]")));
}

// The F/T sensor at a mount S on the tool reads the contact force f and its moment about S,
// (p_C - p_S) x f, in S: computed here in W from the contact point and force.
TEST(SensorsForceTorque, EqualsContactWrenchInSensorFrame) {
  TempDir tmp;
  std::string text = std::string(
      "name: ft\nduration: 7.0\nvehicle:\n  file: ") + MORPHEUS_SOURCE_DIR +
      "/scenarios/vehicles/morpheus.yaml\n  tool: {enabled: true}\n  sensors:\n"
      "    force_torque: {rate: 1000, position: [0.15, 0.01, -0.02], rpy: [0.2, 0.1, -0.4]}\n"
      "initial_state:\n  position: [0.8, 0.0, 1.0]\ncontroller:\n  type: geometric\n  rate: 1000\n"
      "  gains: {kp: 30.0, kv: 16.0, kR: 1.5, kw: 0.5}\ntrajectory:\n  type: poses\n  points:\n"
      "    - {t: 0.0, position: [0.8, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}\n"
      "    - {t: 3.0, position: [1.14, 0.05, 1.0], rpy: [0.0, 0.0, 0.0]}\n"
      "integrator:\n  method: arkode_erk\nworld:\n  primitives:\n"
      "    - {type: box, name: wall, position: [1.55, 0.0, 1.5], size: [0.1, 3.0, 3.0]}\noutput: {csv: false}\n";
  const Scenario s = scenarioFrom(tmp, text);
  const Logged L = fly(s);
  const Eigen::Vector3d r(0.15, 0.01, -0.02);
  const Eigen::Matrix3d R_BS = R_BS_of(0.2, 0.1, -0.4);
  long in_contact = 0;
  for (std::size_t k = 0; k < L.x.size(); ++k) {
    const ContactSample& c = L.contact[k];
    const Eigen::Matrix3d R_WB = R_of(L.x[k]);
    const Eigen::Vector3d p_S_W = L.x[k].segment<3>(idx::kP) + R_WB * r;
    const Eigen::Matrix3d R_SW = (R_WB * R_BS).transpose();
    const Eigen::Vector3d f = R_SW * c.f_W;
    const Eigen::Vector3d tau = c.in_contact ? Eigen::Vector3d(R_SW * (c.p_C_W - p_S_W).cross(c.f_W))
                                             : Eigen::Vector3d::Zero();
    const double scale = 1e-12 * (1.0 + c.f_W.norm());
    EXPECT_LT((L.ft[k].f_S - f).norm(), scale) << k;
    EXPECT_LT((L.ft[k].tau_S - tau).norm(), scale) << k;
    if (c.normal_force > 0.5) ++in_contact;
  }
  EXPECT_GT(in_contact, 2000) << "the flight must press the wall for seconds";
}

// ---- error statistics: SensorSuite alone on static inputs ------------------------------------

// The chi-square quantile by Wilson-Hilferty: n (1 - 2/(9n) + z sqrt(2/(9n)))^3 (relative error
// below 1e-3 for n >= 10 at |z| <= 4, far inside the margins used here).
double chiSquareQuantile(double n, double z) {
  const double a = 2.0 / (9.0 * n);
  return n * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

// The Allan variance at cluster size m from disjoint pairs of adjacent clusters: for white noise
// plus a random walk, d_i = mean(cluster 2i + 1) - mean(cluster 2i) depends only on the draws in
// those two clusters, so the d_i are independent N(0, 2 AVAR) and sum(d^2) / (2 AVAR) is exactly
// chi-square with n = floor(M / 2m) degrees of freedom.
struct AllanEstimate {
  double avar = 0.0;
  long dof = 0;
};
AllanEstimate allanDisjoint(const std::vector<double>& y, long m) {
  AllanEstimate e;
  const long pairs = static_cast<long>(y.size()) / (2 * m);
  double sum = 0.0;
  for (long i = 0; i < pairs; ++i) {
    double a = 0.0, b = 0.0;
    for (long j = 0; j < m; ++j) {
      a += y[static_cast<std::size_t>(2 * i * m + j)];
      b += y[static_cast<std::size_t>((2 * i + 1) * m + j)];
    }
    const double d = (b - a) / static_cast<double>(m);
    sum += d * d;
  }
  e.avar = sum / (2.0 * static_cast<double>(pairs));
  e.dof = pairs;
  return e;
}

// The model's Allan variance of the discrete sensor (docs/sensors.md): white N^2 / tau, and the
// random walk b_k = b_{k-1} + K sqrt(T) n: K^2 tau / 3 (1 + 1 / (2 m^2)).
double allanModel(double N, double K, double T, long m) {
  const double tau = T * static_cast<double>(m), mm = static_cast<double>(m);
  return N * N / tau + K * K * tau / 3.0 * (1.0 + 1.0 / (2.0 * mm * mm));
}

StateVector hoverState() {
  StateVector x = StateVector::Zero();
  x[idx::kQ] = 1.0;
  x[idx::kP + 2] = 1.0;
  return x;
}

TEST(SensorsAllan, StaticImuRecoversNoiseDensityAndBiasRandomWalk) {
  SensorsConfig c;
  c.seed = 20261220;
  c.imu.present = true;
  c.imu.rate = 100.0;
  c.imu.period_ticks = 1;
  const double Na = 0.02, Ka = 0.004, Ng = 0.01, Kg = 0.002;  // crossovers tau = sqrt(3) N / K = 8.7 s
  c.imu.accel.noise_density = Na;
  c.imu.accel.bias_random_walk = Ka;
  c.imu.gyro.noise_density = Ng;
  c.imu.gyro.bias_random_walk = Kg;
  const Eigen::Vector3d g(0, 0, -9.81);
  SensorSuite suite(c, g, 100.0);
  const long M = 400000;  // 4000 s at 100 Hz
  std::vector<std::vector<double>> y(6, std::vector<double>(static_cast<std::size_t>(M)));
  const StateVector x = hoverState();
  SensorInput in;
  in.x = &x;
  for (long k = 0; k < M; ++k) {
    in.k = k;
    in.t = static_cast<double>(k) / 100.0;
    suite.update(in);
    for (int a = 0; a < 3; ++a) {
      y[a][static_cast<std::size_t>(k)] = suite.imu().accel_S[a] - (a == 2 ? 9.81 : 0.0);
      y[3 + a][static_cast<std::size_t>(k)] = suite.imu().gyro_S[a];
    }
  }
  // Two-sided 1e-4 per check (z = 3.89): 6 series x 6 taus.
  const double z = 3.891;
  const long clusters[] = {1, 10, 100, 1000, 4000, 10000};  // tau = 0.01 .. 100 s
  for (int sidx = 0; sidx < 6; ++sidx) {
    const double N = sidx < 3 ? Na : Ng, K = sidx < 3 ? Ka : Kg;
    for (long m : clusters) {
      const AllanEstimate e = allanDisjoint(y[sidx], m);
      const double model = allanModel(N, K, 0.01, m), n = static_cast<double>(e.dof);
      EXPECT_GT(e.avar, model * chiSquareQuantile(n, -z) / n) << "series " << sidx << " m " << m;
      EXPECT_LT(e.avar, model * chiSquareQuantile(n, z) / n) << "series " << sidx << " m " << m;
    }
  }
  // The IEEE 952 readings: N from the -1/2 line at tau = 1 s (white: 0.2 % of AVAR from K there),
  // K from the +1/2 line at tau = 100 s (the white part, N^2 / tau, removed).
  const AllanEstimate w = allanDisjoint(y[0], 100), r = allanDisjoint(y[0], 10000);
  const double N_hat = std::sqrt(w.avar), K_hat = std::sqrt(3.0 * (r.avar - Na * Na / 100.0) / 100.0);
  Test::RecordProperty("accel_N_hat", std::to_string(N_hat));
  Test::RecordProperty("accel_K_hat", std::to_string(K_hat));
  const double nw = static_cast<double>(w.dof);
  EXPECT_NEAR(N_hat / std::sqrt(allanModel(Na, Ka, 0.01, 100)), 1.0,
              std::sqrt(chiSquareQuantile(nw, z) / nw) - 1.0);
}

TEST(SensorsGnss, LatencyRecoveredByCrossCorrelation) {
  SensorsConfig c;
  c.seed = 7;
  c.gnss.present = true;
  c.gnss.rate = 10.0;
  c.gnss.period_ticks = 10;  // control at 100 Hz
  c.gnss.latency = 0.13;
  c.gnss.latency_ticks = 13;
  c.gnss.velocity_sigma = Eigen::Vector3d::Constant(0.05);
  SensorSuite suite(c, Eigen::Vector3d(0, 0, -9.81), 100.0);
  const long M = 20000;
  std::vector<double> v_true(static_cast<std::size_t>(M));
  std::vector<long> pub;
  std::vector<double> v_gnss;
  StateVector x = hoverState();
  SensorInput in;
  in.x = &x;
  double v = 0.0;
  for (long k = 0; k < M; ++k) {
    v += 0.05 * gaussianDraw(99, 1, static_cast<std::uint64_t>(k));  // a random-walk velocity
    x[idx::kV] = v;
    v_true[static_cast<std::size_t>(k)] = v;
    in.k = k;
    in.t = static_cast<double>(k) / 100.0;
    if (suite.update(in) & (1u << static_cast<int>(SensorKind::kGnss))) {
      pub.push_back(k);
      v_gnss.push_back(suite.gnss().v_W.x());
      EXPECT_NEAR(suite.gnss().t - suite.gnss().t_meas, 0.13, 1e-9);
    }
  }
  // The correlation of the increments of the published velocity with the true one's over the same
  // span shifted by L ticks, for L = 0..50: the peak is the latency.
  long best = -1;
  double best_c = -2.0;
  for (long Lag = 0; Lag <= 50; ++Lag) {
    double sxy = 0, sxx = 0, syy = 0;
    for (std::size_t j = 0; j + 1 < pub.size(); ++j) {
      if (pub[j] - Lag < 0) continue;
      const double dx = v_gnss[j + 1] - v_gnss[j];
      const double dy = v_true[static_cast<std::size_t>(pub[j + 1] - Lag)] - v_true[static_cast<std::size_t>(pub[j] - Lag)];
      sxy += dx * dy;
      sxx += dx * dx;
      syy += dy * dy;
    }
    const double corr = sxy / std::sqrt(sxx * syy);
    if (corr > best_c) {
      best_c = corr;
      best = Lag;
    }
  }
  EXPECT_EQ(best, 13) << "peak correlation " << best_c;
  Test::RecordProperty("gnss_latency_ticks_recovered", std::to_string(best));
}

// The count of dropped samples in n Bernoulli(p) trials lies within n p +- z sqrt(n p (1 - p))
// (normal approximation of the binomial, n p (1 - p) >= 9000 here; z = 4.42: two-sided 1e-5).
TEST(SensorsDropouts, MocapDropoutAndGnssOutageRatesWithinBinomialBounds) {
  SensorsConfig c;
  c.seed = 11;
  c.mocap.present = true;
  c.mocap.rate = 100.0;
  c.mocap.period_ticks = 1;
  c.mocap.latency_ticks = 2;
  c.mocap.dropout_probability = 0.1;
  c.gnss.present = true;
  c.gnss.rate = 100.0;
  c.gnss.period_ticks = 1;
  c.gnss.outage_probability = 0.3;
  SensorSuite suite(c, Eigen::Vector3d(0, 0, -9.81), 100.0);
  const StateVector x = hoverState();
  SensorInput in;
  in.x = &x;
  long n_m = 0, drop_m = 0, n_g = 0, drop_g = 0;
  for (long k = 0; k < 100000; ++k) {
    in.k = k;
    in.t = static_cast<double>(k) / 100.0;
    const unsigned f = suite.update(in);
    if (f & (1u << static_cast<int>(SensorKind::kMocap))) {
      ++n_m;
      if (!suite.mocap().valid) {
        ++drop_m;
        EXPECT_TRUE(std::isnan(suite.mocap().p_WS.x()));
      }
    }
    if (f & (1u << static_cast<int>(SensorKind::kGnss))) {
      ++n_g;
      if (!suite.gnss().valid) ++drop_g;
    }
  }
  EXPECT_EQ(n_m, 100000 - 2);  // the last two are still in flight
  EXPECT_EQ(n_g, 100000);
  auto within = [](long k, long n, double p) {
    const double mean = static_cast<double>(n) * p, sd = std::sqrt(static_cast<double>(n) * p * (1 - p));
    return std::abs(static_cast<double>(k) - mean) <= 4.42 * sd;
  };
  EXPECT_TRUE(within(drop_m, n_m, 0.1)) << drop_m << " of " << n_m;
  EXPECT_TRUE(within(drop_g, n_g, 0.3)) << drop_g << " of " << n_g;
}

// Same seed, same samples bit for bit (whatever the order of other sensors); another seed differs.
TEST(SensorsSeed, SameSeedSameSamplesOtherSeedDiffers) {
  auto run = [](std::uint64_t seed, bool with_baro) {
    SensorsConfig c;
    c.seed = seed;
    c.imu.present = true;
    c.imu.rate = 100.0;
    c.imu.accel.noise_density = 0.01;
    c.imu.gyro.bias_random_walk = 0.001;
    c.barometer.present = with_baro;
    c.barometer.rate = 100.0;
    c.barometer.noise = 1.0;
    SensorSuite suite(c, Eigen::Vector3d(0, 0, -9.81), 100.0);
    const StateVector x = hoverState();
    SensorInput in;
    in.x = &x;
    std::vector<double> out;
    for (long k = 0; k < 1000; ++k) {
      in.k = k;
      suite.update(in);
      for (int a = 0; a < 3; ++a) out.push_back(suite.imu().accel_S[a]);
      for (int a = 0; a < 3; ++a) out.push_back(suite.imu().gyro_S[a]);
    }
    return out;
  };
  EXPECT_EQ(run(5, false), run(5, true));
  EXPECT_NE(run(5, false), run(6, false));
}

// ---- through the command line ------------------------------------------------------------------

std::string hoverWithSensors(const std::string& sensors) {
  return std::string("name: h\nduration: 1.0\nvehicle: ") + MORPHEUS_SOURCE_DIR +
         "/scenarios/vehicles/morpheus.yaml\ninitial_state:\n  position: [0.0, 0.0, 1.0]\n"
         "controller:\n  type: geometric\n  rate: 1000\n  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}\n"
         "trajectory:\n  type: setpoints\n  points:\n    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}\n"
         "output: {log_rate: 100}\n" + sensors;
}

const char* kAllSensors =
    "sensors:\n  seed: SEED\n"
    "  imu: {rate: 500, position: [0.05, 0.0, 0.02], accelerometer: {noise_density: 0.002, bias_random_walk: 0.0005},"
    " gyroscope: {noise_density: 0.0002}}\n"
    "  magnetometer: {rate: 100, noise: 1.0e-7}\n  barometer: {rate: 50, noise: 1.0, drift: 0.1}\n"
    "  gnss: {rate: 10, latency: 0.1, position_sigma: [0.5, 0.5, 1.0], velocity_sigma: [0.05, 0.05, 0.1]}\n"
    "  mocap: {rate: 100, latency: 0.01, position_noise: 0.001, attitude_noise: 0.002, dropout_probability: 0.05}\n"
    "  encoders: {rate: 100, resolution: 0.0015}\n  rotor_speed: {rate: 100, noise: 1.0}\n";

std::string withSeed(const char* text, const std::string& seed) {
  std::string s = text;
  s.replace(s.find("SEED"), 4, seed);
  return s;
}

TEST(SensorsCli, FilesReproducibleBySeedAndTrajectoryUnchanged) {
  TempDir tmp;
  auto run = [&](const std::string& name, const std::string& sensors) {
    const fs::path f = tmp.path() / (name + ".yaml");
    std::ofstream(f) << hoverWithSensors(sensors);
    const CliResult r = runCommand(MORPHEUS_SIM_EXE, {f.string(), "--out", (tmp.path() / name).string(), "--quiet"}, tmp);
    EXPECT_EQ(r.code, 0) << r.output;
    return tmp.path() / name;
  };
  const fs::path a = run("a", withSeed(kAllSensors, "1")), b = run("b", withSeed(kAllSensors, "1")),
                 c = run("c", withSeed(kAllSensors, "2")), none = run("none", "");
  for (const char* f : {"imu", "magnetometer", "barometer", "gnss", "mocap", "encoders", "rotor_speed"}) {
    const std::string file = std::string("sensor_") + f + ".csv";
    ASSERT_TRUE(fs::exists(a / file)) << file;
    EXPECT_EQ(readFile(a / file), readFile(b / file)) << file;
    if (std::string(f) != "encoders") {
      EXPECT_NE(readFile(a / file), readFile(c / file)) << file;
    }
  }
  EXPECT_FALSE(fs::exists(none / "sensor_imu.csv"));
  // The sensors observe: the flight is the same bytes with and without them.
  EXPECT_EQ(readFile(a / "trajectory.csv"), readFile(none / "trajectory.csv"));
  // One row per sample: 1 s at 500 Hz is 501 samples (t = 0 .. 1), GNSS 11 taken, 10 published.
  const auto rows = [](const fs::path& p) { return lines(readFile(p)).size() - 1; };
  EXPECT_EQ(rows(a / "sensor_imu.csv"), 501u);
  EXPECT_EQ(rows(a / "sensor_gnss.csv"), 10u);
  EXPECT_EQ(lines(readFile(a / "sensor_gnss.csv"))[0], "t,t_meas,fix,px,py,pz,vx,vy,vz");
  const std::string summary = readFile(a / "summary.json");
  EXPECT_TRUE(contains(summary, "\"noise_density\": 0.002"));
  EXPECT_TRUE(contains(summary, "\"samples\": 501"));
}

}  // namespace
}  // namespace morpheus
