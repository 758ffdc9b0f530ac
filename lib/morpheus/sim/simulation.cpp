#include "morpheus/sim/simulation.hpp"

#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <nlohmann/json.hpp>
#include <thread>

#include <pthread.h>
#include <sched.h>
#include <signal.h>

#include "morpheus/control/fault_allocation.hpp"
#include "morpheus/export/export.hpp"
#include "morpheus/io/output.hpp"
#include "morpheus/sim/metrics.hpp"
#include "morpheus/sim/run.hpp"
#include "morpheus/sim/sensors_sim.hpp"
#include "morpheus/sim/summary_world.hpp"
#include "morpheus/sim/wind_summary.hpp"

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
  if (!s.world.empty()) {
    world_ = std::make_unique<World>(s.world, s.vehicle);
    collisions_.reserve(kMaxCollisionRecords);
    // The one place the contact is wired: the integrator refreshes the tip's patch from the world.
    if (toolOn()) integrator_.setContactSurface(world_.get());
  }
  if (s.wind.enabled) {
    wind_.emplace(s.wind, s.seed);
    model_.wind_W = &wind_W_;
    updateWind();
  }
  if (s.mode == Scenario::ControlMode::kGeometric) {
    allocator_.emplace(model_, s.allocator);
    // The actuators start at the command for the initial state (no start-up transient).
    closedLoopCommand();
    setActuatorsToCommand(cmd_, x_);
  }
  plant_cmd_ = cmd_;
  if (!s.faults.empty()) faults_ = std::make_unique<FaultRunner>(s, allocator_ ? &*allocator_ : nullptr);
  if (s.sensors.any()) sensors_ = std::make_unique<SensorSuite>(s.sensors, s.gravity_W, s.control_rate);
}

unsigned Simulation::sampleSensors() {
  if (!sensors_) return 0;
  SensorInput in;
  in.k = k_;
  in.t = time();
  in.x = &x_;
  const ImuConfig& imu = scenario_.sensors.imu;
  if (imu.present && (imu.filter_cutoff > 0.0 || k_ % imu.period_ticks == 0)) {  // the accelerations are read
    StateVector xdot;
    rhs(model_, plant_cmd_, x_.data(), xdot.data(), nullptr, nullptr, integrator_.contactPatch());
    in.a_W = xdot.segment<3>(idx::kV);
    in.wdot_B = xdot.segment<3>(idx::kW);
  }
  in.contact = toolOn() ? &contact_ : nullptr;
  return sensors_->update(in);
}

void Simulation::updatePlantCommand() {
  plant_cmd_ = cmd_;
  if (faults_) FaultRunner::filterCommand(model_, plant_cmd_);
}

void Simulation::closedLoopCommand(const WrenchCommand* wrench_B) {
  desired_ = scenario_.trajectory.at(time());
  if (wrench_B) {
    errors_ = trackingErrors(x_, desired_);
    wrench_cmd_ = *wrench_B;
  } else {
    wrench_cmd_ = geometricControl(model_, scenario_.gains, x_, desired_, &errors_);
  }
  Vector6 w;
  w << wrench_cmd_.f_B, wrench_cmd_.tau_B;
  AlphaHolds holds;
  const bool known = faults_ && faults_->controllerKnows() && faults_->allocator();
  const bool held = known && faults_->alphaHoldsOnly(holds);
  if (known && !held) {
    alloc_ = faults_->allocator()->allocate(w, cmd_);  // the fault-aware allocation (docs/faults.md)
  } else {
    // The seam machine steps once per tick (control/seam.hpp), then the allocation reads it.
    // Stuck alphas only: the nominal allocation holds those arms (AlphaHolds).
    const ActuatorCommand* previous = have_command_ ? &cmd_ : nullptr;
    seam_ = seamStep(seam_, alloc_.seam, x_, previous, model_, allocator_->config());
    const Eigen::Vector3d rate_B = rotationWB(x_).transpose() * (desired_.R_WD * desired_.w_D);
    alloc_ = allocator_->allocate(w, x_, previous, &seam_, &rate_B, held ? &holds : nullptr);
  }
  have_command_ = true;
  cmd_ = alloc_.cmd;
}

