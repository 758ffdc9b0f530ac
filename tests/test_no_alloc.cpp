// The per-tick path (controller, allocation, IK, integration with CVODE/ARKODE/RK4, the open-loop
// schedule and CSV logging) does not touch the heap. malloc/calloc/realloc are interposed for this
// executable (operator new calls malloc), counting calls while `g_counting` is set.
#include <gtest/gtest.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "morpheus/export/recorder.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/run.hpp"
#include "morpheus/sim/simulation.hpp"

#include "alloc_counter.hpp"

using namespace morpheus;

namespace {

const std::string kScenarios = std::string(MORPHEUS_SOURCE_DIR) + "/scenarios/";

// Ticks in which a servo arrived at an end of its range (a hard-stop impact; observe()).
struct StopImpacts {
  long count = 0;
  bool at_stop[8] = {};
  void observe(const Scenario& s, const StateVector& x) {
    const ServoParams& sp = s.vehicle.servo;
    for (int k = 0; k < 8; ++k) {
      const double a = x[idx::kAlpha + k];
      const bool now = k < 4 ? (a == sp.alpha_min || a == sp.alpha_max) : (a == sp.beta_min || a == sp.beta_max);
      if (now && !at_stop[k]) ++count;
      at_stop[k] = now;
    }
  }
};

// Allocations made by `ticks` control ticks after `warmup` ticks, with a CSV row logged every
// tick, and the run's stop flag installed (and clear) as the command line installs it.
long allocationsPerRun(const Scenario& s, long ticks, bool writer_thread = false, long warmup = 100,
                       StopImpacts* impacts = nullptr) {
  Simulation sim(s);
  static volatile std::sig_atomic_t stop_flag = 0;
  sim.setStopFlag(&stop_flag);
  // One file per process and call: ctest runs this executable's tests as parallel processes.
  static int call = 0;
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("morpheus_noalloc_" + std::to_string(::getpid()) + "_" + std::to_string(++call) + ".csv"))
                               .string();
  CsvWriter csv(path, csvColumns(s), writer_thread);
  std::vector<double> row(csv.numColumns(), 0.0);
  auto tick = [&] {
    EXPECT_TRUE(sim.prepareTick());
    row[0] = sim.time();
    for (int k = 0; k < 13; ++k) row[1 + k] = sim.state()[k];
    csv.row(row.data());
    EXPECT_TRUE(sim.integrateTick());
    if (impacts) impacts->observe(s, sim.state());
  };
  // Warm-up: the checks above allocate nothing either, but fmt and the CSV buffer reach their
  // steady size here.
  for (long k = 0; k < warmup; ++k) tick();
  if (impacts) impacts->count = 0;
  g_allocations = 0;
  g_counting = true;
  for (long k = 0; k < ticks; ++k) tick();
  g_counting = false;
  csv.finish();
  std::remove(path.c_str());
  return g_allocations.load();
}

}  // namespace

TEST(NoAllocation, CountingHookSeesAllocations) {
  // The test would be vacuous if the hook did not see allocations.
  g_allocations = 0;
  g_counting = true;
  auto* v = new std::vector<double>(1000);
  g_counting = false;
  delete v;
  EXPECT_GE(g_allocations.load(), 1);
}

