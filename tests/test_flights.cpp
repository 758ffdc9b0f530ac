// The paper's three flights (issue 12, "Must show" 1-3), as a user runs them and tick by tick:
//  - each scenario through the command line with its defaults: exit 0, every expectation held,
//    and the summary's metrics within the thresholds (written here, independently of the
//    scenario files, so that a loosened `expect:` still fails);
//  - each flight stepped tick by tick in-process (Simulation), recomputing the per-tick metrics
//    from the state at every control tick; the CLI's summary must equal them, which shows that the
//    summary's metrics are taken at every control tick and not at the log rows only;
//  - the pipe: World::clearance at every control tick (between the log samples too) above zero,
//    the attitude range on edge, and the same path flown level ends in a collision (exit 1).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "morpheus/control/trajectory.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"

namespace fs = std::filesystem;
using namespace morpheus;

#include "cli_util.hpp"
namespace test_flights {  // the file's own names (the tests compile in unity batches)

using namespace morpheus::test;

namespace {

const std::string kExe = MORPHEUS_SIM_EXE;
const fs::path kScenarioDir = fs::path(MORPHEUS_SOURCE_DIR) / "scenarios";

// The thresholds (Must show 1-3).
constexpr double kMaxPsi = 0.0035;                  // water tower, whole flight
constexpr double kMinContactFraction = 0.95;        // water tower, contact phase
constexpr double kMaxCamErr = 0.017453292519943295; // corkscrew: 1 degree, rad


struct CliRun {
  int code = -1;
  std::string output;      // stdout and stderr
  nlohmann::json summary;  // summary.json (null when none was written)
  fs::path out;            // the output directory
};

// morpheus-sim SCENARIO --quiet --out DIR [--set ...]
CliRun runFlight(const std::string& scenario, const TempDir& tmp, const std::vector<std::string>& sets = {}) {
  CliRun r;
  r.out = tmp.path() / fs::path(scenario).stem();
  const fs::path log = tmp.path() / "cli_output.txt";
  std::string cmd = shellQuote(kExe) + " " + shellQuote((kScenarioDir / scenario).string()) + " --quiet --out " +
                    shellQuote(r.out.string());
  for (const auto& s : sets) cmd += " --set " + shellQuote(s);
  cmd += " >" + shellQuote(log.string()) + " 2>&1 </dev/null";
  const int status = std::system(cmd.c_str());
  if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.output = readFile(log);
  if (fs::exists(r.out / "summary.json")) r.summary = nlohmann::json::parse(readFile(r.out / "summary.json"));
  return r;
}

// Every expectation of the run held (and there was at least one).
void expectAllPassed(const CliRun& r) {
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_EQ(r.summary["status"], "ok") << r.output;
  ASSERT_FALSE(r.summary["expectations"].empty());
  for (const auto& e : r.summary["expectations"]) EXPECT_TRUE(e["pass"].get<bool>()) << e.dump();
}

// The expectation on `metric` as the run judged it (its window, bounds and value).
nlohmann::json expectation(const CliRun& r, const std::string& metric) {
  for (const auto& e : r.summary["expectations"]) {
    if (e["metric"] == metric) return e;
  }
  ADD_FAILURE() << "no expectation on " << metric;
  return nlohmann::json::object();
}

// A CSV column by name.
std::vector<double> csvColumn(const fs::path& file, const std::string& name) {
  std::istringstream in(readFile(file));
  std::string line, cell;
  std::getline(in, line);
  std::istringstream head(line);
  int col = -1;
  for (int i = 0; std::getline(head, cell, ','); ++i) {
    if (cell == name) col = i;
  }
  if (col < 0) throw std::runtime_error("no column " + name);
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    for (int i = 0; std::getline(row, cell, ','); ++i) {
      if (i == col) v.push_back(std::stod(cell));
    }
  }
  return v;
}

double maxOf(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }
double minOf(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

// Steps a scenario tick by tick as the run loop does (command, contact and camera samples at
// every tick), calling `visit` at every control tick t_0 .. t_N.
void stepFlight(const Scenario& s, const std::function<void(Simulation&)>& visit) {
  Simulation sim(s);
  const long n = s.numTicks();
  for (long k = 0;; ++k) {
    ASSERT_TRUE(sim.prepareTick()) << sim.failure();
    sim.sampleContact();
    sim.sampleCamera();
    visit(sim);
    if (k == n) break;
    ASSERT_TRUE(sim.integrateTick()) << sim.failure();
  }
}

// The angle (rad) between z_B and z_W: 0 level, pi/2 on edge.
double tilt(const StateVector& x) {
  const Eigen::Quaterniond q(x[idx::kQ], x[idx::kQ + 1], x[idx::kQ + 2], x[idx::kQ + 3]);
  const Eigen::Vector3d zB_W = q.normalized() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(zB_W.z(), -1.0, 1.0));
}

}  // namespace