bool Simulation::prepareTick(const ExternalCommand& external) {
  // The command changes at (nearly) every tick in closed loop. Renormalising q_WB there is free
  // when the integrator restarts at such a tick anyway; when it keeps its history across them
  // (exact actuators), q_WB is renormalised only once it drifts (applyTick).
  const bool restarts_on_change = !integrator_.keepsHistoryAcrossInputChanges();
  // Faults due at this tick change the plant (the integrator restarts: its right-hand side jumps).
  if (faults_ && faults_->update(time(), model_, x_)) integrator_.restartNextTick();
  updateWind();
  if (allocator_) {
    renormalizeQuaternion(x_, restarts_on_change);  // before the controller reads q_WB
    if (external.actuators) {
      externalActuatorCommand(*external.actuators);
    } else {
      closedLoopCommand(external.wrench_B);
    }
    const bool finite = wrench_cmd_.f_B.allFinite() && wrench_cmd_.tau_B.allFinite() && cmd_.alpha.allFinite() &&
                        cmd_.beta.allFinite() && cmd_.omega.allFinite();
    if (!finite || alloc_.residual > scenario_.limits.max_residual) {
      failure_check_ = "allocation";
      failure_ = finite ? fmt::format("allocation residual {} exceeds limits.max_residual = {}", alloc_.residual,
                                      scenario_.limits.max_residual)
                        : std::string("allocation failed: non-finite desired wrench or actuator command");
      return false;
    }
    updatePlantCommand();
    applyTick(model_, plant_cmd_, x_, false);  // q_WB is done above; ideal actuators snap to the command
    return true;
  }
  const ActuatorCommand next = external.actuators ? *external.actuators : scenario_.schedule.at(time());
  const bool changed = k_ == 0 || !sameCommand(next, cmd_);
  cmd_ = next;
  updatePlantCommand();
  applyTick(model_, plant_cmd_, x_, changed && restarts_on_change);
  return true;
}

