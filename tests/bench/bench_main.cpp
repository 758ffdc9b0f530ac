// Micro-benchmarks of the pieces of one simulation tick (Google Benchmark):
//   BM_Rhs                    the right-hand side at a hover state (default vehicle, non-ideal actuators)
//   BM_RhsReduced             the exact-actuator (13-state) right-hand side at the same state
//   BM_ControlTick            trajectory at(t) + geometric controller + allocation, away from gimbal lock
//   BM_ControlTickNearLock    the same rolled 90 degrees (thrust along +y_B): the weighted gimbal-lock path
//   BM_CsvRow                 CsvWriter::row of a 60-column row (formatting on the caller, the default)
//   BM_CsvRowWriterThread     the same with output.writer_thread (a copy into the writer's ring)
//   BM_IntegratorTick_*       Integrator::advance over one 1 ms tick, the command changing at every
//                             tick, from the hover state: CVODE Adams with exact actuators (the
//                             default; history kept), the same with Debian's vector kernels, the
//                             full 37-state Adams (restarted at every tick) with both, BDF, ARKODE
//                             ERK and RK4 (one step per tick)
// Every benchmark reports items_per_second (calls per second); the integrator ticks also report
// rhs_per_tick and sim_rtf (simulated seconds per wall second for the integration alone).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

#include "morpheus/model/actuator_flow.hpp"
#include "morpheus/control/allocation.hpp"
#include "morpheus/control/controller.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/integrate/integrator.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/control/trajectory.hpp"
#include "morpheus/model/vehicle.hpp"

namespace {

using namespace morpheus;

constexpr double kDt = 1e-3;  // s, the default 1 kHz control period

// Per-rotor hover speed of the default vehicle: 8 c_t W^2 = m g  (~606.5 rad/s).
double hoverSpeed(const Model& m) {
  return std::sqrt(m.mass * -m.g_W.z() / (kNumRotors * m.params.rotor.thrust_coefficient));
}

// Hover command with a small per-arm perturbation (index k selects the perturbation).
ActuatorCommand hoverCommand(const Model& m, int k) {
  const double w = hoverSpeed(m);
  ActuatorCommand u;
  for (int i = 0; i < kNumArms; ++i) {
    const double s = (k + i) % 2 == 0 ? 1.0 : -1.0;
    u.alpha[i] = 0.01 * s;
    u.beta[i] = -0.005 * s;
    u.omega[2 * i] = w * (1.0 + 1e-3 * s);
    u.omega[2 * i + 1] = w * (1.0 + 1e-3 * s);
  }
  return u;
}

// A realistic hover state: 1 m up, small attitude offset and rates, servos near zero, rotors
// spinning at about the hover speed (slightly off their commands so the lags are active).
StateVector hoverState(const Model& m) {
  StateVector x = StateVector::Zero();
  x.segment<3>(idx::kP) << 0.002, -0.001, 1.0;
  x.segment<3>(idx::kV) << 0.01, -0.005, 0.002;
  const Eigen::Quaterniond q =
      (Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.02, Eigen::Vector3d::UnitY()))
          .normalized();
  x[idx::kQ] = q.w();
  x[idx::kQ + 1] = q.x();
  x[idx::kQ + 2] = q.y();
  x[idx::kQ + 3] = q.z();
  x.segment<3>(idx::kW) << 0.02, -0.015, 0.01;
  const double w = hoverSpeed(m);
  for (int i = 0; i < kNumArms; ++i) {
    x[idx::kAlpha + i] = 0.004 * (i - 1.5);
    x[idx::kBeta + i] = -0.003 * (i - 1.5);
  }
  for (int j = 0; j < kNumRotors; ++j) x[idx::kOmega + j] = w * (1.0 + 2e-4 * (j % 3 - 1));
  return x;
}

// ---------------------------------------------------------------------------------------------
void BM_Rhs(benchmark::State& state) {
  const Model model{VehicleParams{}, /*ideal_actuators=*/false};
  const ActuatorCommand u = hoverCommand(model, 0);
  StateVector x = hoverState(model);
  StateVector xdot;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x.data());
    rhs(model, u, x.data(), xdot.data());
    benchmark::DoNotOptimize(xdot.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Rhs);