// ---- Must show 1: the water tower ----------------------------------------------------------------

TEST(Flights, WaterTowerThroughCliAndTickByTick) {
  TempDir tmp;
  const CliRun r = runFlight("water_tower.yaml", tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  expectAllPassed(r);
  const nlohmann::json& m = r.summary["metrics"];
  const nlohmann::json contact = expectation(r, "contact_fraction"), fmin = expectation(r, "min_normal_force"),
                       fmax = expectation(r, "max_normal_force"), ep = expectation(r, "max_ep");
  EXPECT_LE(m["max_psi"].get<double>(), kMaxPsi);
  EXPECT_EQ(m["collisions"].get<double>(), 0.0);
  EXPECT_GE(contact["value"].get<double>(), kMinContactFraction);
  EXPECT_GT(expectation(r, "min_clearance")["value"].get<double>(), 0.0);

  // The same flight tick by tick: the contact phase is the pressing run of the trajectory, the
  // band the scenario's window; every metric recomputed at every control tick.
  const Scenario s = loadScenario((kScenarioDir / "water_tower.yaml").string());
  ASSERT_EQ(s.trajectory.press_runs.size(), 1u);
  const PressRun phase = s.trajectory.press_runs[0];
  EXPECT_EQ(contact["from"].get<double>(), phase.t0);
  EXPECT_EQ(contact["to"].get<double>(), phase.t1);
  const double band_from = fmin["from"], band_to = fmin["to"];
  EXPECT_GE(band_from, phase.t0 + phase.ramp);  // the band holds while the full force is commanded
  EXPECT_LE(band_to, phase.t1 - phase.ramp);
  double max_psi = 0, f_lo = INFINITY, f_hi = 0, max_ep = 0;
  long phase_ticks = 0, phase_contact = 0;
  stepFlight(s, [&](Simulation& sim) {
    const double t = sim.time();
    max_psi = std::max(max_psi, sim.errors().psi);
    const ContactSample& c = sim.contact();
    if (t >= phase.t0 && t <= phase.t1) {
      ++phase_ticks;
      phase_contact += c.in_contact ? 1 : 0;
    }
    if (t >= band_from && t <= band_to) {
      f_lo = std::min(f_lo, c.in_contact ? c.normal_force : 0.0);
      f_hi = std::max(f_hi, c.normal_force);
      max_ep = std::max(max_ep, sim.errors().e_p.norm());
    }
  });
  const double fraction = double(phase_contact) / double(phase_ticks);
  std::printf("water_tower: max Psi %.6f, contact fraction %.4f over [%g, %g] s, normal force %.3f..%.3f N "
              "over [%g, %g] s (commanded %g N), max e_p %.4f m in contact, min clearance %.4f m in contact\n",
              max_psi, fraction, phase.t0, phase.t1, f_lo, f_hi, band_from, band_to, phase.force, max_ep,
              expectation(r, "min_clearance")["value"].get<double>());
  EXPECT_LE(max_psi, kMaxPsi);
  EXPECT_GE(fraction, kMinContactFraction);
  EXPECT_GE(f_lo, fmin["min"].get<double>());
  EXPECT_LE(f_hi, fmax["max"].get<double>());
  EXPECT_LT(fmin["min"].get<double>(), phase.force);  // the band contains the commanded force
  EXPECT_GT(fmax["max"].get<double>(), phase.force);
  // The summary's metrics are these per-tick values (the same computation, so to rounding).
  EXPECT_NEAR(m["max_psi"].get<double>(), max_psi, 1e-12 * max_psi);
  EXPECT_NEAR(contact["value"].get<double>(), fraction, 1e-12);
  EXPECT_NEAR(fmin["value"].get<double>(), f_lo, 1e-12 * f_lo);
  EXPECT_NEAR(fmax["value"].get<double>(), f_hi, 1e-12 * f_hi);
  EXPECT_NEAR(ep["value"].get<double>(), max_ep, 1e-12 * max_ep);
  // ... and not the log rows': the CSV's largest Psi (100 Hz) is no larger than the ticks' one.
  EXPECT_LE(maxOf(csvColumn(r.out / "trajectory.csv", "psi")), max_psi);
}

// Pressed at 8 and 10 N on every pressing segment with the contact's moment fed forward
// (controller.contact_moment, docs/control.md "Pressing"): Psi within the paper's bound at every
// tick (the summary's max_psi is the per-tick maximum: WaterTowerThroughCliAndTickByTick), the
// contact kept (in contact at every tick of the band window, 95 % of the phase) and the force band
// and the sliding error bound of the 5 N file scaled by F / 5. At 10 N all of them hold; at 8 N the
// band's lower end is not reached (the dome's facets, docs/control.md), so it asserts contact only.
TEST(Flights, WaterTowerPressedAt8And10NewtonsWithTheContactMoment) {
  const int kPressing[] = {2, 3, 4, 5, 6, 7, 8};  // the segments with `press` in water_tower.yaml
  const Scenario s5 = loadScenario((kScenarioDir / "water_tower.yaml").string());
  for (const int i : kPressing) ASSERT_EQ(s5.trajectory.segments.at(i).press, 5.0) << i;
  for (const double F : {8.0, 10.0}) {
    SCOPED_TRACE(F);
    TempDir tmp;
    const double scale = F / 5.0;
    std::vector<std::string> sets = {"controller.contact_moment=true",
                                     "expect.min_normal_force.min=" + std::to_string(4.0 * scale),
                                     "expect.max_normal_force.max=" + std::to_string(6.0 * scale),
                                     "expect.max_ep.max=" + std::to_string(0.04 * scale)};
    for (const int i : kPressing) sets.push_back("trajectory.segments." + std::to_string(i) + ".press=" + std::to_string(F));
    const CliRun r = runFlight("water_tower.yaml", tmp, sets);
    ASSERT_TRUE(r.summary.is_object()) << r.output;
    // The flight ran to its end (at 8 N its only failed expectation is the band's lower end).
    EXPECT_TRUE(r.summary["status"] == "ok" || r.summary["status"] == "expectation_failed") << r.output;
    EXPECT_NEAR(r.summary["simulated_time"].get<double>(), s5.duration, 1e-9) << r.output;
    const nlohmann::json fmin = expectation(r, "min_normal_force"), fmax = expectation(r, "max_normal_force");
    const double psi = r.summary["metrics"]["max_psi"].get<double>();
    std::printf("water_tower at %g N, contact moment fed forward: max Psi %.6f, contact fraction %.4f, normal force "
                "%.3f..%.3f N, max e_p %.4f m, min clearance %.4f m\n",
                F, psi, expectation(r, "contact_fraction")["value"].get<double>(), fmin["value"].get<double>(),
                fmax["value"].get<double>(), expectation(r, "max_ep")["value"].get<double>(),
                expectation(r, "min_clearance")["value"].get<double>());
    EXPECT_LE(psi, kMaxPsi);
    EXPECT_NEAR(fmin["min"].get<double>(), 0.8 * F, 1e-6);  // the --set reached the expectations
    EXPECT_GE(expectation(r, "contact_fraction")["value"].get<double>(), kMinContactFraction);
    EXPECT_GT(fmin["value"].get<double>(), 0.0);  // in contact at every tick of [7, 41] s
    for (const char* metric : {"max_psi", "collisions", "min_clearance", "contact_fraction", "max_normal_force",
                               "max_ep"}) {
      EXPECT_TRUE(expectation(r, metric)["pass"].get<bool>()) << metric;
    }
    if (F == 10.0) {
      EXPECT_EQ(r.code, 0) << r.output;
      EXPECT_EQ(r.summary["status"], "ok");
      EXPECT_TRUE(fmin["pass"].get<bool>());
    }
  }
}

// ---- Must show 2: the pipe -------------------------------------------------------------------------

TEST(Flights, PipeClearsEveryPartAtEveryTick) {
  TempDir tmp;
  const CliRun r = runFlight("pipe.yaml", tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  expectAllPassed(r);
  const double log_min = r.summary["metrics"]["min_clearance"];
  EXPECT_GT(log_min, 0.0);
  EXPECT_GT(minOf(csvColumn(r.out / "trajectory.csv", "clearance")), 0.0);  // every log sample

  // Between the samples: World::clearance at every control tick (every part; no tool).
  const Scenario s = loadScenario((kScenarioDir / "pipe.yaml").string());
  double min_clear = INFINITY, t_min = 0, max_tilt = 0, max_tilt_shaft = 0, min_tilt_shaft = INFINITY;
  int part_min = -1;
  long collisions = 0;
  stepFlight(s, [&](Simulation& sim) {
    sim.sampleClearance();
    const ClearanceResult& c = sim.clearance();
    if (c.distance < min_clear) {
      min_clear = c.distance;
      part_min = c.part;
      t_min = sim.time();
    }
    collisions += c.collision ? 1 : 0;
    const double a = tilt(sim.state());
    max_tilt = std::max(max_tilt, a);
    if (sim.state()[idx::kP + 2] > 0.7 && sim.state()[idx::kP + 2] < 3.3) {  // any part inside the shaft
      max_tilt_shaft = std::max(max_tilt_shaft, a);
      min_tilt_shaft = std::min(min_tilt_shaft, a);
    }
  });
  std::printf("pipe: min clearance %.4f m at every tick (%s at t = %g s), %.4f m at the log samples; tilt of z_B "
              "0 .. %.2f deg, %.2f .. %.2f deg in the shaft\n",
              min_clear, vehiclePartName(part_min), t_min, log_min, max_tilt * 180 / M_PI,
              min_tilt_shaft * 180 / M_PI, max_tilt_shaft * 180 / M_PI);
  EXPECT_GT(min_clear, 0.0);
  EXPECT_EQ(collisions, 0);
  EXPECT_LE(min_clear, log_min);  // the ticks include the samples
  // On edge in the shaft: z_B within a few degrees of horizontal (the shaft leaves 0.115 m per
  // side of the 0.22 m the vehicle is deep on edge).
  EXPECT_GT(min_tilt_shaft, 80.0 * M_PI / 180);
  EXPECT_LT(max_tilt_shaft, 100.0 * M_PI / 180);
}

TEST(Flights, PipeFlownLevelCollides) {
  TempDir tmp;
  // The pitch segment's target attitude overridden to level: the rest of the path is unchanged.
  const CliRun r = runFlight("pipe.yaml", tmp, {"trajectory.segments.1.attitude.rpy=[0, 0, 0]"});
  EXPECT_EQ(r.code, 1) << r.output;
  ASSERT_TRUE(r.summary.is_object()) << r.output;
  EXPECT_EQ(r.summary["status"], "collision");
  ASSERT_FALSE(r.summary["collisions"].empty());
  EXPECT_EQ(r.summary["collisions"][0]["object"], "conduit");
  EXPECT_NE(r.output.find("touches world object 'conduit'"), std::string::npos) << r.output;
}

// ---- Must show 3: the corkscrew --------------------------------------------------------------------

TEST(Flights, CorkscrewCameraLockedAtEveryTick) {
  TempDir tmp;
  const CliRun r = runFlight("corkscrew.yaml", tmp);
  ASSERT_EQ(r.code, 0) << r.output;
  expectAllPassed(r);
  const nlohmann::json& m = r.summary["metrics"];
  EXPECT_LE(m["max_cam_err"].get<double>(), kMaxCamErr);
  EXPECT_EQ(m["in_view_fraction"].get<double>(), 1.0);

  const Scenario s = loadScenario((kScenarioDir / "corkscrew.yaml").string());
  double max_err = 0, turned = 0, last_angle = NAN;
  long out_of_view = 0;
  stepFlight(s, [&](Simulation& sim) {
    max_err = std::max(max_err, sim.camera().cam_err);
    out_of_view += sim.camera().in_view ? 0 : 1;
    // The angle swept about the post's axis (z through the origin).
    const double a = std::atan2(sim.state()[idx::kP + 1], sim.state()[idx::kP]);
    if (!std::isnan(last_angle)) turned += std::remainder(a - last_angle, 2 * M_PI);
    last_angle = a;
  });
  std::printf("corkscrew: max cam_err %.5f rad (%.3f deg) at every tick, %ld ticks out of view, %.3f turns\n",
              max_err, max_err * 180 / M_PI, out_of_view, turned / (2 * M_PI));
  EXPECT_LE(max_err, kMaxCamErr);
  EXPECT_EQ(out_of_view, 0);
  // At least two turns, as written (a helix segment) and as flown (to the tracking error).
  double helix_turns = 0;
  for (const Segment& seg : s.trajectory.segments) {
    if (seg.position.kind == PositionSegment::Kind::kHelix) helix_turns += std::abs(seg.position.helix.turns);
  }
  EXPECT_GE(helix_turns, 2.0);
  EXPECT_GE(std::abs(turned) / (2 * M_PI), 2.0 - 1e-3);
  EXPECT_NEAR(m["max_cam_err"].get<double>(), max_err, 1e-12 * max_err);
  EXPECT_LE(maxOf(csvColumn(r.out / "trajectory.csv", "cam_err")), max_err);
}
}  // namespace test_flights