bool Simulation::integrateTick() {
  const double t0 = timeOfTick(k_);
  const double t1 = timeOfTick(k_ + 1);
  if (!integrator_.advance(t0, t1, plant_cmd_, x_)) {
    if (integrator_.stopped()) return false;  // a stop request, not a failure: x_ is still tick k's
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
  rhs(model_, plant_cmd_, x_.data(), xdot.data(), &w, nullptr, integrator_.contactPatch());
  return w;
}

void Simulation::sampleContact() {
  if (!toolOn()) return;
  // The refresh the next advance() would make first (the same state): the row at t0, and a row
  // whose tip has left its patch's ball since the last tick, then see the patch the tick will use.
  if (world_) integrator_.updateContactPatch(x_);
  contactSampleAt(model_, integrator_.contactPatch(), x_.data(), contact_);
}

void Simulation::sampleCamera() {
  if (!cameraOn()) return;
  cameraSample(scenario_.vehicle.camera, x_.segment<3>(idx::kP), rotationWB(x_), scenario_.camera_target.point_W,
               camera_);
}

void Simulation::sampleClearance() {
  if (!world_) return;
  // With the tip excluded (in contact, or no tool) the query is the collision watch's at this
  // tick's state: taken from it when it made it, else made here and handed to it as its bound.
  const bool excluded = contact_.in_contact || !world_->hasToolTip();
  if (excluded && watch_.exactAt(x_, clearance_)) return;
  world_->clearance(x_, contact_.in_contact, clearance_);
  if (excluded) watch_.knownAt(x_, clearance_);
}

bool Simulation::watchCollisions() {
  if (!world_) return false;
  SweepResult sw;
  const double t = time();
  const double t0 = watch_t_ >= 0.0 ? watch_t_ : t;
  const Eigen::Vector3d p0 = watch_t_ >= 0.0 ? watch_p_W_ : Eigen::Vector3d(x_.segment<3>(idx::kP));
  const bool now = watch_.check(*world_, x_, sw);
  watch_t_ = t;
  watch_p_W_ = x_.segment<3>(idx::kP);
  const bool begins = now && (!colliding_ || sw.part != colliding_part_ || sw.object != colliding_object_);
  if (begins) {
    ++collision_count_;
    const double f = sw.fraction;
    last_collision_ = CollisionRecord{t0 + f * (t - t0), sw.part, sw.object, (1.0 - f) * p0 + f * watch_p_W_};
    if (collisions_.size() < kMaxCollisionRecords) collisions_.push_back(last_collision_);
  }
  colliding_ = now;
  colliding_part_ = now ? sw.part : -1;
  colliding_object_ = now ? sw.object : -1;
  return now && scenario_.world.stop_on_collision;
}

std::vector<std::string> csvColumns(const Scenario& s) {
  std::vector<std::string> c = {"t",  "px", "py", "pz", "vx", "vy", "vz", "qw", "qx", "qy",
                                "qz", "wx", "wy", "wz", "fx", "fy", "fz", "tx", "ty", "tz"};
  if (s.mode == Scenario::ControlMode::kGeometric) {
    for (const char* k : {"px_d", "py_d", "pz_d", "qw_d", "qx_d", "qy_d", "qz_d", "ep", "psi", "theta", "fx_cmd",
                          "fy_cmd", "fz_cmd", "tx_cmd", "ty_cmd", "tz_cmd", "residual", "saturated", "lock_blend",
                          "transit"}) {
      c.emplace_back(k);
    }
  }
  for (int i = 1; i <= 4; ++i) {
    for (const char* f : {"alpha{}", "beta{}", "omega{}", "alpha{}_cmd", "beta{}_cmd", "omega{}_cmd", "thrust{}",
                          "omega{}_upper", "omega{}_lower"}) {
      c.push_back(fmt::format(fmt::runtime(f), i));
    }
  }
  if (s.vehicle.tool.contact.enabled) {
    for (const char* k : {"fc_x", "fc_y", "fc_z", "fc_n", "penetration", "in_contact"}) c.emplace_back(k);
  }
  if (!s.world.empty()) {
    for (const char* k : {"clearance", "nearest_part"}) c.emplace_back(k);
  }
  if (s.vehicle.camera.enabled) {
    for (const char* k : {"cam_err", "cam_u", "cam_v", "target_in_view"}) c.emplace_back(k);
  }
  if (s.wind.enabled) {
    for (const char* k : {"wind_x", "wind_y", "wind_z"}) c.emplace_back(k);
  }
  if (!s.faults.empty()) {
    for (auto& k : faultColumns()) c.push_back(std::move(k));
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

// The contact, clearance and camera columns (csvColumns), from the last sample* calls.
int fillWorldColumns(const Simulation& sim, double* row, int n) {
  if (sim.toolOn()) {
    const ContactSample& c = sim.contact();
    for (int k = 0; k < 3; ++k) row[n++] = c.f_W[k];
    row[n++] = c.normal_force;
    row[n++] = c.penetration;
    row[n++] = c.in_contact ? 1.0 : 0.0;
  }
  if (sim.world()) {
    row[n++] = sim.clearance().distance;
    row[n++] = static_cast<double>(sim.clearance().part);
  }
  if (sim.cameraOn()) {
    const CameraSample& c = sim.camera();
    row[n++] = c.cam_err;
    row[n++] = c.u;
    row[n++] = c.v;
    row[n++] = c.in_view ? 1.0 : 0.0;
  }
  if (sim.windOn()) {
    for (int k = 0; k < 3; ++k) row[n++] = sim.wind()[k];
  }
  return n;
}

}  // namespace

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
    row[n++] = static_cast<double>(sim.allocation().transit_arm + 1);  // 0: none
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
  n = fillWorldColumns(sim, row, n);
  if (sim.faults()) n = fillFaultColumns(sim.model(), *sim.faults(), row, n);
  return n;
}

namespace {

nlohmann::json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The progress line on stderr: at most every 0.5 s, from 1 s of wall time on.
class Progress {
 public:
  using Clock = std::chrono::steady_clock;
  Progress(const Scenario& s, bool enabled, Clock::time_point start)
      : s_(s), enabled_(enabled), start_(start), last_(start) {}
  ~Progress() {
    if (shown_) std::fputc('\n', stderr);
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void update(long k, const Simulation& sim) {
    if (!enabled_ || (k & 255) != 0) return;
    const auto now = Clock::now();
    if (now - last_ <= std::chrono::milliseconds(500) || now - start_ <= std::chrono::seconds(1)) return;
    last_ = now;
    shown_ = true;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    // Simulated times in shortest form; the share and the rate rounded (they change as it runs).
    const std::string line = fmt::format("\r{}: t = {} / {} s ({:3.0f} %), {:.0f}x real time   ", s_.name, sim.time(),
                                         s_.duration, 100.0 * sim.time() / s_.duration, sim.time() / elapsed);
    std::fputs(line.c_str(), stderr);
  }

 private:
  const Scenario& s_;
  bool enabled_;
  Clock::time_point start_, last_;
  bool shown_ = false;
};

struct LoopOutcome {
  bool failed = false;    // a numerical failure (sim.failure() says which)
  bool collided = false;  // a collision stopped the run (world.stop_on_collision)
  int stopped_by = 0;     // the signal that stopped the run, or 0
};

int stopRequest(const RunOptions& opt) { return opt.stop_signal ? static_cast<int>(*opt.stop_signal) : 0; }

std::string failureMessage(const Simulation& sim) {
  const StateVector& x = sim.state();
  std::string st;
  for (int k = 0; k < idx::kSize; ++k) st += fmt::format("{}{}", k ? ", " : "", x[k]);
  const ActuatorCommand& u = sim.command();
  return fmt::format(
      "simulation failed at t = {} s (tick {}), check '{}': {}\n  state [p_W, v_W, q_WB, w_B, alpha, beta, alpha rate, beta "
      "rate, omega] = [{}]\n  last command: alpha = [{}, {}, {}, {}] rad, beta = [{}, {}, {}, {}] rad, "
      "omega = [{}, {}, {}, {}, {}, {}, {}, {}] rad/s",
      sim.time(), sim.tick(), sim.failureCheck(), sim.failure(), st, u.alpha[0], u.alpha[1], u.alpha[2], u.alpha[3],
      u.beta[0], u.beta[1], u.beta[2], u.beta[3], u.omega[0], u.omega[1], u.omega[2], u.omega[3], u.omega[4], u.omega[5],
      u.omega[6], u.omega[7]);
}

nlohmann::json vehicleJson(const Scenario& s) {
  nlohmann::json v = {{"name", s.vehicle.name}, {"mass", s.vehicle.mass}, {"max_arm_thrust", s.vehicle.maxArmThrust()}};
  nlohmann::json J = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) J.push_back({s.vehicle.inertia(r, 0), s.vehicle.inertia(r, 1), s.vehicle.inertia(r, 2)});
  v["inertia"] = J;
  nlohmann::json arms = nlohmann::json::array();
  for (const auto& p : s.vehicle.arm_positions) arms.push_back(vec(p));
  v["arm_positions"] = arms;
  const ServoParams& sv = s.vehicle.servo;
  v["servo"] = {{"alpha_min", sv.alpha_min}, {"alpha_max", sv.alpha_max}, {"beta_min", sv.beta_min},
                {"beta_max", sv.beta_max}, {"rate_max", sv.rate_max}};
  v["rotor"] = {{"speed_min", s.vehicle.rotor.speed_min}, {"speed_max", s.vehicle.rotor.speed_max}};
  return v;
}

nlohmann::json integratorJson(const Scenario& s, const IntegratorStats& st) {
  return {{"method", methodName(s.integrator.method)},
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
          {"jacobian_evals", st.jacobian_evals},
          {"contact_events", st.contact_events},
          {"patch_refreshes", st.patch_refreshes}};
}

void addControllerJson(const Scenario& s, const Simulation& sim, nlohmann::json& j) {
  if (!sim.closedLoop()) {
    j["controller"] = {{"type", "open_loop"}};
    return;
  }
  j["controller"] = {{"type", "geometric"},
                     {"kp", {s.gains.kp.x(), s.gains.kp.y(), s.gains.kp.z()}},
                     {"kv", {s.gains.kv.x(), s.gains.kv.y(), s.gains.kv.z()}},
                     {"kR", {s.gains.kR.x(), s.gains.kR.y(), s.gains.kR.z()}},
                     {"kw", {s.gains.kw.x(), s.gains.kw.y(), s.gains.kw.z()}},
                     {"contact_moment", s.gains.contact_moment}};
  j["allocator"] = {{"closed_form_used", s.allocator.use_closed_form && sim.allocator()->closedFormExact()},
                    {"max_arm_thrust", sim.allocator()->maxArmThrust()},
                    {"gimbal_lock_hybrid", s.allocator.gimbal_lock_hybrid},
                    {"saturation", s.allocator.saturation == SaturationStrategy::kKeepTorque ? "keep_torque"
                                                                                             : "scale_wrench"}};
}

// Blocks the stop signals while both output files are renamed, so that a second signal (which
// ends the process at once) cannot fall between the two renames.
class StopSignalsBlocked {
 public:
  StopSignalsBlocked() {
    sigset_t set;
    sigemptyset(&set);
    for (int sig : kStopSignals) sigaddset(&set, sig);
    pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~StopSignalsBlocked() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  StopSignalsBlocked(const StopSignalsBlocked&) = delete;
  StopSignalsBlocked& operator=(const StopSignalsBlocked&) = delete;

 private:
  sigset_t old_{};
};

}  // namespace

// The state of a run between ticks (sim/run.hpp). runScenario() is a Run stepped with the
// scenario's own command; a caller's controller steps the same code.
struct Run::Impl {
  using Clock = std::chrono::steady_clock;
  Impl(const Scenario& scenario, const RunOptions& options);
  bool tick(const ExternalCommand& external);
  void logRow();
  void finishEarly();
  RunResult finish();

  static Clock::time_point start(const RunOptions& o) {
    const auto now = Clock::now();
    // From here on, whatever fails, no earlier run's file remains to pose as this run's.
    if (!o.out_dir.empty()) removeRunFiles(o.out_dir);
    return now;
  }
  const Scenario& s;
  RunOptions opt;
  Clock::time_point wall0;
  Simulation sim;
  long n_ticks, every;
  bool writer_thread;
  std::unique_ptr<CsvWriter> csv;
  std::unique_ptr<FlightRecorder> recorder;  // output.export (with an output directory)
  std::unique_ptr<SensorLog> sensor_log;     // sensor_NAME.csv (sensors, output.csv, an output directory)
  Metrics metrics;
  std::optional<Progress> progress;
  LoopOutcome out;
  bool ended = false, finished = false, by_caller = false;
  std::array<double, kMaxCsvColumns> row{};
  std::vector<std::pair<std::string, std::string>> sections;  // addSummarySection
};

Run::Impl::Impl(const Scenario& scenario, const RunOptions& options)
    : s(scenario), opt(options), wall0(start(options)), sim(scenario), n_ticks(s.numTicks()), every(s.ticksPerLog()),
      writer_thread(false), metrics(scenario) {
  sim.setStopFlag(opt.stop_signal);
  const long rows = n_ticks / every + 1 + (n_ticks % every != 0 ? 1 : 0);  // the samples and the final tick
  if (s.output.csv && !opt.out_dir.empty()) {
    writer_thread = useWriterThread(s.output, rows);
    csv = std::make_unique<CsvWriter>(opt.out_dir + "/trajectory.csv", csvColumns(s), writer_thread);
  }
  if (opt.rows) opt.rows->reserve(opt.rows->size() + static_cast<std::size_t>(rows) * csvColumns(s).size());
  if (s.output.export_gltf && !opt.out_dir.empty()) recorder = std::make_unique<FlightRecorder>(s);
  if (sim.sensors() && s.output.csv && !opt.out_dir.empty()) sensor_log = std::make_unique<SensorLog>(s, opt.out_dir);
  metrics.updateState(sim.time(), sim.state());
  progress.emplace(s, opt.progress, wall0);
}

// A log sample: the clearance (FCL), the row.
void Run::Impl::logRow() {
  sim.sampleClearance();
  metrics.updateLog(sim);
  if (!csv && !opt.rows) return;
  const int n = fillRow(sim, row.data());
  if (csv) csv->row(row.data());
  if (opt.rows) opt.rows->insert(opt.rows->end(), row.begin(), row.begin() + n);
}

// Tick k. A row is logged at every log sample and at the last tick the run reaches (the
// duration's end, or where a stop request found it), once. False once the run has ended.
bool Run::Impl::tick(const ExternalCommand& external) {
  if (ended) return false;
  ended = true;  // until the tick completes
  const long k = sim.tick();
  if (!sim.prepareTick(external)) {
    out.failed = true;
    return false;
  }
  if (sim.faults() && sim.faults()->takeWarning()) std::fprintf(stderr, "%s\n", sim.faults()->warningText().c_str());
  if (sim.seam().warn) {
    std::fprintf(stderr, "warning: t = %g s: the seam transit of arm %d abandoned (%s)\n", sim.time(),
                 sim.seam().abandoned_arm + 1,
                 sim.seam().abandoned_held ? "its alpha servo is stuck" : "its servo did not reach the end in time");
  }
  sim.sampleContact();
  sim.sampleCamera();
  if (const unsigned fresh = sim.sampleSensors(); fresh && sensor_log) sensor_log->write(*sim.sensors(), fresh);
  metrics.updateTick(sim);
  out.stopped_by = stopRequest(opt);
  const bool last = k == n_ticks || out.stopped_by != 0;
  // Collision at every tick (and since the last one); one that stops the run gets its row.
  if (sim.watchCollisions()) out.collided = true;
  if (k % every == 0 || last || out.collided) logRow();
  if (recorder) recorder->atTick(k, last || out.collided, sim.time(), sim.state());
  if (last || out.collided) return false;
  if (!sim.integrateTick()) {
    if (!sim.integrator().stopped()) {
      out.failed = true;
      return false;
    }
    // Stopped inside the tick: the state is still tick k's, which gets its row.
    out.stopped_by = stopRequest(opt);
    if (k % every != 0) logRow();
    if (recorder) recorder->atTick(k, true, sim.time(), sim.state());
    return false;
  }
  metrics.updateState(sim.time(), sim.state());
  progress->update(k, sim);
  ended = false;
  return true;
}

// The caller ends the run before its last tick: the state reached gets its row (with the
// command last applied; contact and camera sampled at this state).
void Run::Impl::finishEarly() {
  by_caller = true;
  sim.sampleContact();
  sim.sampleCamera();
  logRow();
  if (recorder) recorder->atTick(sim.tick(), true, sim.time(), sim.state());
  ended = true;
}

Run::Run(const Scenario& scenario, const RunOptions& options) : impl_(std::make_unique<Impl>(scenario, options)) {}
Run::~Run() = default;
bool Run::step() { return stepWith({}); }
bool Run::stepWith(const ExternalCommand& external) {
  if (impl_->finished) throw std::logic_error("Run::step after finish()");
  return impl_->tick(external);
}
bool Run::done() const { return impl_->ended; }
Readout Run::readout(bool with_clearance) {
  Readout r;
  impl_->sim.readout(r, with_clearance);
  return r;
}
const Simulation& Run::simulation() const { return impl_->sim; }
const Scenario& Run::scenario() const { return impl_->s; }

void Run::addSummarySection(const std::string& key, const std::string& json_text) {
  impl_->sections.emplace_back(key, json_text);
}

RunResult Run::finish() {
  if (impl_->finished) throw std::logic_error("Run::finish called twice");
  if (!impl_->ended) impl_->finishEarly();
  impl_->finished = true;
  return impl_->finish();
}

RunResult Run::Impl::finish() {
  RunResult result;
  const LoopOutcome& outcome = out;
  progress.reset();
  if (csv) csv->close();  // inside the timed part: a writer thread may still be formatting
  if (sensor_log) sensor_log->close();
  result.wall_time = std::chrono::duration<double>(Clock::now() - wall0).count();
  result.real_time_factor = result.wall_time > 0 ? sim.time() / result.wall_time : 0.0;
  result.stats = sim.integrator().stats();

  nlohmann::json j;
  j["name"] = s.name;
  j["description"] = s.description;
  j["scenario_file"] = s.file;
  j["seed"] = s.seed;
  j["version"] = MORPHEUS_VERSION;
  if (!opt.run_id.empty()) j["run_id"] = opt.run_id;
  j["status"] = outcome.failed ? "failed" : outcome.stopped_by || by_caller ? "interrupted" : outcome.collided ? "collision" : "ok";
  j["partial"] = outcome.failed || outcome.stopped_by != 0 || outcome.collided || by_caller;
  if (by_caller) {
    result.message = fmt::format("finished by the caller at t = {} s; outputs marked partial", sim.time());
    j["finished_by_caller"] = true;
  }
  if (outcome.failed) {
    result.exit_code = 3;
    result.message = failureMessage(sim);
    j["failure"] = {{"time", sim.time()}, {"check", sim.failureCheck()}, {"reason", sim.failure()},
                    {"message", result.message}};
  } else if (outcome.stopped_by) {
    result.exit_code = 128 + outcome.stopped_by;
    result.message = fmt::format("stopped by signal {} at t = {} s; outputs flushed and marked partial",
                                 outcome.stopped_by, sim.time());
    j["stopped_by_signal"] = outcome.stopped_by;
  } else if (outcome.collided) {
    result.exit_code = 1;
    result.collision = true;
    result.message = collisionMessage(sim);
    j["collision"] = {{"time", sim.time()}, {"message", result.message}};
  }
  j["vehicle"] = vehicleJson(s);
  j["gravity"] = vec(s.gravity_W);
  j["actuators"] = {{"ideal", s.ideal_actuators},
                    {"servo_response", s.vehicle.servo.response == ServoResponse::kFirstOrder ? "first_order"
                                                                                              : "second_order"}};
  j["duration"] = s.duration;
  j["simulated_time"] = sim.time();
  j["control_rate"] = s.control_rate;
  j["log_rate"] = s.output.log_rate;
  j["csv_rows"] = csv ? csv->rows() : 0;
  j["csv_bytes"] = csv ? csv->bytes() : 0;  // with csv_rows: identifies the trajectory.csv this describes
  j["csv_writer_thread"] = writer_thread;   // output.writer_thread as resolved for this run
  j["wall_time"] = result.wall_time;
  j["real_time_factor"] = result.real_time_factor;
  j["integrator"] = integratorJson(s, result.stats);
  addControllerJson(s, sim, j);
  addWorldJson(s, sim, metrics, j);
  if (sim.faults()) j["faults"] = sim.faults()->summaryJson();
  addWindJson(s, j);
  if (s.sensors.any()) j["sensors"] = sensorsJson(s, sensor_log.get());
  j["metrics"] = reportedMetrics(s, sim, metrics);
  // A collision the scenario expects (expect.status) ends the flight as designed: its expectations
  // are judged over the flight up to it.
  const bool collision_expected = s.expect_status == ExpectedStatus::kCollision;
  const bool completed = !outcome.failed && !outcome.stopped_by && (!outcome.collided || collision_expected) && !by_caller;
  if (completed) result.exit_code = 0;
  j["expected_status"] = collision_expected ? "collision" : "ok";
  j["expectations"] = checkExpectations(s, sim, metrics, completed, result);
  if (collision_expected) {
    j["expectations"].push_back({{"metric", "status"}, {"name", "status"}, {"expected", "collision"},
                                 {"value", outcome.collided ? std::string("collision") : j["status"].get<std::string>()}, {"pass", completed && outcome.collided}});
  }
  if (completed && collision_expected && !outcome.collided) {
    result.failed_expectations.emplace_back("status = ok (expected collision: the flight ended without one)");
    result.exit_code = 1;
  }
  if (completed && result.exit_code == 1) j["status"] = "expectation_failed";

  if (recorder) {
    j["export"] = {{"gltf", kFlightGlb}, {"manifest", kReplayJson}, {"samples", recorder->samples().size()}};
    writeExportPartial(s, *recorder, {j["status"], j["partial"], csv ? csvColumns(s) : std::vector<std::string>{}},
                       opt.out_dir);
  }
  for (const auto& [key, text] : sections) j[key] = nlohmann::json::parse(text);
  // Text that is not UTF-8 (a file name, say) is written with U+FFFD in its place, never thrown.
  result.summary = j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  if (opt.out_dir.empty()) return result;
  const std::string summary = opt.out_dir + "/summary.json";
  writePartialFile(summary, result.summary);
  const StopSignalsBlocked blocked;
  if (csv) csv->commit();
  if (sensor_log) sensor_log->commit();
  if (recorder) commitExport(opt.out_dir);
  commitFile(summary);
  return result;
}

RunResult runScenario(const Scenario& s, const RunOptions& opt) {
  Run run(s, opt);
  while (run.step()) {
  }
  return run.finish();
}

}  // namespace morpheus
