// Envelopes (lib/morpheus/control/envelope.cpp, docs/envelope.md): the closed forms of the
// nominal vehicle (paper-errata: 4 T_max force in every direction; torque max 4 T_max r about
// yaw, min 4 T_max lx ly / r about a rotor diagonal, roll 4 T_max ly, pitch 4 T_max lx), the
// optimal envelope never below the pseudo-inverse one, each direction's certificate (feasible
// primal point, dual bound), and with faults an independent check: the wrench map against the
// dynamics' own wrench, and random feasible allocations never beyond the reported envelope.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include <Eigen/QR>

#include "cli_util.hpp"
#include "morpheus/control/allocation.hpp"
#include "morpheus/control/envelope.hpp"
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/model/dynamics.hpp"
namespace test_envelope {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using namespace morpheus::test;
namespace fs = std::filesystem;

namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Vec12 = Eigen::Matrix<double, 12, 1>;

constexpr int kDirections = 2000;

VehicleParams rectangle(double lx, double ly) {
  VehicleParams v;  // 20 N per arm: c_t = 1e-5, speed_max = 1000
  v.arm_positions = {Eigen::Vector3d(lx, ly, 0), Eigen::Vector3d(lx, -ly, 0), Eigen::Vector3d(-lx, -ly, 0),
                     Eigen::Vector3d(-lx, ly, 0)};
  return v;
}

Vec6 wrenchDir(int part, const Eigen::Vector3d& d) {
  Vec6 w = Vec6::Zero();
  w.segment<3>(3 * part) = d;
  return w;
}

// The feasible point of every direction: inside the cones, on M t = s w_d, gap certified.
void expectCertified(const EnvelopeProblem& p, const std::vector<EnvelopeRow>& rows, int part) {
  for (const EnvelopeRow& r : rows) {
    const Vec6 w = wrenchDir(part, r.d);
    for (int i = 0; i < 4; ++i) EXPECT_LE(r.opt.t.segment<3>(3 * i).norm(), p.t_max[i] * (1.0 + 1e-12) + 1e-12);
    EXPECT_LE((p.M * r.opt.t - r.opt.s * w).norm(), 1e-9);
    const double ub = dualBound(p, w, r.opt.u);
    EXPECT_NEAR(ub, r.opt.upper, 1e-12 * std::max(1.0, ub));
    EXPECT_GE(ub, r.opt.s);
    EXPECT_LE(ub - r.opt.s, 1e-6 * std::max(r.opt.s, 1e-3 * 80.0)) << r.d.transpose();
  }
}

}  // namespace

TEST(EnvelopeNominal, MatrixIsTheAllocatorsAndItsPseudoInverse) {
  const VehicleParams v = rectangle(0.25, 0.15);
  const Model model(v);
  const Allocator alloc(model, AllocatorConfig{});
  const EnvelopeProblem p = buildEnvelopeProblem(v, {});
  EXPECT_LE((p.M - alloc.M()).norm(), 1e-15);
  EXPECT_LE((pseudoInverse(p.M) - alloc.N()).norm(), 1e-12);
  for (double c : p.t_max) EXPECT_DOUBLE_EQ(c, alloc.maxArmThrust());
}

TEST(EnvelopeNominal, ForceIsFourTimesTheArmThrustInEveryDirection) {
  const Envelope e = computeEnvelope(buildEnvelopeProblem(rectangle(0.2, 0.2), {}), fibonacciSphere(kDirections));
  ASSERT_EQ(e.force.size(), std::size_t(kDirections));
  for (const EnvelopeRow& r : e.force) {
    EXPECT_NEAR(r.pinv, 80.0, 0.005 * 80.0);
    EXPECT_NEAR(r.opt.s, 80.0, 0.005 * 80.0);
  }
  EXPECT_NEAR(e.force_opt.ratio, 1.0, 0.005);
}

