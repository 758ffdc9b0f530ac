// morpheus_floor: the cost floor of a closed-loop flight, side by side with the simulator.
//
// For each scenario given (closed loop, geometric controller), runs in one process, interleaved
// (one run of each configuration per repetition, so that a host's drifting speed hits all alike):
//   floor      a bare loop: trajectory -> geometric controller -> pseudo-inverse allocation
//              (t = N w) -> per-arm IK (alpha = atan2(t_x, t_z), beta = -asin(t_y / |t|),
//              Omega = sqrt(|t| / (2 c_t))) -> one hand-written RK4 step per tick on the same
//              right-hand side (morpheus::rhs). No logging, no checks, no metrics, no gimbal-lock
//              handling, no saturation: what any simulator of this model has to do per tick.
//   rk4        the simulator's own run loop (runScenario) with integrator.method = rk4,
//              substeps = 1: the same integration plus everything around it (allocation with
//              gimbal-lock handling and saturation, failure checks, metrics, CSV at the
//              scenario's log rate, summary.json).
//   default    runScenario with the scenario's own integrator settings (CVODE Adams by default).
// and, for rk4 and default, the run with its CSV formatted inline (output.writer_thread =
// false), without its CSV (output.csv = false) and with output.writer_thread = true. It prints each configuration's real-time factor (median of
// --repeat runs), rk4 / floor, and the CSV's cost: the median over repetitions of
// t_with_csv / t_without - 1, inline and with the writer thread.
//
//   build/tests/bench/morpheus_floor scenarios/hover.yaml scenarios/flip.yaml scenarios/pose_steps.yaml
//   build/tests/bench/morpheus_floor --repeat 9 --duration 60 scenarios/pose_steps.yaml
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "morpheus/control/allocation.hpp"
#include "morpheus/control/controller.hpp"
#include "morpheus/model/dynamics.hpp"
#include "morpheus/scenario/scenario.hpp"
#include "morpheus/sim/simulation.hpp"

using namespace morpheus;
namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The bare loop; returns the real-time factor and the final position (to show it flew).
double floorRun(const Scenario& s, Eigen::Vector3d& p_final) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Model model(s.vehicle, s.ideal_actuators, s.gravity_W);
  const Allocator alloc(model, s.allocator);  // only for N (built once)
  const Matrix12x6 N = alloc.N();
  const double ct = model.params.rotor.thrust_coefficient;
  const double dt = 1.0 / s.control_rate;
  const long n = s.numTicks();
  StateVector x = initialState(s);
  ActuatorCommand u;
  StateVector k1, k2, k3, k4, tmp;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const DesiredState d = s.trajectory.at(t);
    const WrenchCommand w = geometricControl(model, s.gains, x, d, nullptr);
    Vector6 wd;
    wd << w.f_B, w.tau_B;
    const Vector12 tv = N * wd;
    for (int i = 0; i < kNumArms; ++i) {
      const Eigen::Vector3d ti = tv.segment<3>(3 * i);
      const double mag = ti.norm();
      u.alpha[i] = std::atan2(ti.x(), ti.z());
      u.beta[i] = mag > 0.0 ? -std::asin(ti.y() / mag) : 0.0;
      u.omega[2 * i] = u.omega[2 * i + 1] = std::sqrt(mag / (2.0 * ct));
    }
    if (k == 0) setActuatorsToCommand(u, x);
    rhs(model, u, x.data(), k1.data());
    tmp = x + 0.5 * dt * k1;
    rhs(model, u, tmp.data(), k2.data());
    tmp = x + 0.5 * dt * k2;
    rhs(model, u, tmp.data(), k3.data());
    tmp = x + dt * k3;
    rhs(model, u, tmp.data(), k4.data());
    x += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    x.segment<4>(idx::kQ).normalize();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  p_final = x.segment<3>(idx::kP);
  return s.duration / wall;
}

