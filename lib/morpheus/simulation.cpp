#include "morpheus/simulation.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include <sched.h>

#include "morpheus/output.hpp"

namespace morpheus {

StateVector initialState(const Scenario& s) {
  StateVector x = StateVector::Zero();
  x.segment<3>(idx::kP) = s.initial.p_W;
  x.segment<3>(idx::kV) = s.initial.v_W;
  const Eigen::Quaterniond q = s.initial.q_WB.normalized();
  x[idx::kQ] = q.w();
  x[idx::kQ + 1] = q.x();
  x[idx::kQ + 2] = q.y();
  x[idx::kQ + 3] = q.z();
  x.segment<3>(idx::kW) = s.initial.w_B;
  if (s.mode == Scenario::ControlMode::kOpenLoop) setActuatorsToCommand(s.schedule.at(0.0), x);
  return x;
}

Simulation::Simulation(const Scenario& s)
    : scenario_(s),
      model_(s.vehicle, s.ideal_actuators, s.gravity_W),
      integrator_(model_, s.integrator),
      rate_(s.control_rate),
      dt_(1.0 / s.control_rate),
      x_(initialState(s)),
      cmd_(s.mode == Scenario::ControlMode::kOpenLoop ? s.schedule.at(0.0) : ActuatorCommand{}) {
  if (s.mode == Scenario::ControlMode::kGeometric) {
    allocator_.emplace(model_, s.allocator);
    // The actuators start at the command for the initial state (no start-up transient).
    closedLoopCommand();
    setActuatorsToCommand(cmd_, x_);
  }
}

void Simulation::closedLoopCommand() {
  desired_ = scenario_.trajectory.at(time());
  wrench_cmd_ = geometricControl(model_, scenario_.gains, x_, desired_, &errors_);
  Vector6 w;
  w << wrench_cmd_.f_B, wrench_cmd_.tau_B;
  alloc_ = allocator_->allocate(w, x_, have_command_ ? &cmd_ : nullptr, &seam_);
  have_command_ = true;
  cmd_ = alloc_.cmd;
}

bool Simulation::prepareTick() {
  // The command changes at (nearly) every tick in closed loop. Renormalising q_WB there is free
  // when the integrator restarts at such a tick anyway; when it keeps its history across them
  // (exact actuators), q_WB is renormalised only once it drifts (applyTick).
  const bool restarts_on_change = !integrator_.keepsHistoryAcrossInputChanges();
  if (allocator_) {
    renormalizeQuaternion(x_, restarts_on_change);  // before the controller reads q_WB
    closedLoopCommand();
    const bool finite = wrench_cmd_.f_B.allFinite() && wrench_cmd_.tau_B.allFinite() && cmd_.alpha.allFinite() &&
                        cmd_.beta.allFinite() && cmd_.omega.allFinite();
    if (!finite || alloc_.residual > scenario_.limits.max_residual) {
      failure_check_ = "allocation";
      failure_ = finite ? fmt::format("allocation residual {} exceeds limits.max_residual = {}", alloc_.residual,
                                      scenario_.limits.max_residual)
                        : std::string("allocation failed: non-finite desired wrench or actuator command");
      return false;
    }
    applyTick(model_, cmd_, x_, false);  // q_WB is done above; ideal actuators snap to the command
    return true;
  }
  const ActuatorCommand next = scenario_.schedule.at(time());
  const bool changed = k_ == 0 || !sameCommand(next, cmd_);
  cmd_ = next;
  applyTick(model_, cmd_, x_, changed && restarts_on_change);
  return true;
}

bool Simulation::integrateTick() {
  const double t0 = timeOfTick(k_);
  const double t1 = timeOfTick(k_ + 1);
  if (!integrator_.advance(t0, t1, cmd_, x_)) {
    failure_check_ = "integrator";
    failure_ = integrator_.error();
    return false;
  }
  ++k_;
  if (!allFinite(x_)) {
    failure_check_ = "non_finite";
    failure_ = "non-finite state";
    return false;
  }
  const Limits& lim = scenario_.limits;
  const double p = x_.segment<3>(idx::kP).norm(), v = x_.segment<3>(idx::kV).norm(), w = x_.segment<3>(idx::kW).norm();
  if (p > lim.max_position || v > lim.max_speed || w > lim.max_rate) {
    failure_check_ = "divergence";
    failure_ = p > lim.max_position ? fmt::format("divergence: |p_W| = {} m exceeds limits.max_position = {} m", p, lim.max_position)
               : v > lim.max_speed  ? fmt::format("divergence: |v_W| = {} m/s exceeds limits.max_speed = {} m/s", v, lim.max_speed)
                                    : fmt::format("divergence: |w_B| = {} rad/s exceeds limits.max_rate = {} rad/s", w, lim.max_rate);
    return false;
  }
  return true;
}

BodyWrench Simulation::currentWrench() const {
  StateVector xdot;
  BodyWrench w;
  rhs(model_, cmd_, x_.data(), xdot.data(), &w);
  return w;
}

std::vector<std::string> csvColumns(const Scenario& s) {
  std::vector<std::string> c = {"t",  "px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy",
                                "qz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty", "tz"};
  if (s.mode == Scenario::ControlMode::kGeometric) {
    for (const char* k : {"px_d", "py_d", "pz_d", "qw_d", "qx_d", "qy_d", "qz_d", "ep", "psi", "theta", "fx_cmd",
                          "fy_cmd", "fz_cmd", "tx_cmd", "ty_cmd", "tz_cmd", "residual", "saturated", "lock_blend"}) {
      c.emplace_back(k);
    }
  }
  for (int i = 1; i <= 4; ++i) {
    for (const char* f : {"alpha{}", "beta{}", "omega{}", "alpha{}_cmd", "beta{}_cmd", "omega{}_cmd", "thrust{}",
                          "omega{}_upper", "omega{}_lower"}) {
      c.push_back(fmt::format(fmt::runtime(f), i));
    }
  }
  return c;
}

bool useWriterThread(const OutputConfig& output, long rows) {
  switch (output.writer_thread) {
    case OutputConfig::WriterThread::kOn:
      return true;
    case OutputConfig::WriterThread::kOff:
      return false;
    case OutputConfig::WriterThread::kAuto:
      break;
  }
  if (rows < kAutoWriterThreadRows) return false;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set) >= 2;
  return std::thread::hardware_concurrency() >= 2;
}