// Square and rectangular layouts: torque min/max = lx ly / r^2, max 4 T r, min 4 T lx ly / r.
TEST(EnvelopeNominal, TorqueClosedForms) {
  for (const auto& [lx, ly] : {std::pair{0.2, 0.2}, std::pair{0.25, 0.15}}) {
    const EnvelopeProblem p = buildEnvelopeProblem(rectangle(lx, ly), {});
    const Envelope e = computeEnvelope(p, fibonacciSphere(kDirections));
    const double r = std::hypot(lx, ly);
    for (const EnvelopeStats* s : {&e.torque_opt, &e.torque_pinv}) {
      EXPECT_NEAR(s->max, 80.0 * r, 0.01 * 80.0 * r);
      EXPECT_NEAR(s->min, 80.0 * lx * ly / r, 0.01 * 80.0 * lx * ly / r);
      EXPECT_NEAR(s->ratio, lx * ly / (r * r), 0.01 * lx * ly / (r * r));
      EXPECT_GE(s->min, 80.0 * lx * ly / r * (1.0 - 1e-6));  // nothing below the diagonal's value
      EXPECT_LE(s->max, 80.0 * r * (1.0 + 1e-6));            // nothing above yaw's
    }
    if (lx == ly) {
      EXPECT_NEAR(e.torque_opt.ratio, 0.5, 0.005);
    }
    // Per axis (exact directions): roll 4 T ly, pitch 4 T lx, yaw 4 T r, the diagonal 4 T lx ly / r.
    const Eigen::Vector3d axes[4] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                     Eigen::Vector3d(lx, ly, 0) / r};
    const double expected[4] = {80.0 * ly, 80.0 * lx, 80.0 * r, 80.0 * lx * ly / r};
    const Eigen::Matrix<double, 12, 6> N = pseudoInverse(p.M);
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(optimalScale(p, wrenchDir(1, axes[k])).s, expected[k], 1e-6 * expected[k]) << k;
      EXPECT_NEAR(pinvScale(p, N, wrenchDir(1, axes[k])), expected[k], 1e-9 * expected[k]) << k;
    }
  }
}

TEST(EnvelopeNominal, OptimalNeverBelowPseudoInverseAndAboveItInMixedDirections) {
  const EnvelopeProblem p = buildEnvelopeProblem(rectangle(0.2, 0.2), {});
  const Envelope e = computeEnvelope(p, fibonacciSphere(kDirections));
  for (const EnvelopeRow& r : e.torque) EXPECT_GE(r.opt.upper, r.pinv * (1.0 - 1e-12));
  for (const EnvelopeRow& r : e.torque) EXPECT_GE(r.opt.s, r.pinv * (1.0 - 1e-7));
  // The paper-errata figure: about 15 % more torque in mixed directions.
  EXPECT_GT(e.torque_gain, 0.10);
  EXPECT_LT(e.torque_gain, 0.20);
  const Eigen::Vector3d& g = e.torque_gain_dir;
  EXPECT_GT(std::min({std::abs(g.x()), std::abs(g.y()), std::abs(g.z())}), 0.1) << g.transpose();  // mixed
  EXPECT_LT(e.force_gain, 1e-6);
  expectCertified(p, e.force, 0);
  expectCertified(p, e.torque, 1);
  EXPECT_TRUE(e.all_converged);
  EXPECT_LE(e.max_gap_rel, 1e-6);
}

// The wrench map with a dead rotor (the lone rotor's drag reaction) against the dynamics' own
// wrench of the actuator state that makes each arm's thrust t_i.
TEST(EnvelopeFaults, WrenchMapMatchesTheDynamics) {
  const VehicleParams v = rectangle(0.25, 0.15);
  const Model model(v, true);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 4.0);
  for (const char* spec : {"rotor:1:upper", "rotor:3:lower", "arm:2"}) {
    const EnvelopeFault f = parseEnvelopeFault(spec);
    const EnvelopeProblem p = buildEnvelopeProblem(v, {f});
    for (int trial = 0; trial < 20; ++trial) {
      Vec12 t;
      for (int k = 0; k < 12; ++k) t[k] = n(rng);
      StateVector x = StateVector::Zero();
      x[idx::kQ] = 1.0;
      for (int i = 0; i < 4; ++i) {
        Eigen::Vector3d ti = t.segment<3>(3 * i);
        if (p.t_max[i] == 0.0) ti.setZero();
        t.segment<3>(3 * i) = ti;
        x[idx::kAlpha + i] = std::atan2(ti.x(), ti.z());
        x[idx::kBeta + i] = ti.norm() > 0.0 ? -std::asin(ti.y() / ti.norm()) : 0.0;
        const bool dead_upper = f.arm == i && f.kind == EnvelopeFault::Kind::kRotorDead && f.upper;
        const bool dead_lower = f.arm == i && f.kind == EnvelopeFault::Kind::kRotorDead && !f.upper;
        const int alive = (p.t_max[i] > 0.0) * (2 - int(dead_upper) - int(dead_lower));
        const double W = alive ? std::sqrt(ti.norm() / (alive * v.rotor.thrust_coefficient)) : 0.0;
        x[idx::kOmega + 2 * i] = dead_upper || alive == 0 ? 0.0 : W;
        x[idx::kOmega + 2 * i + 1] = dead_lower || alive == 0 ? 0.0 : W;
      }
      const StateVector xdot = StateVector::Zero();
      const BodyWrench wr = bodyWrench(model, x.data(), xdot.data());
      Vec6 w;
      w << wr.f_B, wr.tau_B();
      EXPECT_LE((p.M * t - w).norm(), 1e-12 * std::max(1.0, w.norm())) << spec;
    }
  }
}