// One run in a fresh output directory (as a user's run into a new directory: replacing the files
// of a previous run costs the file system extra work), removed afterwards.
double simulatorRun(const Scenario& s, const fs::path& out) {
  static long run_id = 0;
  const fs::path dir = out / std::to_string(++run_id);
  fs::create_directory(dir);
  RunOptions opt;
  opt.out_dir = dir.string();
  const RunResult r = runScenario(s, opt);
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (r.exit_code == 3) {
    std::fprintf(stderr, "%s: simulation failed: %s\n", s.name.c_str(), r.message.c_str());
    std::exit(1);
  }
  return r.real_time_factor;
}

}  // namespace

struct Config {
  const char* name;
  bool csv, writer_thread;
};

int main(int argc, char** argv) {
  int repeat = 3;
  double duration = 0.0;
  std::vector<std::string> files;
  const char* usage = "usage: morpheus_floor [--repeat N] [--duration S] SCENARIO.yaml...\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--repeat" && i + 1 < argc) {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--duration" && i + 1 < argc) {
      duration = std::atof(argv[++i]);
      if (!(duration > 0.0)) {
        std::fprintf(stderr, "--duration: expected a positive number of seconds\n");
        return 2;
      }
    } else if (a == "-h" || a == "--help") {
      std::printf("%s", usage);
      return 0;
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "%s", usage);
    return 2;
  }
  char tmpl[] = "/tmp/morpheus_floor_XXXXXX";
  if (!mkdtemp(tmpl)) return 2;
  const fs::path out = tmpl;
  std::printf("real-time factors, median of %d interleaved runs; CSV cost = median of t_csv / t_no_csv - 1\n", repeat);
  std::printf("%-12s %8s %8s %9s %10s %10s %10s %9s %10s %10s %10s\n", "scenario", "floor", "rk4", "rk4/floor",
              "rk4 noCSV", "CSV inl", "CSV thr", "default", "def noCSV", "CSV inl", "CSV thr");
  const Config configs[3] = {{"csv", true, false}, {"no csv", false, false}, {"thread", true, true}};
  for (const std::string& f : files) {
    Scenario s;
    try {
      s = loadScenario(f, {});
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 2;
    }
    if (s.mode != Scenario::ControlMode::kGeometric) {
      std::fprintf(stderr, "%s: not a closed-loop scenario\n", f.c_str());
      return 2;
    }
    if (duration > 0.0) s.duration = duration;
    Scenario rk4 = s;
    rk4.integrator.method = IntegratorMethod::kRk4;
    rk4.integrator.substeps = 1;
    std::vector<double> fl;
    std::vector<double> rtf[2][3];   // [rk4, default][config]
    std::vector<double> cost[2][2];  // [rk4, default][inline, thread]
    Eigen::Vector3d p;
    for (int k = 0; k < repeat; ++k) {
      fl.push_back(floorRun(s, p));
      for (int m = 0; m < 2; ++m) {
        double r[3];
        for (int c = 0; c < 3; ++c) {
          Scenario run = m == 0 ? rk4 : s;
          run.output.csv = configs[c].csv;
          run.output.writer_thread =
              configs[c].writer_thread ? OutputConfig::WriterThread::kOn : OutputConfig::WriterThread::kOff;
          r[c] = simulatorRun(run, out);
          rtf[m][c].push_back(r[c]);
        }
        cost[m][0].push_back(r[1] / r[0] - 1.0);  // t_csv / t_no_csv = rtf_no_csv / rtf_csv
        cost[m][1].push_back(r[1] / r[2] - 1.0);
      }
    }
    const double f_m = median(fl), r_m = median(rtf[0][0]);
    std::printf("%-12s %7.0fx %7.0fx %8.0f%% %9.0fx %9.1f%% %9.1f%% %8.0fx %9.0fx %9.1f%% %9.1f%%\n", s.name.c_str(), f_m,
                r_m, 100.0 * r_m / f_m, median(rtf[0][1]), 100.0 * median(cost[0][0]), 100.0 * median(cost[0][1]),
                median(rtf[1][0]), median(rtf[1][1]), 100.0 * median(cost[1][0]), 100.0 * median(cost[1][1]));
    std::printf("%-12s (floor final p_W = [%.3f, %.3f, %.3f] m, %.0f s flights)\n", "", p.x(), p.y(), p.z(), s.duration);
  }
  std::error_code ec;
  fs::remove_all(out, ec);
  return 0;
}