// The reduced (exact-actuator) right-hand side at the same state, mid-tick: actuators from the
// closed-form flow (two exponentials, angle addition) and the 13 body derivatives.
void BM_RhsReduced(benchmark::State& state) {
  const Model model{VehicleParams{}, false};
  const ActuatorCommand u = hoverCommand(model, 0);
  const StateVector x = hoverState(model);
  ActuatorFlow flow;
  flow.begin(model, u, x.data(), 0.0);
  double y[ridx::kSize], ydot[ridx::kSize];
  toReduced(model, x.data(), y);
  for (auto _ : state) {
    benchmark::DoNotOptimize(y);
    reducedRhs(model, flow, 0.5 * kDt, y, ydot);
    benchmark::DoNotOptimize(ydot);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RhsReduced);

// ---------------------------------------------------------------------------------------------
Pose makePose(double t, const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Pose pose;
  pose.t = t;
  pose.p_W = p;
  pose.R_WD = R;
  return pose;
}

Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

void setQuaternion(StateVector& x, const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  x[idx::kQ] = q.w();
  x[idx::kQ + 1] = q.x();
  x[idx::kQ + 2] = q.y();
  x[idx::kQ + 3] = q.z();
}

// One control tick: desired state from the trajectory, geometric control law, allocation with the
// previous command as the reference (as Simulation does). The state is held fixed; t advances
// over a 2 s window so that at(t) evaluates different points of the segment.
void controlTickLoop(benchmark::State& state, const Trajectory& traj, const StateVector& x, double t_begin,
                     double t_end, double expect_min_blend, double expect_max_blend) {
  const Model model{VehicleParams{}, false};
  const ControllerGains gains;
  const Allocator alloc(model, AllocatorConfig{});

  auto tick = [&](double t, const ActuatorCommand* prev) {
    const DesiredState d = traj.at(t);
    TrackingErrors e;
    const WrenchCommand wc = geometricControl(model, gains, x, d, &e);
    Vector6 w;
    w << wc.f_B, wc.tau_B;
    return alloc.allocate(w, x, prev);
  };

  AllocationResult res = tick(t_begin, nullptr);
  if (res.lock_blend < expect_min_blend || res.lock_blend > expect_max_blend) {
    state.SkipWithError(("unexpected lock_blend " + std::to_string(res.lock_blend)).c_str());
    return;
  }
  ActuatorCommand prev = res.cmd;
  const long n_window = static_cast<long>((t_end - t_begin) / kDt);
  long k = 0;
  for (auto _ : state) {
    const double t = t_begin + static_cast<double>(k) * kDt;
    res = tick(t, &prev);
    benchmark::DoNotOptimize(res);
    prev = res.cmd;
    if (++k == n_window) k = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["lock_blend"] = res.lock_blend;
}

void BM_ControlTick(benchmark::State& state) {
  // A rest-to-rest pose segment (translation and rotation, quintic): at(t) does the full work.
  Trajectory traj;
  traj.type = Trajectory::Type::kPoses;
  traj.poses = {makePose(0.0, {0, 0, 1}, rpy(0, 0, 0)), makePose(4.0, {0.5, 0.2, 1.3}, rpy(0.2, -0.1, 0.6))};
  StateVector x = hoverState(Model{VehicleParams{}});
  controlTickLoop(state, traj, x, 1.0, 3.0, 0.0, 0.0);
}
BENCHMARK(BM_ControlTick);

void BM_ControlTickNearLock(benchmark::State& state) {
  // Rolled 90 degrees: gravity compensation lies along +y_B (beta ~ -90 deg on every arm), and
  // the desired attitude is a 5 degree yaw about z_B away (scenarios/gimbal_lock.yaml), so the
  // allocation needs a yaw torque through the weighted (hybrid) path.
  const Eigen::Matrix3d R_roll = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Matrix3d R_des = R_roll * Eigen::AngleAxisd(5.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Trajectory traj;
  traj.type = Trajectory::Type::kSetpoints;
  traj.poses = {makePose(0.0, {0, 0, 1}, R_roll), makePose(1.0, {0, 0, 1}, R_des)};
  const Model model{VehicleParams{}};
  StateVector x = hoverState(model);
  setQuaternion(x, R_roll * Eigen::AngleAxisd(0.005, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  for (int i = 0; i < kNumArms; ++i) {
    x[idx::kAlpha + i] = 0.0;
    x[idx::kBeta + i] = -M_PI / 2 + 0.01;
  }
  controlTickLoop(state, traj, x, 1.0, 3.0, 1e-9, 1.0);
}
BENCHMARK(BM_ControlTickNearLock);

// ---------------------------------------------------------------------------------------------
// CSV rows: 60 columns (the geometric layout has 20 + 19 + 36 = 75; 60 is the brief's size) of
// full-precision doubles of the magnitudes a flight produces (times, positions, unit
// quaternions, rates, forces, angles, rotor speeds near 606 rad/s, 0/1 flags).
void csvRow(benchmark::State& state, bool background) {
  constexpr int kCols = 60;
  constexpr int kRowsPerFile = 200000;  // ~0.1-0.2 GB at most per file, then a fresh file
  char dir_template[] = "/tmp/morpheus_bench_XXXXXX";
  if (!mkdtemp(dir_template)) {
    state.SkipWithError("mkdtemp failed");
    return;
  }
  const std::string dir = dir_template;
  const std::string path = dir + "/trajectory.csv";
  std::vector<std::string> columns;
  for (int i = 0; i < kCols; ++i) columns.push_back("c" + std::to_string(i));

  constexpr int kRowSets = 64;
  std::mt19937_64 rng(42);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> rows(static_cast<std::size_t>(kRowSets) * kCols);
  for (int r = 0; r < kRowSets; ++r) {
    double* v = &rows[static_cast<std::size_t>(r) * kCols];
    v[0] = 0.01 * (r + 1);                                       // t
    for (int c = 1; c < 4; ++c) v[c] = 1e-3 * n01(rng) + (c == 3 ? 1.0 : 0.0);  // position
    for (int c = 4; c < 7; ++c) v[c] = 1e-2 * n01(rng);          // velocity
    const Eigen::Quaterniond q = Eigen::Quaterniond(1.0, 0.01 * n01(rng), 0.01 * n01(rng), 0.01 * n01(rng)).normalized();
    v[7] = q.w(); v[8] = q.x(); v[9] = q.y(); v[10] = q.z();
    for (int c = 11; c < 14; ++c) v[c] = 0.05 * n01(rng);        // rates
    for (int c = 14; c < 17; ++c) v[c] = (c == 16 ? 29.43 : 0.0) + 0.1 * n01(rng);  // force
    for (int c = 17; c < 20; ++c) v[c] = 1e-3 * n01(rng);        // torque
    for (int c = 20; c < 24; ++c) v[c] = 0.01 * n01(rng);        // errors, psi, theta
    v[24] = 0.0;                                                  // saturated flag
    v[25] = 0.0;                                                  // lock blend
    for (int c = 26; c < kCols; ++c) {                            // per-arm: angles, speeds, thrusts
      switch ((c - 26) % 4) {
        case 0: v[c] = 0.02 * n01(rng); break;
        case 1: v[c] = 606.5 + 0.5 * n01(rng); break;
        case 2: v[c] = 7.357 + 0.01 * n01(rng); break;
        default: v[c] = -0.01 * n01(rng); break;
      }
    }
  }

  auto writer = std::make_unique<CsvWriter>(path, columns, background);
  int in_file = 0, r = 0;
  for (auto _ : state) {
    writer->row(&rows[static_cast<std::size_t>(r) * kCols]);
    if (++r == kRowSets) r = 0;
    if (++in_file == kRowsPerFile) {  // bound the file size: start a new one (not timed)
      state.PauseTiming();
      writer->finish();
      writer = std::make_unique<CsvWriter>(path, columns, background);
      in_file = 0;
      state.ResumeTiming();
    }
  }
  writer->finish();
  state.SetItemsProcessed(state.iterations());
  std::remove(path.c_str());
  rmdir(dir.c_str());
}
// Synchronous writer (the default): the caller formats (formatShortest) and writes.
void BM_CsvRow(benchmark::State& state) { csvRow(state, false); }
// Background writer (output.writer_thread): row() copies the values into the ring; the writer
// thread formats them on another core (CPU time: the copy; wall time: bounded by the writer).
void BM_CsvRowWriterThread(benchmark::State& state) { csvRow(state, true); }
BENCHMARK(BM_CsvRow);
BENCHMARK(BM_CsvRowWriterThread);

// ---------------------------------------------------------------------------------------------
// One 1 ms integrator tick with a new command at every tick, so CVODE restarts at each: the
// hover command plus slow sinusoids (servo angles +-0.01 rad at 1 Hz, rotor speeds +-0.1 % at
// 2 Hz), sampled per tick and precomputed, i.e. a smoothly varying command like a closed loop's.
// The flight restarts from the hover state every 1000 ticks (one period of the command), so the
// state stays near hover however many iterations run; the restart is a 37-double copy.
void integratorTick(benchmark::State& state, IntegratorMethod method, int substeps, bool exact = true,
                    bool fast_ops = true) {
  const Model model{VehicleParams{}, false};
  IntegratorConfig cfg;
  cfg.method = method;
  cfg.substeps = substeps;
  cfg.exact_actuators = exact;
  cfg.fast_vector_ops = fast_ops;
  Integrator integ(model, cfg);
  constexpr long kTicksPerFlight = 1000;
  std::vector<ActuatorCommand> u(kTicksPerFlight);
  const double w_hover = hoverSpeed(model);
  for (long k = 0; k < kTicksPerFlight; ++k) {
    const double t = static_cast<double>(k) * kDt;
    for (int i = 0; i < kNumArms; ++i) {
      const double ph = 0.5 * M_PI * i;
      u[k].alpha[i] = 0.01 * std::sin(2 * M_PI * t + ph);
      u[k].beta[i] = -0.005 * std::cos(2 * M_PI * t + ph);
      u[k].omega[2 * i] = u[k].omega[2 * i + 1] = w_hover * (1.0 + 1e-3 * std::sin(4 * M_PI * t + ph));
    }
  }
  const StateVector x0 = hoverState(model);
  StateVector x = x0;
  long k = 0;
  for (auto _ : state) {
    const double t0 = static_cast<double>(k) * kDt, t1 = static_cast<double>(k + 1) * kDt;
    if (!integ.advance(t0, t1, u[k], x)) {
      state.SkipWithError(("integrator failed: " + integ.error()).c_str());
      break;
    }
    benchmark::DoNotOptimize(x.data());
    if (++k == kTicksPerFlight) {
      k = 0;
      x = x0;
    }
  }
  const IntegratorStats& s = integ.stats();
  state.SetItemsProcessed(state.iterations());
  if (s.ticks > 0) {
    state.counters["rhs_per_tick"] = static_cast<double>(s.rhs_evals) / static_cast<double>(s.ticks);
    if (method != IntegratorMethod::kRk4) {
      state.counters["restarts_per_tick"] = static_cast<double>(s.restarts) / static_cast<double>(s.ticks);
    }
  }
  state.counters["sim_rtf"] = benchmark::Counter(static_cast<double>(state.iterations()) * kDt, benchmark::Counter::kIsRate);
}

void BM_IntegratorTick_Adams(benchmark::State& state) { integratorTick(state, IntegratorMethod::kCvodeAdams, 10); }
void BM_IntegratorTick_AdamsDebianVectorOps(benchmark::State& state) {
  integratorTick(state, IntegratorMethod::kCvodeAdams, 10, true, false);
}
void BM_IntegratorTick_AdamsFullState(benchmark::State& state) {
  integratorTick(state, IntegratorMethod::kCvodeAdams, 10, false);
}
void BM_IntegratorTick_AdamsFullStateDebianVectorOps(benchmark::State& state) {
  integratorTick(state, IntegratorMethod::kCvodeAdams, 10, false, false);
}
void BM_IntegratorTick_Bdf(benchmark::State& state) { integratorTick(state, IntegratorMethod::kCvodeBdf, 10); }
void BM_IntegratorTick_ArkodeErk(benchmark::State& state) { integratorTick(state, IntegratorMethod::kArkodeErk, 10); }
void BM_IntegratorTick_Rk4(benchmark::State& state) { integratorTick(state, IntegratorMethod::kRk4, 1); }
BENCHMARK(BM_IntegratorTick_Adams);
BENCHMARK(BM_IntegratorTick_AdamsDebianVectorOps);
BENCHMARK(BM_IntegratorTick_AdamsFullState);
BENCHMARK(BM_IntegratorTick_AdamsFullStateDebianVectorOps);
BENCHMARK(BM_IntegratorTick_Bdf);
BENCHMARK(BM_IntegratorTick_ArkodeErk);
BENCHMARK(BM_IntegratorTick_Rk4);

}  // namespace
