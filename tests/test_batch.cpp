// Unit tests of the batch layer: sweep expansion (determinism, distributions, bounds, grids),
// sweep parsing errors, JUnit XML, baseline comparison, merging shards (and its refusals).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "morpheus/batch/batch.hpp"
#include "morpheus/batch/batch_io.hpp"
#include "morpheus/batch/batch_report.hpp"
#include "morpheus/batch/sweep_expand.hpp"
#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"
namespace test_batch {  // the file's own names (the tests compile in unity batches)

using namespace morpheus;
using namespace morpheus::test;

namespace {

const fs::path kSourceDir = MORPHEUS_SOURCE_DIR;

SweepParameter randomParam(SweepParameter::Kind kind, double lo, double hi) {
  SweepParameter p;
  p.path = "x";
  p.kind = kind;
  p.lo = lo;
  p.hi = hi;
  return p;
}

std::vector<double> draws(const SweepParameter& p, int n, std::uint64_t seed = 42) {
  std::vector<double> x;
  for (int i = 0; i < n; ++i) x.push_back(sweepDraw(p, seed, i, 0));
  return x;
}

double mean(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double variance(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return s / static_cast<double>(x.size() - 1);
}

// A sweep: a grid of 2 values, a scaled grid of 3 factors, and two random parameters.
SweepSpec mixedSpec(long count) {
  SweepSpec s;
  s.seed = 2026;
  s.count = count;
  SweepParameter g;
  g.path = "controller.gains.kp";
  g.values = {"6", "12"};
  SweepParameter f;
  f.path = "vehicle.mass";
  f.scale = true;
  f.factors = {0.9, 1.0, 1.1};
  f.nominal = {3.0};
  SweepParameter u = randomParam(SweepParameter::Kind::kUniform, 0.8, 1.2);
  u.path = "vehicle.servo.time_constant";
  SweepParameter n = randomParam(SweepParameter::Kind::kNormal, -0.1, 0.1);
  n.path = "initial_state.position.0";
  n.stddev = 0.05;
  s.parameters = {g, f, u, n};
  return s;
}

}  // namespace

// ---- sweeps ---------------------------------------------------------------------------------

// Run i's parameters are a function of (seed, i): the same computed alone, in a list, in any
// order, or for another count (a random-only sweep), so that every shard agrees.
TEST(Sweep, RunParametersDependOnlyOnSeedAndIndex) {
  const SweepSpec spec = mixedSpec(5);
  const long n = sweepRunCount(spec);
  ASSERT_EQ(n, 2 * 3 * 5);
  std::vector<std::vector<SweepValue>> forward;
  for (long i = 0; i < n; ++i) forward.push_back(sweepPoint(spec, i));
  for (long i = n; i-- > 0;) {
    const SweepSpec fresh = mixedSpec(5);
    const std::vector<SweepValue> alone = sweepPoint(fresh, i);
    ASSERT_EQ(alone.size(), forward[static_cast<std::size_t>(i)].size());
    for (std::size_t k = 0; k < alone.size(); ++k) EXPECT_EQ(alone[k].set, forward[static_cast<std::size_t>(i)][k].set);
  }
  SweepSpec a = mixedSpec(1), b = mixedSpec(1);
  a.parameters = {a.parameters[2], a.parameters[3]};  // random only
  b.parameters = a.parameters;
  a.count = 10;
  b.count = 1000;
  for (long i = 0; i < 10; ++i) EXPECT_EQ(sweepPoint(a, i)[0].set, sweepPoint(b, i)[0].set);
  // Another seed gives other draws.
  b.seed = 2027;
  EXPECT_NE(sweepPoint(a, 3)[0].set, sweepPoint(b, 3)[0].set);
}

// The grid is the Cartesian product, the first parameter slowest, each point `count` times.
TEST(Sweep, GridIsTheCartesianProductFirstParameterSlowest) {
  const SweepSpec spec = mixedSpec(2);
  std::map<std::pair<std::string, std::string>, int> seen;
  for (long i = 0; i < sweepRunCount(spec); ++i) {
    const std::vector<SweepValue> v = sweepPoint(spec, i);
    ++seen[{v[0].text, v[1].text}];
    EXPECT_EQ(v[0].text, i < 6 ? "6" : "12") << i;
    EXPECT_EQ(v[1].column, "scale:vehicle.mass");
    EXPECT_DOUBLE_EQ(v[1].number, spec.parameters[1].factors[static_cast<std::size_t>((i / 2) % 3)]);
    EXPECT_EQ(v[1].text, formatNumber(3.0 * v[1].number));
  }
  EXPECT_EQ(seen.size(), 6u);
  for (const auto& [point, count] : seen) EXPECT_EQ(count, 2);
}

// 10 000 uniform draws: in the open range, mean and variance within 5 standard errors of
// (a + b) / 2 and (b - a)^2 / 12 (standard error of the variance: sqrt((mu4 - sigma^4) / n) with
// mu4 = (b - a)^4 / 80).
TEST(Sweep, UniformMomentsAndBounds) {
  const double a = 0.8, b = 1.2;
  const std::vector<double> x = draws(randomParam(SweepParameter::Kind::kUniform, a, b), 10000);
  for (double v : x) ASSERT_TRUE(v > a && v < b) << v;
  const double n = 10000.0, var = (b - a) * (b - a) / 12.0, mu4 = std::pow(b - a, 4) / 80.0;
  EXPECT_NEAR(mean(x), (a + b) / 2.0, 5.0 * std::sqrt(var / n));
  EXPECT_NEAR(variance(x), var, 5.0 * std::sqrt((mu4 - var * var) / n));
}

// Log-uniform on [0.5, 2]: log x is uniform on [log 0.5, log 2].
TEST(Sweep, LogUniformIsUniformInTheLogarithm) {
  const double a = 0.5, b = 2.0;
  std::vector<double> lx;
  for (double v : draws(randomParam(SweepParameter::Kind::kLogUniform, a, b), 10000)) {
    ASSERT_TRUE(v > a && v < b) << v;
    lx.push_back(std::log(v));
  }
  const double w = std::log(b) - std::log(a), var = w * w / 12.0;
  EXPECT_NEAR(mean(lx), (std::log(a) + std::log(b)) / 2.0, 5.0 * std::sqrt(var / 10000.0));
  EXPECT_NEAR(variance(lx), var, 5.0 * std::sqrt((std::pow(w, 4) / 80.0 - var * var) / 10000.0));
}

// A normal truncated to [mean - 1 sd, mean + 2 sd]: draws inside, mean and variance as the
// truncated normal's closed forms (alpha, beta the standardised bounds, Z = Phi(beta) - Phi(alpha)):
// mu + sigma (phi(alpha) - phi(beta)) / Z, sigma^2 [1 + (alpha phi(alpha) - beta phi(beta)) / Z - ((phi(alpha) - phi(beta)) / Z)^2].
TEST(Sweep, TruncatedNormalMomentsAndBounds) {
  SweepParameter p = randomParam(SweepParameter::Kind::kNormal, 9.0, 12.0);
  p.mean = 10.0;
  p.stddev = 1.0;
  const std::vector<double> x = draws(p, 10000);
  for (double v : x) ASSERT_TRUE(v >= 9.0 && v <= 12.0) << v;
  const double al = -1.0, be = 2.0;
  auto phi = [](double z) { return std::exp(-z * z / 2.0) / std::sqrt(2.0 * M_PI); };
  const double z = normalCdf(be) - normalCdf(al), d = (phi(al) - phi(be)) / z;
  const double m = p.mean + p.stddev * d;
  const double var = p.stddev * p.stddev * (1.0 + (al * phi(al) - be * phi(be)) / z - d * d);
  EXPECT_NEAR(mean(x), m, 5.0 * std::sqrt(var / 10000.0));
  // The sample variance's standard error, bounded by that of a variable on an interval of 3 sd.
  EXPECT_NEAR(variance(x), var, 5.0 * std::sqrt(std::pow(3.0, 4) / 10000.0) / 4.0);
  // Untruncated: mean 0, variance 1 (standard error of the variance sqrt(2 / n)).
  const std::vector<double> y = draws(randomParam(SweepParameter::Kind::kNormal, -INFINITY, INFINITY), 10000, 7);
  EXPECT_NEAR(mean(y), 0.0, 5.0 * std::sqrt(1.0 / 10000.0));
  EXPECT_NEAR(variance(y), 1.0, 5.0 * std::sqrt(2.0 / 10000.0));
}

// The quantile inverts the CDF to double precision (known value: the 97.5 % point).
TEST(Sweep, NormalQuantileInvertsTheCdf) {
  EXPECT_NEAR(normalQuantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normalQuantile(0.5), 0.0, 1e-15);
  for (double p : {1e-300, 1e-12, 1e-3, 0.02425, 0.1, 0.3, 0.7, 0.97575, 0.999, 1.0 - 1e-12}) {
    EXPECT_NEAR(normalCdf(normalQuantile(p)), p, 1e-13 * std::min(p, 1.0 - p) + 1e-300) << p;
  }
}

// The Wilson bounds are the roots in p of (k/n - p)^2 = z^2 p (1 - p) / n.
TEST(Sweep, WilsonIntervalSolvesItsQuadratic) {
  const double z = 1.959963984540054;
  for (auto [k, n] : std::vector<std::pair<long, long>>{{11, 12}, {0, 10}, {10, 10}, {180, 200}}) {
    const Interval ci = wilsonInterval(k, n);
    const double ph = static_cast<double>(k) / static_cast<double>(n);
    for (double p : {ci.lo, ci.hi}) {
      EXPECT_NEAR((ph - p) * (ph - p), z * z * p * (1.0 - p) / static_cast<double>(n), 1e-12) << k << "/" << n;
    }
    EXPECT_LE(ci.lo, ph);
    EXPECT_GE(ci.hi, ph);
  }
}

// ---- the sweep section: parsed strictly --------------------------------------------------

namespace {
const std::string kRest = "duration: 0.1\nvehicle: " + (kSourceDir / "scenarios/vehicles/morpheus.yaml").string() +
                          "\ncontroller: {type: open_loop, rate: 100, schedule: [{t: 0.0, alpha: [0, 0, 0, 0], "
                          "beta: [0, 0, 0, 0], omega: [606.535, 606.535, 606.535, 606.535]}]}\n";
std::string loadError(const std::string& sweep_yaml) {
  TempDir tmp("morpheus_sweep");
  const fs::path f = tmp.path() / "s.yaml";
  std::ofstream(f) << "name: s\n" << sweep_yaml << kRest;
  try {
    loadScenario(f.string());
  } catch (const InputError& e) {
    return std::string(e.what()).replace(0, f.string().size(), "FILE");
  }
  return "";
}
}  // namespace

TEST(SweepYaml, ErrorsNameTheirPosition) {
  EXPECT_EQ(loadError("sweep:\n  parameters:\n    vehicle.mass: {values: [1], sigma: 2}\n").rfind("FILE:4:", 0), 0u);
  const std::string two = loadError("sweep:\n  count: 3\n  parameters:\n    vehicle.mass: {uniform: [1, 2], normal: {mean: 1, std: 1}}\n");
  EXPECT_TRUE(contains(two, "FILE:5:") && contains(two, "more than one distribution")) << two;
  const std::string none = loadError("sweep:\n  parameters:\n    vehicle.mass: {scale: true}\n");
  EXPECT_TRUE(contains(none, "no distribution")) << none;
  const std::string inverted = loadError("sweep:\n  count: 2\n  parameters:\n    vehicle.mass: {uniform: [2, 1]}\n");
  EXPECT_TRUE(contains(inverted, "FILE:5:") && contains(inverted, "low < high")) << inverted;
  const std::string log0 = loadError("sweep:\n  count: 2\n  parameters:\n    vehicle.mass: {log_uniform: [0, 1]}\n");
  EXPECT_TRUE(contains(log0, "0 < low")) << log0;
  const std::string empty = loadError("sweep:\n  parameters:\n    vehicle.mass: {values: []}\n");
  EXPECT_TRUE(contains(empty, "non-empty")) << empty;
  const std::string nominal = loadError("sweep:\n  parameters:\n    integrator.method: {scale: true, values: [1, 2]}\n");
  EXPECT_TRUE(contains(nominal, "numeric nominal")) << nominal;
  const std::string count = loadError("sweep:\n  count: 4\n  parameters:\n    vehicle.mass: {values: [2, 3]}\n");
  EXPECT_TRUE(contains(count, "FILE:3:") && contains(count, "no random parameter")) << count;
  const std::string unknown = loadError("sweep:\n  seeds: 1\n  parameters:\n    vehicle.mass: {values: [2, 3]}\n");
  EXPECT_TRUE(contains(unknown, "FILE:3:") && contains(unknown, "seeds")) << unknown;
  EXPECT_EQ(loadError("sweep:\n  parameters:\n    vehicle.mass: {values: [2, 3]}\n"), "");
}

// scale: the nominal comes from the vehicle file (mass 3 kg, inertia a 3x3 matrix) when the
// scenario does not write it.
TEST(SweepYaml, ScaleReadsTheNominalFromTheVehicleFile) {
  TempDir tmp("morpheus_sweep");
  const fs::path f = tmp.path() / "s.yaml";
  std::ofstream(f) << "name: s\nsweep:\n  count: 4\n  parameters:\n    vehicle.mass: {scale: true, uniform: [0.8, 1.2]}\n"
                   << "    vehicle.inertia: {scale: true, values: [2]}\n" << kRest;
  const Scenario s = loadScenario(f.string());
  ASSERT_EQ(s.sweep.parameters.size(), 2u);
  EXPECT_EQ(s.sweep.parameters[0].nominal, std::vector<double>{3.0});
  EXPECT_EQ(s.sweep.parameters[1].rank, 2);
  const std::vector<SweepValue> v = sweepPoint(s.sweep, 0);
  const Scenario run = loadScenario(f.string(), {v[0].set, v[1].set});
  EXPECT_DOUBLE_EQ(run.vehicle.mass, 3.0 * v[0].number);
  EXPECT_DOUBLE_EQ(run.vehicle.inertia(0, 0), 2.0 * s.vehicle.inertia(0, 0));
  EXPECT_DOUBLE_EQ(run.vehicle.inertia(2, 2), 2.0 * s.vehicle.inertia(2, 2));
}

// ---- summaries, JUnit, baselines, merging ------------------------------------------------

namespace {

BatchRun makeRun(long i, const std::string& name, const std::string& status, double ep) {
  BatchRun r;
  r.index = i;
  r.scenario = name;
  r.file = name + ".yaml";
  r.dir = name;
  r.status = status;
  r.exit_code = status == "ok" ? 0 : status == "failed" ? 3 : status == "not_run" ? -1 : 1;
  if (status != "not_run") r.metrics = {{"max_ep", ep}, {"max_psi", 1e-3}};
  r.wall_time = 0.5;
  return r;
}

BatchSummary makeBatch() {
  BatchSummary b;
  b.batch_id = "00000000000000aa";
  b.runs = {makeRun(0, "a", "ok", 0.01), makeRun(1, "b", "expectation_failed", 0.2), makeRun(2, "c", "collision", 0.02),
            makeRun(3, "d", "failed", 0.03), makeRun(4, "e", "not_run", 0.0)};
  b.runs[1].failed = {{"max_ep", 0.2, "max 0.1", "max_ep"}};
  b.runs[2].message = "collision at t = 1 s: <body> & 'wall'";
  b.runs[3].message = "integrator \"failed\"\x01";
  b.total_runs = 5;
  return b;
}

}  // namespace

TEST(BatchSummary, TotalsAndExitCodePrecedence) {
  BatchSummary b = makeBatch();
  BatchTotals t = batchTotals(b.runs);
  EXPECT_EQ(t.passed, 1);
  EXPECT_EQ(t.failed_expectation, 1);
  EXPECT_EQ(t.collided, 1);
  EXPECT_EQ(t.failed, 1);
  EXPECT_EQ(t.not_run, 1);
  EXPECT_EQ(t.exit_code, 3);
  b.runs.erase(b.runs.begin() + 3);
  EXPECT_EQ(batchTotals(b.runs).exit_code, 1);
  EXPECT_EQ(batchTotals({makeRun(0, "a", "ok", 0.0)}).exit_code, 0);
}

TEST(BatchJunit, CarriesEveryRunAndItsFailures) {
  const std::string x = junitXml(makeBatch());
  EXPECT_TRUE(contains(x, "tests=\"5\" failures=\"2\" errors=\"1\" skipped=\"1\"")) << x;
  EXPECT_TRUE(contains(x, "<failure message=\"expectation failed: max_ep = 0.2 (max 0.1)\" type=\"expectation\">")) << x;
  EXPECT_TRUE(contains(x, "&lt;body&gt; &amp; &apos;wall&apos;")) << x;
  EXPECT_TRUE(contains(x, "<error message=\"failed: integrator &quot;failed&quot;\xEF\xBF\xBD\"")) << x;
  EXPECT_TRUE(contains(x, "<skipped")) << x;
  for (const char* name : {"a", "b", "c", "d", "e"}) EXPECT_TRUE(contains(x, fmt::format("<testcase name=\"{}\"", name)));
  EXPECT_EQ(xmlEscape("a\x02<"), "a\xEF\xBF\xBD&lt;");
}

TEST(BatchBaseline, ChangedMetricsDriftUnchangedDoNot) {
  const BatchSummary b = makeBatch();
  TempDir tmp("morpheus_base");
  const fs::path f = tmp.path() / "base.json";
  std::ofstream(f) << baselineJson(b, Baseline{});
  const Baseline base = readBaseline(f.string());
  const std::vector<std::string> labels = {"a", "b", "c", "d", "e"};
  const BaselineComparison same = compareBaseline(base, b.runs, labels, {});
  EXPECT_TRUE(same.drifts.empty());
  EXPECT_EQ(same.as_baseline, (std::set<long>{1, 2, 3}));  // failing exactly as recorded
  std::vector<BatchRun> now = b.runs;
  now[0].metrics["max_ep"] = 0.01 * (1 + 0.5e-4);  // within rel 1e-4
  EXPECT_TRUE(compareBaseline(base, now, labels, {}).drifts.empty());
  now[0].metrics["max_ep"] = 0.0102;
  now[1].status = "ok";
  now[1].exit_code = 0;
  now[2].metrics["extra"] = 1.0;
  now[3].metrics.erase("max_psi");
  BaselineComparison c = compareBaseline(base, now, {"a", "b", "c", "d", "e", "f"}, {});
  ASSERT_EQ(c.drifts.size(), 3u);
  EXPECT_EQ(c.drifts[0].text(), "a: max_ep was 0.01, now 0.0102 (tolerance abs 1e-9 + rel 1e-4)");
  EXPECT_EQ(c.drifts[1].metric, "status");
  EXPECT_EQ(c.drifts[2].text(), "d: max_psi was 0.001, now absent");
  EXPECT_EQ(c.notes.size(), 1u);
  // A looser tolerance from the command line accepts the change.
  c = compareBaseline(base, {now[0]}, labels, {parseTolerance("max_ep=0,0.05")});
  EXPECT_TRUE(c.drifts.empty());
  // A run missing from the batch, one new to it.
  BatchRun extra = makeRun(5, "f", "ok", 0.0);
  c = compareBaseline(base, {extra}, {"a", "f"}, {});
  ASSERT_EQ(c.drifts.size(), 4u);  // f new; b, c, d, e missing (a is in the batch, another shard's)
  EXPECT_EQ(c.drifts[0].text(), "f: a new run, not in the baseline");
  EXPECT_THROW(parseTolerance("max_ep=1"), InputError);
  EXPECT_THROW(parseTolerance("max_ep=-1,0"), InputError);
}

TEST(BatchMerge, JoinsShardsInOrderAndRefusesMismatches) {
  const BatchSummary whole = makeBatch();
  std::vector<BatchSummary> shards(2, whole);
  for (long k = 0; k < 2; ++k) {
    shards[k].shard_k = k;
    shards[k].shard_n = 2;
    shards[k].runs.clear();
    for (std::size_t i : shardRuns(whole.runs.size(), k, 2)) shards[k].runs.push_back(whole.runs[i]);
  }
  const BatchSummary m = mergeShards({shards[1], shards[0]}, {"s1", "s0"});
  ASSERT_EQ(m.runs.size(), whole.runs.size());
  for (std::size_t i = 0; i < m.runs.size(); ++i) {
    EXPECT_EQ(m.runs[i].label(), whole.runs[i].label());
    EXPECT_EQ(m.runs[i].metrics, whole.runs[i].metrics);
  }
  auto message = [](const std::vector<BatchSummary>& s, const std::vector<std::string>& names) {
    try {
      mergeShards(s, names);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  BatchSummary other = shards[1];
  other.batch_id = "00000000000000bb";
  EXPECT_TRUE(contains(message({shards[0], other}, {"s0", "x"}), "shards of different batches")) << message({shards[0], other}, {"s0", "x"});
  EXPECT_TRUE(contains(message({shards[0], shards[0]}, {"s0", "t0"}), "shard 0/2 given twice: s0 and t0"));
  EXPECT_TRUE(contains(message({shards[0]}, {"s0"}), "missing shard(s) 1/2"));
  BatchSummary three = shards[1];
  three.shard_n = 3;
  EXPECT_TRUE(contains(message({shards[0], three}, {"s0", "x"}), "different shard counts"));
  BatchSummary short1 = shards[1];
  short1.runs.pop_back();
  EXPECT_TRUE(contains(message({shards[0], short1}, {"s0", "s1"}), "missing")) << message({shards[0], short1}, {"s0", "s1"});
}

// A summary read back is the summary written (merge works from batch.json files).
TEST(BatchSummary, JsonRoundTrip) {
  BatchSummary b = makeBatch();
  b.runs[0].sweep_index = 3;
  b.runs[0].params = sweepPoint(mixedSpec(2), 3);
  b.param_columns = {"controller.gains.kp", "scale:vehicle.mass"};
  TempDir tmp("morpheus_json");
  const fs::path f = tmp.path() / "batch.json";
  std::ofstream(f) << batchJson(b);
  const BatchSummary r = readBatchJson(f.string());
  EXPECT_EQ(batchCsv(r), batchCsv(b));
  EXPECT_EQ(batchJson(r), batchJson(b));
}
}  // namespace test_batch