namespace {

constexpr int kMaxColumns = 96;

struct Metrics {
  double max_speed = 0.0, max_rate = 0.0;
  double min_pz = INFINITY, max_pz = -INFINITY;
  // closed loop, sampled at the control ticks
  double max_psi = 0.0, max_theta = 0.0, max_ep = 0.0, sum_ep2 = 0.0, max_residual = 0.0;
  long ticks = 0, saturated = 0;
  void updateClosedLoop(const Simulation& sim) {
    const TrackingErrors& e = sim.errors();
    const double ep = e.e_p.norm();
    max_psi = std::max(max_psi, e.psi);
    max_theta = std::max(max_theta, e.theta);
    max_ep = std::max(max_ep, ep);
    sum_ep2 += ep * ep;
    max_residual = std::max(max_residual, sim.allocation().residual);
    saturated += sim.allocation().saturated ? 1 : 0;
    ++ticks;
  }
  void update(const StateVector& x) {
    max_speed = std::max(max_speed, x.segment<3>(idx::kV).norm());
    max_rate = std::max(max_rate, x.segment<3>(idx::kW).norm());
    min_pz = std::min(min_pz, x[idx::kP + 2]);
    max_pz = std::max(max_pz, x[idx::kP + 2]);
  }
};

int fillRow(const Simulation& sim, double* row) {
  const StateVector& x = sim.state();
  const ActuatorCommand& u = sim.command();
  const BodyWrench w = sim.currentWrench();
  const Vector4 thrust = armThrusts(sim.model(), x);
  int n = 0;
  row[n++] = sim.time();
  for (int k = 0; k < 13; ++k) row[n++] = x[k];
  for (int k = 0; k < 3; ++k) row[n++] = w.f_B[k];
  const Eigen::Vector3d tau = w.tau_B();
  for (int k = 0; k < 3; ++k) row[n++] = tau[k];
  if (sim.closedLoop()) {
    const DesiredState& d = sim.desired();
    const Eigen::Quaterniond qd(d.R_WD);
    for (int k = 0; k < 3; ++k) row[n++] = d.p_W[k];
    row[n++] = qd.w();
    row[n++] = qd.x();
    row[n++] = qd.y();
    row[n++] = qd.z();
    const TrackingErrors& e = sim.errors();
    row[n++] = e.e_p.norm();
    row[n++] = e.psi;
    row[n++] = e.theta;
    for (int k = 0; k < 3; ++k) row[n++] = sim.wrenchCommand().f_B[k];
    for (int k = 0; k < 3; ++k) row[n++] = sim.wrenchCommand().tau_B[k];
    row[n++] = sim.allocation().residual;
    row[n++] = sim.allocation().saturated ? 1.0 : 0.0;
    row[n++] = sim.allocation().lock_blend;
  }
  for (int i = 0; i < 4; ++i) {
    const double wu = x[idx::kOmega + 2 * i], wl = x[idx::kOmega + 2 * i + 1];
    row[n++] = x[idx::kAlpha + i];
    row[n++] = x[idx::kBeta + i];
    row[n++] = std::sqrt(0.5 * (wu * wu + wl * wl));  // pair-equivalent speed: thrust = 2 c_t omega^2
    row[n++] = u.alpha[i];
    row[n++] = u.beta[i];
    row[n++] = std::sqrt(0.5 * (u.omega[2 * i] * u.omega[2 * i] + u.omega[2 * i + 1] * u.omega[2 * i + 1]));
    row[n++] = thrust[i];
    row[n++] = wu;
    row[n++] = wl;
  }
  return n;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

RunResult runScenario(const Scenario& s, const RunOptions& opt) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  RunResult result;
  Simulation sim(s);
  const long n_ticks = s.numTicks();
  const long every = s.ticksPerLog();

  std::unique_ptr<CsvWriter> csv;
  const bool writer_thread = s.output.csv && useWriterThread(s.output, n_ticks / every + 1);
  if (s.output.csv) csv = std::make_unique<CsvWriter>(opt.out_dir + "/trajectory.csv", csvColumns(s), writer_thread);
  std::array<double, kMaxColumns> row{};

  Metrics metrics;
  metrics.update(sim.state());
  bool failed = false;
  auto last_progress = wall0;
  bool progress_shown = false;
  int stopped_by = 0;
  for (long k = 0;; ++k) {
    if (opt.stop_signal && *opt.stop_signal) {
      stopped_by = static_cast<int>(*opt.stop_signal);
      break;
    }
    if (!sim.prepareTick()) {
      failed = true;
      break;
    }
    if (sim.closedLoop()) metrics.updateClosedLoop(sim);
    if (csv && k % every == 0) {
      fillRow(sim, row.data());
      csv->row(row.data());
    }
    if (k == n_ticks) break;
    if (!sim.integrateTick()) {
      failed = true;
      break;
    }
    metrics.update(sim.state());
    if (opt.progress && (k & 255) == 0) {
      const auto now = Clock::now();
      if (now - last_progress > std::chrono::milliseconds(500) && now - wall0 > std::chrono::seconds(1)) {
        last_progress = now;
        progress_shown = true;
        const double el = std::chrono::duration<double>(now - wall0).count();
        std::fprintf(stderr, "\r%s: t = %.2f / %.2f s (%3.0f %%), %.0fx real time   ", s.name.c_str(), sim.time(),
                     s.duration, 100.0 * sim.time() / s.duration, sim.time() / el);
      }
    }
  }
  if (progress_shown) std::fprintf(stderr, "\n");
  if (csv) csv->finish();  // inside the timed part: a writer thread may still be formatting
  result.wall_time = std::chrono::duration<double>(Clock::now() - wall0).count();
  result.real_time_factor = result.wall_time > 0 ? sim.time() / result.wall_time : 0.0;
  result.stats = sim.integrator().stats();

  nlohmann::json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["scenario_file"] = s.file;
  j["seed"] = s.seed;
  j["version"] = MORPHEUS_VERSION;
  j["status"] = failed ? "failed" : stopped_by ? "interrupted" : "ok";
  j["partial"] = failed || stopped_by != 0;
  const StateVector& x = sim.state();
  if (failed) {
    result.exit_code = 3;
    std::string st;
    for (int k = 0; k < idx::kSize; ++k) st += fmt::format("{}{}", k ? ", " : "", x[k]);
    const ActuatorCommand& u = sim.command();
    result.message = fmt::format(
        "simulation failed at t = {} s (tick {}), check '{}': {}\n  state [p_W, v_W, q_WB, w_B, alpha, beta, alpha rate, beta "
        "rate, omega] = [{}]\n  last command: alpha = [{}, {}, {}, {}] rad, beta = [{}, {}, {}, {}] rad, "
        "omega = [{}, {}, {}, {}, {}, {}, {}, {}] rad/s",
        sim.time(), sim.tick(), sim.failureCheck(), sim.failure(), st, u.alpha[0], u.alpha[1], u.alpha[2], u.alpha[3], u.beta[0],
        u.beta[1], u.beta[2], u.beta[3], u.omega[0], u.omega[1], u.omega[2], u.omega[3], u.omega[4], u.omega[5],
        u.omega[6], u.omega[7]);
    j["failure"] = {{"time", sim.time()}, {"check", sim.failureCheck()}, {"reason", sim.failure()},
                    {"message", result.message}};
  } else if (stopped_by) {
    result.exit_code = 128 + stopped_by;
    result.message = fmt::format("stopped by signal {} at t = {} s; outputs flushed and marked partial", stopped_by,
                                 sim.time());
    j["stopped_by_signal"] = stopped_by;
  }
  j["vehicle"] = {{"name", s.vehicle.name},
                  {"mass", s.vehicle.mass},
                  {"max_arm_thrust", s.vehicle.maxArmThrust()}};
  nlohmann::json J = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) J.push_back({s.vehicle.inertia(r, 0), s.vehicle.inertia(r, 1), s.vehicle.inertia(r, 2)});
  j["vehicle"]["inertia"] = J;
  nlohmann::json arms = nlohmann::json::array();
  for (const auto& p : s.vehicle.arm_positions) arms.push_back(vec(p));
  j["vehicle"]["arm_positions"] = arms;
  j["gravity"] = vec(s.gravity_W);
  j["actuators"] = {{"ideal", s.ideal_actuators},
                    {"servo_response", s.vehicle.servo.response == ServoResponse::kFirstOrder ? "first_order"
                                                                                              : "second_order"}};
  j["duration"] = s.duration;
  j["simulated_time"] = sim.time();
  j["control_rate"] = s.control_rate;
  j["log_rate"] = s.output.log_rate;
  j["csv_rows"] = csv ? csv->rows() : 0;
  j["csv_writer_thread"] = writer_thread;  // output.writer_thread as resolved for this run
  j["wall_time"] = result.wall_time;
  j["real_time_factor"] = result.real_time_factor;
  const IntegratorStats& st = result.stats;
  j["integrator"] = {{"method", methodName(s.integrator.method)},
                     {"rtol", s.integrator.rtol},
                     {"atol", s.integrator.atol},
                     {"max_step", s.integrator.max_step},
                     {"substeps", s.integrator.substeps},
                     {"continue_history", s.integrator.continue_history},
                     {"reuse_initial_step", s.integrator.reuse_initial_step},
                     {"exact_actuators", st.exact_actuators},
                     {"max_order", s.integrator.max_order},
                     {"ticks", st.ticks},
                     {"restarts", st.restarts},
                     {"steps", st.steps},
                     {"rhs_evals", st.rhs_evals},
                     {"rhs_evals_per_tick", st.ticks ? double(st.rhs_evals) / double(st.ticks) : 0.0},
                     {"error_test_failures", st.error_test_failures},
                     {"nonlinear_failures", st.nonlinear_failures},
                     {"jacobian_evals", st.jacobian_evals}};
  std::map<std::string, double> values = {{"max_speed", metrics.max_speed},
                                                {"max_rate", metrics.max_rate},
                                                {"final_px", x[idx::kP]},
                                                {"final_py", x[idx::kP + 1]},
                                                {"final_pz", x[idx::kP + 2]},
                                                {"min_pz", metrics.min_pz},
                                                {"max_pz", metrics.max_pz}};
  if (sim.closedLoop()) {
    values["max_psi"] = metrics.max_psi;
    values["max_theta"] = metrics.max_theta;
    values["max_ep"] = metrics.max_ep;
    values["rms_ep"] = metrics.ticks ? std::sqrt(metrics.sum_ep2 / double(metrics.ticks)) : 0.0;
    values["final_ep"] = sim.errors().e_p.norm();
    values["final_psi"] = sim.errors().psi;
    values["final_theta"] = sim.errors().theta;
    values["max_residual"] = metrics.max_residual;
    values["saturated_fraction"] = metrics.ticks ? double(metrics.saturated) / double(metrics.ticks) : 0.0;
    j["controller"] = {{"type", "geometric"},
                       {"kp", {s.gains.kp.x(), s.gains.kp.y(), s.gains.kp.z()}},
                       {"kv", {s.gains.kv.x(), s.gains.kv.y(), s.gains.kv.z()}},
                       {"kR", {s.gains.kR.x(), s.gains.kR.y(), s.gains.kR.z()}},
                       {"kw", {s.gains.kw.x(), s.gains.kw.y(), s.gains.kw.z()}}};
    j["allocator"] = {{"closed_form_used", s.allocator.use_closed_form && sim.allocator()->closedFormExact()},
                      {"max_arm_thrust", sim.allocator()->maxArmThrust()},
                      {"gimbal_lock_hybrid", s.allocator.gimbal_lock_hybrid},
                      {"saturation", s.allocator.saturation == SaturationStrategy::kKeepTorque ? "keep_torque"
                                                                                               : "scale_wrench"}};
  } else {
    j["controller"] = {{"type", "open_loop"}};
  }
  j["metrics"] = values;
  nlohmann::json ex = nlohmann::json::array();
  bool all_pass = true;
  for (const Expectation& e : s.expect) {
    const double v = values.at(e.metric);
    const bool pass = !failed && !stopped_by && (!e.has_max || v <= e.max) && (!e.has_min || v >= e.min);
    all_pass = all_pass && pass;
    nlohmann::json o = {{"metric", e.metric}, {"value", v}, {"pass", pass}};
    if (e.has_max) o["max"] = e.max;
    if (e.has_min) o["min"] = e.min;
    ex.push_back(o);
  }
  j["expectations"] = ex;
  if (!failed && !stopped_by && !all_pass) {
    result.exit_code = 1;
    j["status"] = "expectation_failed";
  }
  writeFileAtomic(opt.out_dir + "/summary.json", j.dump(2) + "\n");
  return result;
}

}  // namespace morpheus