TEST(NoAllocation, ClosedLoopTicks) {
  for (const char* method : {"cvode_adams", "cvode_bdf", "arkode_erk", "rk4"}) {
    // A converging flight, so that commands change at every tick (CVODE restarts each tick).
    const Scenario s = loadScenario(kScenarios + "pose_steps.yaml", {std::string("integrator.method=") + method});
    EXPECT_EQ(allocationsPerRun(s, 2000), 0) << method;
  }
  const Scenario lock = loadScenario(kScenarios + "gimbal_lock.yaml", {"duration=5"});
  EXPECT_EQ(allocationsPerRun(lock, 3000), 0) << "gimbal lock (weighted allocation)";
  // Upside down: the seam's constrained allocation (active-set enumeration, fixed-size solves) at
  // every tick, and a one-arm transit (pitching from 1.5 to 3.1 rad brings every arm to
  // alpha = -pi together; one of them then crosses to +pi with its rotors off).
  const Scenario inverted = loadScenario(kScenarios + "inverted_hover.yaml");
  EXPECT_EQ(allocationsPerRun(inverted, 3000), 0) << "inverted hover (side constraints)";
  const Scenario pitched = loadScenario(
      kScenarios + "inverted_hover.yaml",
      {"initial_state.rpy=[0, 1.5, 0]", "trajectory.points=[{t: 0, position: [0, 0, 1], rpy: [0, 3.1, 0]}]"});
  Simulation probe(pitched);
  long transit_ticks = 0;
  for (long k = 0; k < 3100; ++k) {
    ASSERT_TRUE(probe.prepareTick());
    transit_ticks += probe.allocation().transit_arm >= 0;
    ASSERT_TRUE(probe.integrateTick());
  }
  ASSERT_GT(transit_ticks, 100);  // the counted ticks below include a transit
  EXPECT_EQ(allocationsPerRun(pitched, 3000), 0) << "pitched upside down (a transit)";
  // The full 37-state path (CVODE restarted at every tick), and the CSV writer thread (counted in
  // both threads: the hook is process-wide).
  for (const char* method : {"cvode_adams", "cvode_bdf", "arkode_erk"}) {
    const Scenario full = loadScenario(kScenarios + "pose_steps.yaml",
                                       {std::string("integrator.method=") + method, "integrator.exact_actuators=false"});
    EXPECT_EQ(allocationsPerRun(full, 2000), 0) << method << ", full state";
  }
  const Scenario s = loadScenario(kScenarios + "pose_steps.yaml");
  EXPECT_EQ(allocationsPerRun(s, 20000, true), 0) << "writer thread";
}

TEST(NoAllocation, WindyTicks) {
  // Mean wind, turbulence drawn at every tick and a gust over the counted ticks, with the body drag
  // in both right-hand sides (the exact-actuator one and the full state) and in RK4.
  for (const char* method : {"cvode_adams", "arkode_erk", "rk4"}) {
    const Scenario s = loadScenario(kScenarios + "gusty_hover.yaml",
                                    {std::string("integrator.method=") + method, "duration=5",
                                     "environment.wind.gusts=[{t: 0.5, amplitude: [0, 3, 0], duration: 1.0}]"});
    EXPECT_EQ(allocationsPerRun(s, 2000), 0) << method;
  }
  const Scenario full = loadScenario(kScenarios + "gusty_hover.yaml", {"integrator.exact_actuators=false", "duration=5"});
  EXPECT_EQ(allocationsPerRun(full, 2000), 0) << "full state";
}

TEST(NoAllocation, OpenLoopTicks) {
  const Scenario s = loadScenario(kScenarios + "open_loop_manoeuvre.yaml");
  EXPECT_EQ(allocationsPerRun(s, 5000), 0);
}

TEST(NoAllocation, SecondOrderServoHardStops) {
  // The flip with second-order servos: the alpha servos leave their stops at about 1.71 s, the
  // beta servos hit theirs (impact events) at about 1.78-1.81 s; the counted window covers both,
  // so the event location (CVODE, ARKODE) and the projection (RK4) run while counting.
  for (const char* method : {"cvode_adams", "cvode_bdf", "arkode_erk", "rk4"}) {
    const Scenario s = loadScenario(kScenarios + "flip.yaml", {"vehicle.servo.response=second_order",
                                                                std::string("integrator.method=") + method});
    StopImpacts impacts;
    EXPECT_EQ(allocationsPerRun(s, 400, false, 1650, &impacts), 0) << method;
    EXPECT_GE(impacts.count, 1) << method << ": no hard-stop impact in the counted ticks (test vacuous)";
  }
}

TEST(NoAllocation, IdealActuatorTicks) {
  // Ideal actuators: the command snapped into the state and the momentum exchange at every tick.
  for (const char* method : {"cvode_adams", "arkode_erk", "rk4"}) {
    const Scenario s =
        loadScenario(kScenarios + "flip.yaml", {"actuators.ideal=true", std::string("integrator.method=") + method});
    EXPECT_EQ(allocationsPerRun(s, 2000), 0) << method;
  }
}