// Random feasible allocations with the other three wrench components zero (t in the null space
// of those rows, scaled into the cones) never exceed the optimal scale in their own direction,
// and satisfy every reported direction's dual bound; the optimiser's point is feasible; the
// pseudo-inverse envelope scaled by its first-saturating arm is feasible and never above.
TEST(EnvelopeFaults, RandomFeasibleAllocationsNeverExceedTheEnvelope) {
  const VehicleParams v = rectangle(0.2, 0.2);
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (const char* spec : {"arm:2", "rotor:1:upper"}) {
    const EnvelopeProblem p = buildEnvelopeProblem(v, {parseEnvelopeFault(spec)});
    const Envelope e = computeEnvelope(p, fibonacciSphere(kDirections));
    EXPECT_EQ(e.rank, 6);
    EXPECT_TRUE(e.all_converged) << spec;
    expectCertified(p, e.force, 0);
    expectCertified(p, e.torque, 1);
    const Eigen::Matrix<double, 12, 6> N = pseudoInverse(p.M);
    for (int part = 0; part < 2; ++part) {
      const std::vector<EnvelopeRow>& rows = part == 0 ? e.force : e.torque;
      for (const EnvelopeRow& r : rows) {
        Vec12 t;
        const double s = pinvScale(p, N, wrenchDir(part, r.d), &t);
        EXPECT_LE((p.M * t - s * wrenchDir(part, r.d)).norm(), 1e-9);
        double load = 0.0;
        for (int i = 0; i < 4; ++i) {
          if (p.t_max[i] > 0.0) load = std::max(load, t.segment<3>(3 * i).norm() / p.t_max[i]);
        }
        EXPECT_NEAR(load, 1.0, 1e-12);  // the first arm exactly saturated, none beyond
        EXPECT_LE(s, r.opt.upper * (1.0 + 1e-12));
      }
      // Null space of the other part's rows (and of a lost arm's columns).
      Eigen::Matrix<double, 3, 12> other = p.M.block<3, 12>(3 * (1 - part), 0);
      const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(other), Eigen::ComputeFullV);
      const Eigen::MatrixXd Z = svd.matrixV().rightCols(12 - 3);
      int beyond_dual = 0, beyond_opt = 0;
      double best_ratio = 0.0;
      for (int trial = 0; trial < 300; ++trial) {
        Eigen::VectorXd y(Z.cols());
        for (int k = 0; k < y.size(); ++k) y[k] = n(rng);
        Vec12 t = Z * y;
        double scale = INFINITY;
        for (int i = 0; i < 4; ++i) {
          if (p.t_max[i] > 0.0) scale = std::min(scale, p.t_max[i] / t.segment<3>(3 * i).norm());
        }
        t *= scale * (trial % 3 == 0 ? uni(rng) : 1.0);  // feasible; mostly one arm saturated
        const Vec6 w = p.M * t;
        ASSERT_LE(w.segment<3>(3 * (1 - part)).norm(), 1e-9);
        const Eigen::Vector3d part_w = w.segment<3>(3 * part);
        for (const EnvelopeRow& r : rows) beyond_dual += r.opt.u.dot(w) > r.opt.upper * (1.0 + 1e-12);
        const double mag = part_w.norm();
        const OptimalScale o = optimalScale(p, wrenchDir(part, part_w / mag));
        beyond_opt += mag > o.upper * (1.0 + 1e-12);
        best_ratio = std::max(best_ratio, mag / o.s);
      }
      EXPECT_EQ(beyond_dual, 0) << spec << " part " << part;
      EXPECT_EQ(beyond_opt, 0) << spec << " part " << part;
      EXPECT_LE(best_ratio, 1.0 + 1e-7);
      EXPECT_GT(best_ratio, 0.3);  // the samples are not trivially small
    }
  }
}