namespace {

// What the world ticks saw while counting (so that the test is not vacuous).
struct WorldSeen {
  long contact_ticks = 0, in_view_ticks = 0, collision_samples = 0;
};

// As allocationsPerRun, with the world's samples of the run loop at every tick: the contact
// (integrator patch refreshes through FCL, contact events), the camera, the per-tick collision
// check (CollisionWatch: bounds, sweeps, collision records) and the clearance (FCL distance queries).
long worldAllocationsPerRun(const Scenario& s, long ticks, long warmup, WorldSeen& seen) {
  Simulation sim(s);
  auto tick = [&](bool count_seen) {
    EXPECT_TRUE(sim.prepareTick());
    sim.sampleContact();
    sim.sampleCamera();
    sim.watchCollisions();  // the per-tick collision check (sweeps between ticks included)
    sim.sampleClearance();
    if (count_seen) {
      seen.contact_ticks += sim.contact().in_contact;
      seen.in_view_ticks += sim.camera().in_view;
      seen.collision_samples += sim.clearance().collision;
    }
    EXPECT_TRUE(sim.integrateTick());
  };
  for (long k = 0; k < warmup; ++k) tick(false);
  g_allocations = 0;
  g_counting = true;
  for (long k = 0; k < ticks; ++k) tick(true);
  g_counting = false;
  return g_allocations.load();
}

}  // namespace

TEST(NoAllocation, WorldContactAndCameraTicks) {
  // The press: onset at about 5.6 s, the push from 8 s; counted from 5 s to 9 s (onset included).
  for (const char* method : {"cvode_adams", "rk4"}) {
    // rk4 with the contact's moment fed forward too (controller.contact_moment).
    const Scenario s = loadScenario(kScenarios + "wall_press.yaml",
                                    {"vehicle.camera.enabled=true", "camera={target: [3.0, 0.2, 1.1]}",
                                     std::string("integrator.method=") + method,
                                     std::string("controller.contact_moment=") + (method[0] == 'r' ? "true" : "false")});
    WorldSeen seen;
    EXPECT_EQ(worldAllocationsPerRun(s, 4000, 5000, seen), 0) << method;
    EXPECT_GT(seen.contact_ticks, 1000) << method << ": no contact in the counted ticks (test vacuous)";
    EXPECT_GT(seen.in_view_ticks, 1000) << method;
  }
  // Through a collision (recorded, the run going on): the conduit's shaft.
  const Scenario c = loadScenario(kScenarios + "conduit_collision.yaml", {"world.stop_on_collision=false", "expect.status=ok"});
  WorldSeen seen;
  EXPECT_EQ(worldAllocationsPerRun(c, 4000, 4000, seen), 0);
  EXPECT_GT(seen.collision_samples, 0) << "no collision in the counted ticks (test vacuous)";
}

// The stepping API (sim/run.hpp): a tick of Run::step with the scenario's command, with a
// caller's wrench (allocated) and with a caller's actuator commands, rows recorded in memory
// (reserved for the whole run at the start), allocates nothing.
TEST(NoAllocation, StepperTicks) {
  const Scenario s = loadScenario(kScenarios + "hover.yaml", {"duration=3", "output.log_rate=1000"});
  std::vector<double> rows;
  RunOptions opt;
  opt.rows = &rows;
  morpheus::Run run(s, opt);  // qualified: a TEST body sees testing::Test::Run
  WrenchCommand w;
  w.f_B.z() = s.vehicle.mass * 9.81;
  for (int k = 0; k < 100; ++k) run.step();
  const ActuatorCommand cmd = run.simulation().command();
  auto count = [&](auto&& step) {
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 500; ++k) step();
    g_counting = false;
    return g_allocations.load();
  };
  EXPECT_EQ(count([&] { EXPECT_TRUE(run.step()); }), 0) << "own controller";
  EXPECT_EQ(count([&] { EXPECT_TRUE(run.step(w)); }), 0) << "wrench";
  EXPECT_EQ(count([&] { EXPECT_TRUE(run.step(cmd)); }), 0) << "actuators";
  EXPECT_EQ(rows.size(), 1600 * csvColumns(s).size());  // ticks 0..1599, a row each
}