TEST(EnvelopeFaults, TwoArmsLostLeaveRankFive) {
  const EnvelopeProblem p =
      buildEnvelopeProblem(rectangle(0.2, 0.2), {parseEnvelopeFault("arm:1"), parseEnvelopeFault("arm:2")});
  const Envelope e = computeEnvelope(p, fibonacciSphere(200));
  EXPECT_EQ(e.rank, 5);
  EXPECT_TRUE(e.all_converged);
  // No lattice direction of the force at zero torque is reachable (the reachable forces form a plane).
  EXPECT_LE(e.force_opt.max, 1e-6);
  EXPECT_EQ(e.force_pinv.max, 0.0);
}

TEST(EnvelopeFaults, ParseForms) {
  EXPECT_EQ(faultText(parseEnvelopeFault("arm:2")), "arm:2");
  EXPECT_EQ(faultText(parseEnvelopeFault("rotor:4:lower")), "rotor:4:lower");
  for (const char* bad : {"arm", "arm:0", "arm:5", "arm:1:upper", "rotor:1", "rotor:1:middle", "servo:1", "arm:12"}) {
    EXPECT_THROW(parseEnvelopeFault(bad), InputError) << bad;
  }
}

TEST(EnvelopeLattice, FibonacciSphereIsUnitAndQuasiUniform) {
  const std::vector<Eigen::Vector3d> d = fibonacciSphere(kDirections);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : d) {
    EXPECT_NEAR(v.norm(), 1.0, 1e-14);
    mean += v / kDirections;
  }
  EXPECT_LE(mean.norm(), 1e-3);
  // Every point of a 200-point probe set is within 4.5 degrees of a lattice point (spacing ~ sqrt(4 pi / n)).
  for (const auto& probe : fibonacciSphere(199)) {
    double best = -1.0;
    for (const auto& v : d) best = std::max(best, v.dot(probe));
    EXPECT_GT(best, std::cos(4.5 * M_PI / 180.0));
  }
}

// The command: a vehicle file and a scenario, the files and the table; bad input writes nothing.
TEST(EnvelopeCli, VehicleAndScenarioInputsAndErrors) {
  const TempDir tmp("morpheus_envelope");
  const std::string src = MORPHEUS_SOURCE_DIR;
  const fs::path out = tmp.path() / "env";
  CliResult r = runCommand(MORPHEUS_SIM_EXE,
                           {"envelope", src + "/scenarios/vehicles/morpheus.yaml", "--out", out.string(), "--no-plot",
                            "--directions", "200", "--fault", "rotor:2:lower"},
                           tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "faults: rotor:2:lower")) << r.output;
  EXPECT_TRUE(contains(r.output, "torque, optimal (N m)")) << r.output;
  const std::string csv = readFile(out / "envelope.csv");
  EXPECT_EQ(csv.rfind("dx,dy,dz,force_pinv,force_opt,force_dual,torque_pinv,torque_opt,torque_dual\n", 0), 0u);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 201);
  EXPECT_TRUE(contains(readFile(out / "envelope.json"), "\"input_kind\": \"vehicle\""));
  r = runCommand(MORPHEUS_SIM_EXE,
                 {"envelope", src + "/scenarios/hover.yaml", "--out", out.string(), "--no-plot", "--directions", "50",
                  "--set", "vehicle.rotor.speed_max=500"},
                 tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "  force, optimal (N)        20.0000    20.0000")) << r.output;  // 4 x 5 N
  const fs::path bad_out = tmp.path() / "bad";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--fault", "arm:9"}, {"--set", "mass=2"}, {"--directions", "0"}}) {
    std::vector<std::string> a = {"envelope", src + "/scenarios/vehicles/morpheus.yaml", "--out", bad_out.string()};
    a.insert(a.end(), args.begin(), args.end());
    r = runCommand(MORPHEUS_SIM_EXE, a, tmp);
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_FALSE(fs::exists(bad_out)) << args[0];
  }
  std::ofstream(tmp.path() / "neither.yaml") << "foo: 1\n";
  r = runCommand(MORPHEUS_SIM_EXE, {"envelope", (tmp.path() / "neither.yaml").string(), "--out", bad_out.string()}, tmp);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(contains(r.output, "neither.yaml:1:1: expected a scenario")) << r.output;
}

// One arm lost, each of the four (docs/envelope.md, "Faults"): the square vehicle's symmetry (a
// rotation by 90 degrees about z_B maps arm i to arm i + 1) makes the four envelopes equal; over
// a finite direction set the sampled minima and maxima agree to the lattice's resolution (0.5 %).
// Each against an independent computation: the pseudo-inverse of the three live arms' 6 x 9 map
// (complete orthogonal decomposition) gives s_pinv(d) = min_i T_max / |(N_3 d)_i| direction by
// direction, and every optimal scale carries its dual certificate. (The lost arm's rows of a 6 x 12
// pseudo-inverse were rounding noise that the old envelope divided 0 N by: arm:1 reported 0.)
TEST(EnvelopeFaults, ArmLossSymmetricForEveryArm) {
  const VehicleParams v = rectangle(0.2, 0.2);
  const std::vector<Eigen::Vector3d> dirs = fibonacciSphere(kDirections);
  double f_pinv[4], t_pinv[4], f_opt[4], t_opt[4];
  for (int lost = 0; lost < 4; ++lost) {
    const EnvelopeProblem p = buildEnvelopeProblem(v, {parseEnvelopeFault("arm:" + std::to_string(lost + 1))});
    const Envelope e = computeEnvelope(p, dirs);
    EXPECT_EQ(e.rank, 6) << lost;
    EXPECT_TRUE(e.all_converged) << lost;
    expectCertified(p, e.force, 0);
    expectCertified(p, e.torque, 1);
    Eigen::Matrix<double, 6, 9> M3;
    int live[3], c = 0;
    for (int i = 0; i < 4; ++i) {
      if (i == lost) continue;
      live[c] = i;
      M3.middleCols<3>(3 * c++) = p.M.middleCols<3>(3 * i);
    }
    const Eigen::Matrix<double, 9, 6> N3 = Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 6, 9>>(M3).pseudoInverse();
    for (int part = 0; part < 2; ++part) {
      const std::vector<EnvelopeRow>& rows = part == 0 ? e.force : e.torque;
      double lo = INFINITY, hi = 0.0;
      for (const EnvelopeRow& r : rows) {
        const Eigen::Matrix<double, 9, 1> t = N3 * wrenchDir(part, r.d);
        double s = INFINITY;
        for (int k = 0; k < 3; ++k) s = std::min(s, p.t_max[live[k]] / t.segment<3>(3 * k).norm());
        EXPECT_NEAR(r.pinv, s, 1e-9 * s) << "arm " << lost + 1 << " part " << part;
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
      const EnvelopeStats& st = part == 0 ? e.force_pinv : e.torque_pinv;
      EXPECT_NEAR(st.min, lo, 1e-9 * lo);
      EXPECT_NEAR(st.max, hi, 1e-9 * hi);
    }
    f_pinv[lost] = e.force_pinv.min;
    t_pinv[lost] = e.torque_pinv.min;
    f_opt[lost] = e.force_opt.min;
    t_opt[lost] = e.torque_opt.min;
    std::printf("arm:%d lost: force min pinv %.3f N, opt %.3f N; torque min pinv %.3f N m, opt %.3f N m; gain %.1f %%\n",
                lost + 1, f_pinv[lost], f_opt[lost], t_pinv[lost], t_opt[lost], 100.0 * e.force_gain);
    EXPECT_GT(e.force_gain, 0.0);
  }
  for (int i = 1; i < 4; ++i) {
    EXPECT_NEAR(f_pinv[i], f_pinv[0], 5e-3 * f_pinv[0]) << i;
    EXPECT_NEAR(t_pinv[i], t_pinv[0], 5e-3 * t_pinv[0]) << i;
    EXPECT_NEAR(f_opt[i], f_opt[0], 5e-3 * f_opt[0]) << i;
    EXPECT_NEAR(t_opt[i], t_opt[0], 5e-3 * t_opt[0]) << i;
  }
}
}  // namespace test_envelope