// Every sensor sampled at every tick (their rings, filters and the sensor_NAME.csv writers), through
// the stepping API with an output directory: no allocation per sample.
TEST(NoAllocation, SensorTicks) {
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("morpheus_noalloc_sensors_" + std::to_string(::getpid())))
                              .string();
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/s.yaml";
  {
    std::FILE* f = std::fopen(file.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f,
                 "name: s\nduration: 3.0\nvehicle:\n  file: %s/scenarios/vehicles/morpheus.yaml\n  tool: {enabled: true}\n"
                 "initial_state:\n  position: [0.0, 0.0, 1.0]\ncontroller:\n  type: geometric\n  rate: 1000\n"
                 "  gains: {kp: 12.0, kv: 8.0, kR: 1.5, kw: 0.5}\ntrajectory:\n  type: setpoints\n  points:\n"
                 "    - {t: 0.0, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}\n"
                 "sensors:\n  imu: {rate: 1000, position: [0.05, 0, 0], filter_cutoff: 100,"
                 " accelerometer: {noise_density: 0.002, bias_random_walk: 0.001, range: 100, resolution: 0.001}}\n"
                 "  magnetometer: {rate: 1000, noise: 1.0e-7}\n  barometer: {rate: 1000, noise: 1, drift: 0.1}\n"
                 "  gnss: {rate: 1000, latency: 0.05, position_sigma: [1, 1, 1], outage_probability: 0.1}\n"
                 "  mocap: {rate: 1000, latency: 0.003, attitude_noise: 0.01, dropout_probability: 0.1}\n"
                 "  force_torque: {rate: 1000, force_noise: 0.1}\n  encoders: {rate: 1000, resolution: 0.001}\n"
                 "  rotor_speed: {rate: 1000, noise: 1}\n",
                 MORPHEUS_SOURCE_DIR);
    std::fclose(f);
  }
  const Scenario s = loadScenario(file);
  RunOptions opt;
  opt.out_dir = dir;
  {
    morpheus::Run run(s, opt);
    for (int k = 0; k < 100; ++k) run.step();
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 1000; ++k) EXPECT_TRUE(run.step());
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_EQ(run.simulation().sensors()->fresh(), 0xFFu) << "every sensor sampled at every tick";
    run.finish();
  }
  std::filesystem::remove_all(dir);
}

// The trajectory export's per-tick hook (export/recorder.hpp): every sample of a whole run goes
// into the buffer reserved at construction, the last tick included, without touching the heap.
TEST(NoAllocation, ExportRecorderSamplesWholeRun) {
  Scenario s = loadScenario(kScenarios + "hover.yaml", {"output.export=true", "output.export_rate=100", "duration=1.003"});
  Simulation sim(s);
  FlightRecorder rec(s);
  const long n = s.numTicks();
  g_allocations = 0;
  g_counting = true;
  for (long k = 0;; ++k) {
    ASSERT_TRUE(sim.prepareTick());
    rec.atTick(k, k == n, sim.time(), sim.state());
    if (k == n) break;
    ASSERT_TRUE(sim.integrateTick());
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  // 0, 0.01, ..., 1.0 and the last tick 1.003: every multiple of 10 ticks and the end, once each.
  ASSERT_EQ(rec.samples().size(), 102u);
  EXPECT_EQ(rec.samples().back().t, 1.003);
  EXPECT_EQ(rec.samples()[100].t, 1.0);
}

// Faulted runs (docs/faults.md): the ticks at which faults reach the plant, at which the
// controller learns of them (the allocation re-derived in fixed-size storage), and the faulted
// ticks after them, with the cone refinement (a stuck beta) and the degraded mode (two arms).
TEST(NoAllocation, FaultedTicks) {
  for (const char* f : {"fault_rotor.yaml", "fault_arm_loss.yaml", "fault_stuck_servo.yaml", "fault_two_arms.yaml"}) {
    const Scenario s = loadScenario(kScenarios + f);
    const long ticks = s.numTicks() - 100;  // every fault lies after the warm-up
    EXPECT_EQ(allocationsPerRun(s, ticks), 0) << f;
  }
  const Scenario stuck = loadScenario(kScenarios + "fault_stuck_servo.yaml", {"vehicle.servo.response=second_order"});
  EXPECT_EQ(allocationsPerRun(stuck, 3000), 0);
  // A stuck alpha alone: the nominal allocation holding the arm (AlphaHolds).
  const Scenario alpha = loadScenario(kScenarios + "fault_stuck_servo.yaml",
                                      {"faults.events.0.servo=alpha", "faults.events.0.angle=2.5"});
  EXPECT_EQ(allocationsPerRun(alpha, alpha.numTicks() - 100), 0);
}
