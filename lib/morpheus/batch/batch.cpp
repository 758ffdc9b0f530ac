#include "morpheus/batch/batch.hpp"

#include <fcntl.h>
#include <sched.h>
#include <poll.h>
#include <sys/syscall.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "morpheus/io/yaml_reader.hpp"
#include "morpheus/scenario/scenario.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace morpheus {

std::string BatchRun::label() const { return sweep_index < 0 ? scenario : scenario + "/" + std::to_string(sweep_index); }

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ull;
  }
  return h;
}

namespace {

std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The scenario files named by `paths`, in order; errors for paths that name none.
std::vector<std::string> expandPaths(const std::vector<std::string>& paths, std::vector<std::string>& errors) {
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (const fs::directory_entry& e : fs::directory_iterator(p, ec)) {
        if (e.path().extension() == ".yaml" && e.is_regular_file(ec)) found.push_back(e.path().string());
      }
      std::sort(found.begin(), found.end());
      if (found.empty()) errors.push_back(fmt::format("{}: no *.yaml scenario files in this directory (it is not searched recursively)", p));
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::is_regular_file(p, ec)) {
      files.push_back(p);
    } else {
      errors.push_back(fmt::format("{}: no such scenario file or directory", p));
    }
  }
  return files;
}

// Everything a run's result depends on, for the batch id: the files' contents, not their paths.
std::string inputText(const Scenario& s) {
  std::string t = "scenario " + s.name + "\n" + fileBytes(s.file) + "\n";
  if (!s.vehicle_file.empty()) t += "vehicle\n" + fileBytes(s.vehicle_file) + "\n";
  for (const auto& m : s.world.meshes) t += "mesh " + m.name + "\n" + fileBytes(m.file) + "\n";
  return t;
}

std::vector<std::string> keyMetrics(const Scenario& s) {
  std::vector<std::string> names;
  for (const Expectation& e : s.expect) {
    const std::string name = e.reportedName();
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
  }
  return names;
}

// Each sweep point's error ("" when it loads), computed on up to usableCores() threads: a load
// reads and checks the scenario and its meshes (tens of ms with a mesh), and all of them come
// before any run starts. Every point is validated by its own loadScenario (no shared state);
// the errors are reported in the points' order whatever the threads' timing.
std::vector<std::string> sweepPointErrors(const std::string& file, const std::vector<BatchRun>& runs) {
  std::vector<std::string> errors(runs.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < runs.size(); i = next++) {
      try {
        loadScenario(file, runs[i].sets);
      } catch (const InputError& e) {
        std::string point;
        for (const SweepValue& v : runs[i].params) point += (point.empty() ? "" : ", ") + v.set;
        errors[i] = fmt::format("{}: sweep run {} ({}): {}", file, runs[i].sweep_index, point, e.what());
      }
    }
  };
  const std::size_t n_threads = std::min<std::size_t>(static_cast<std::size_t>(usableCores()), runs.size());
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < n_threads; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  return errors;
}

// A run's relative cost, known before it starts, to start the longest runs first: its control
// ticks (duration x rate), each dearer with the tool's contact (error-test failures, root
// finding), the camera, and wind (a turbulence draw and drag: more integrator steps), plus its log
// samples, each a clearance query when there is a world. The weights are rough fits of the
// shipped scenarios' run times (docs/batch.md, "Scheduling and overhead"); only the order matters.
double costEstimate(const Scenario& s) {
  const double ticks = s.duration * s.control_rate;
  const double per_tick = (s.vehicle.tool.contact.enabled ? 2.0 : 1.0) * (s.vehicle.camera.enabled ? 1.2 : 1.0) *
                          (s.wind.enabled ? 3.0 : 1.0);
  const double samples = s.duration * s.output.log_rate;
  return ticks * per_tick + (s.world.empty() ? 0.0 : 15.0 * samples);
}

// The runs of one scenario file (a sweep's points each validated with its parameters).
void planFile(const std::string& file, const Scenario& s, const std::vector<std::string>& sets, BatchPlan& plan) {
  const long n = s.sweep.empty() ? 0 : sweepRunCount(s.sweep);
  std::vector<BatchRun> runs;
  for (long i = 0; i < std::max(n, 1L); ++i) {
    BatchRun r;
    r.index = static_cast<long>(plan.runs.size() + runs.size());
    r.scenario = s.name;
    r.file = file;
    r.sets = sets;
    r.key_metrics = keyMetrics(s);
    r.expected_status = s.expect_status == ExpectedStatus::kCollision ? "collision" : "ok";
    r.cost_estimate = costEstimate(s);
    r.dir = s.name;
    if (n > 0) {
      r.sweep_index = i;
      r.params = sweepPoint(s.sweep, i);
      for (const SweepValue& v : r.params) {
        r.sets.push_back(v.set);
        if (std::find(plan.param_columns.begin(), plan.param_columns.end(), v.column) == plan.param_columns.end()) {
          plan.param_columns.push_back(v.column);
        }
      }
      r.dir = s.name + "/" + std::to_string(i);
    }
    runs.push_back(std::move(r));
  }
  if (n > 0) {
    constexpr int kMaxErrorsPerSweep = 10;
    int bad = 0;
    for (const std::string& e : sweepPointErrors(file, runs)) {
      if (!e.empty() && ++bad <= kMaxErrorsPerSweep) plan.errors.push_back(e);
    }
    if (bad > kMaxErrorsPerSweep) {
      plan.errors.push_back(fmt::format("{}: {} more sweep runs are invalid", file, bad - kMaxErrorsPerSweep));
    }
  }
  for (BatchRun& r : runs) plan.runs.push_back(std::move(r));
}

}  // namespace

namespace {

// Every file loaded (and so validated, meshes included) on up to usableCores() threads: this comes
// before any run starts, so on one thread it is the batch's serial part. Results in file order.
struct Loaded {
  Scenario scenario;
  std::string error;  // "" when it loaded
};
std::vector<Loaded> loadAll(const std::vector<std::string>& files, const std::vector<std::string>& sets) {
  std::vector<Loaded> out(files.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < files.size(); i = next++) {
      try {
        out[i].scenario = loadScenario(files[i], sets);
      } catch (const InputError& e) {
        out[i].error = e.what();
      }
    }
  };
  const std::size_t n_threads = std::min<std::size_t>(static_cast<std::size_t>(usableCores()), files.size());
  std::vector<std::thread> threads;
  for (std::size_t t = 1; t < n_threads; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  return out;
}

}  // namespace

BatchPlan planBatch(const std::vector<std::string>& paths, const std::vector<std::string>& sets) {
  BatchPlan plan;
  const std::vector<std::string> files = expandPaths(paths, plan.errors);
  std::string id_text = std::string("morpheus-batch 1\nversion ") + MORPHEUS_VERSION + "\n";
  for (const std::string& set : sets) id_text += "set " + set + "\n";
  std::map<std::string, std::string> names;  // scenario name -> file
  std::vector<Loaded> loaded = loadAll(files, sets);
  for (std::size_t f = 0; f < files.size(); ++f) {
    const std::string& file = files[f];
    if (!loaded[f].error.empty()) {
      plan.errors.push_back(loaded[f].error);
      continue;
    }
    const Scenario& s = loaded[f].scenario;
    const auto [it, fresh] = names.emplace(s.name, file);
    if (!fresh) {
      plan.errors.push_back(fmt::format("{}: scenario name '{}' is also that of {}: their run directories would be the same",
                                        file, s.name, it->second));
      continue;
    }
    id_text += inputText(s);
    planFile(file, s, sets, plan);
  }
  for (const BatchRun& r : plan.runs) {
    id_text += "run " + std::to_string(r.index) + " " + r.label();
    for (const std::string& set : r.sets) id_text += " " + set;
    id_text += "\n";
  }
  plan.batch_id = fmt::format("{:016x}", fnv1a(id_text));
  return plan;
}

std::vector<std::size_t> shardRuns(std::size_t total, long k, long n) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < total; ++i) {
    if (static_cast<long>(i % static_cast<std::size_t>(n)) == k) out.push_back(i);
  }
  return out;
}

int usableCores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return std::max(1, CPU_COUNT(&set));
}

namespace {

std::string lastLogLine(const std::string& path) {
  std::ifstream in(path);
  std::string line, last;
  while (std::getline(in, line)) {
    if (!line.empty()) last = line;
  }
  return last;
}

// A run's summary.json is read back as input: a member of another type than ours, or a
// non-object where an object belongs, gives the default, never an exception.
double numberOr(const nlohmann::json& j, const char* key, double def) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : def;
}

std::string stringOr(const nlohmann::json& j, const char* key, const std::string& def) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : def;
}

bool boolOr(const nlohmann::json& j, const char* key, bool def) {
  const auto it = j.find(key);
  return it != j.end() && it->is_boolean() ? it->get<bool>() : def;
}

nlohmann::json memberOr(const nlohmann::json& j, const char* key, const nlohmann::json& def) {
  const auto it = j.find(key);
  return it != j.end() && it->type() == def.type() ? *it : def;
}

void readExpectations(BatchRun& run, const nlohmann::json& ex) {
  for (const nlohmann::json& e : ex) {
    if (boolOr(e, "pass", true) || e.find("value") == e.end()) continue;
    FailedExpectation f;
    f.metric = stringOr(e, "metric", "");
    f.name = stringOr(e, "name", f.metric);
    f.value = numberOr(e, "value", NAN);
    if (f.metric == "status") {  // expect.status: the outcome, not a number
      f.bound = "expected " + stringOr(e, "expected", "?") + ", got " + stringOr(e, "value", "?");
      run.failed.push_back(f);
      continue;
    }
    const double max = numberOr(e, "max", NAN), min = numberOr(e, "min", NAN);
    const bool above = !std::isnan(max) && !(f.value <= max);
    f.bound = above ? "max " + formatNumber(max) : !std::isnan(min) ? "min " + formatNumber(min) : "";
    if (e.find("from") != e.end()) {
      f.bound += " over [" + formatNumber(numberOr(e, "from", 0.0)) + ", " + formatNumber(numberOr(e, "to", 0.0)) + "] s";
    }
    run.failed.push_back(f);
  }
}

}  // namespace

void readRunResult(BatchRun& run, const std::string& run_dir, int wait_status, const std::string& run_id) {
  run.metrics.clear();
  run.failed.clear();
  if (WIFSIGNALED(wait_status)) {
    run.status = "crashed";
    run.exit_code = 128 + WTERMSIG(wait_status);
    run.message = fmt::format("the run was killed by signal {} ({})", WTERMSIG(wait_status), strsignal(WTERMSIG(wait_status)));
    return;
  }
  run.exit_code = WEXITSTATUS(wait_status);
  nlohmann::json j;
  std::ifstream in(run_dir + "/summary.json");
  bool have_summary = false;
  if (in) {
    try {
      in >> j;
      have_summary = j.is_object();
    } catch (const nlohmann::json::exception&) {
      have_summary = false;
    }
  }
  // A summary.json left by an earlier run (this run failed before writing its own: its
  // directory in use, bad input) is not this run's result.
  const bool stale = have_summary && !run_id.empty() && stringOr(j, "run_id", "") != run_id;
  if (!have_summary || stale) {
    run.status = run.exit_code == 0 ? "crashed" : "error";
    run.message = lastLogLine(run_dir + "/run.log");
    if (run.message.empty()) run.message = fmt::format("the run exited with code {} and wrote no summary.json", run.exit_code);
    if (stale) run.message += " (the summary.json in its directory is an earlier run's: not reported)";
    return;
  }
  run.status = stringOr(j, "status", "error");
  run.expected_status = stringOr(j, "expected_status", run.expected_status);
  const nlohmann::json metrics = memberOr(j, "metrics", nlohmann::json::object());
  for (const auto& [name, v] : metrics.items()) {
    run.metrics[name] = v.is_number() ? v.get<double>() : NAN;
  }
  // A run stopped early (collision, failure) checks no expectation: its "pass: false" entries are
  // not failures.
  if (run.status == "expectation_failed") readExpectations(run, memberOr(j, "expectations", nlohmann::json::array()));
  run.simulated_time = numberOr(j, "simulated_time", 0.0);
  run.wall_time = numberOr(j, "wall_time", 0.0);
  run.real_time_factor = numberOr(j, "real_time_factor", 0.0);
  if (j.contains("failure")) run.message = stringOr(j["failure"], "reason", "");
  if (j.contains("collision")) run.message = stringOr(j["collision"], "message", "");
  if (run.status == "interrupted") run.message = lastLogLine(run_dir + "/run.log");
}

namespace {

// The child's side of spawnRun, between fork and exec: only async-signal-safe calls. Its own
// session, and so its own process group: a terminal's Ctrl-C reaches the batch alone, which
// forwards it once (a run stops at once on a second signal); a session is also what Linux's
// autogroup scheduler shares the CPU by (sched_autogroup_enabled): in the batch's own session,
// --jobs N runs would share one session's slice of a loaded machine, whatever N is; each in its
// own, they get what N separate runs get (docs/batch.md, "Scheduling and overhead"). SIGTERM when the batch dies, however it dies
// (PR_SET_PDEATHSIG; checked against a batch that died before the call); stdin /dev/null,
// stdout and stderr the run's log; SIGTERM's default action and no blocked signal.
[[noreturn]] void execRun(const char* exe, char* const* argv, char* const* envp, const char* log, pid_t batch) {
  ::setsid();
  if (::prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || ::getppid() != batch) _exit(127);
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const int out = ::open(log, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (in < 0 || out < 0 || ::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 || ::dup2(out, 2) < 0) _exit(127);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  ::sigaction(SIGTERM, &dfl, nullptr);
  ::sigaction(SIGTSTP, &dfl, nullptr);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  ::execve(exe, argv, envp);
  _exit(127);
}

// This process's environment with MORPHEUS_RUN_ID=id (replacing any).
std::vector<std::string> runEnvironment(const std::string& id) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::strncmp(*e, "MORPHEUS_RUN_ID=", 16) != 0) env.emplace_back(*e);
  }
  env.push_back("MORPHEUS_RUN_ID=" + id);
  return env;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> p;
  p.reserve(strings.size() + 1);
  for (std::string& a : strings) p.push_back(a.data());
  p.push_back(nullptr);
  return p;
}

// A run id no earlier run can have written: the batch, the run, this process and the time.
std::string newRunId(const BatchRun& run) {
  static std::atomic<unsigned long> counter{0};
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  return fmt::format("{}-{}-{:x}-{:x}", run.index, ::getpid(), ns, counter++);
}

// Start one run; its pid, or -1 (the run is then marked error).
pid_t spawnRun(BatchRun& run, const RunnerOptions& opt) {
  const std::string dir = opt.out_dir + "/" + run.dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string log = dir + "/run.log";
  std::vector<std::string> args = {opt.exe, run.file[0] == '-' ? "./" + run.file : run.file, "--out=" + dir, "--quiet"};
  for (const std::string& s : run.sets) args.push_back("--set=" + s);
  run.run_id = newRunId(run);
  std::vector<std::string> env = runEnvironment(run.run_id);
  std::vector<char*> argv = pointers(args), envp = pointers(env);
  const pid_t batch = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) execRun(opt.exe.c_str(), argv.data(), envp.data(), log.c_str(), batch);
  if (pid < 0) {
    run.status = "error";
    run.exit_code = 4;
    run.message = fmt::format("cannot start {}: {}", opt.exe, std::strerror(errno));
    return -1;
  }
  return pid;
}

// Ctrl-Z (SIGTSTP) reaches the batch alone (the runs have their own process groups): the runs
// are stopped, then the batch itself; when it is continued (SIGCONT: fg, bg), so are they.
void suspendWithRuns(const std::map<pid_t, BatchRun*>& running) {
  for (const auto& [pid, run] : running) ::kill(pid, SIGSTOP);
  ::kill(::getpid(), SIGSTOP);  // returns once continued
  for (const auto& [pid, run] : running) ::kill(pid, SIGCONT);
}

}  // namespace

std::vector<BatchRun*> startOrder(const std::vector<BatchRun*>& runs) {
  std::vector<BatchRun*> order = runs;
  std::stable_sort(order.begin(), order.end(),
                   [](const BatchRun* a, const BatchRun* b) { return a->cost_estimate > b->cost_estimate; });
  return order;
}

namespace {

// Waits until one of the running processes may have ended, a signal arrives or timeout_ms pass.
// Each run's pidfd (Linux 5.3) becomes readable when its process exits, so the next run starts at
// once (a 10 ms poll lost up to 10 ms per run: 5 % of a 0.1 s run). A signal (stop, Ctrl-Z)
// interrupts poll. Without pidfds (an older kernel, ENOSYS), a 1 ms sleep.
void awaitRunsOrSignal(const std::map<pid_t, int>& pidfds, int timeout_ms) {
  std::vector<pollfd> fds;
  for (const auto& [pid, fd] : pidfds) {
    if (fd >= 0) fds.push_back(pollfd{fd, POLLIN, 0});
  }
  if (fds.size() < pidfds.size() || fds.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return;
  }
  ::poll(fds.data(), fds.size(), timeout_ms);  // EINTR (a signal) or timeout: the caller looks again
}

}  // namespace

int runBatch(const std::vector<BatchRun*>& in_order, const RunnerOptions& opt) {
  // Longest first (LPT): the short runs fill the cores at the end instead of a long one running alone.
  const std::vector<BatchRun*> runs = startOrder(in_order);
  std::map<pid_t, BatchRun*> running;
  std::map<pid_t, std::chrono::steady_clock::time_point> started;
  std::map<pid_t, int> pidfds;  // -1 where pidfd_open failed
  std::size_t next = 0;
  int forwarded = 0, killed = 0;
  auto last_tick = std::chrono::steady_clock::now();
  for (;;) {
    const int sig = opt.stop_signal ? static_cast<int>(*opt.stop_signal) : 0;
    if (running.empty() && (sig != 0 || next == runs.size())) break;
    if (sig != 0 && forwarded == 0) {
      for (const auto& [pid, run] : running) ::kill(pid, sig);
      forwarded = sig;
    }
    if (opt.suspend_request && *opt.suspend_request != 0) {
      *opt.suspend_request = 0;
      suspendWithRuns(running);
    }
    if (opt.stop_count && *opt.stop_count >= 2 && killed == 0) {
      for (const auto& [pid, run] : running) ::kill(pid, SIGKILL);
      killed = 1;
    }
    while (sig == 0 && running.size() < static_cast<std::size_t>(std::max(1, opt.jobs)) && next < runs.size()) {
      BatchRun* run = runs[next++];
      const auto t0 = std::chrono::steady_clock::now();
      const pid_t pid = spawnRun(*run, opt);
      if (pid > 0) {
        running[pid] = run;
        started[pid] = t0;
        pidfds[pid] = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
      } else if (opt.on_done) {
        opt.on_done(*run);
      }
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      BatchRun* run = running[pid];
      running.erase(pid);
      readRunResult(*run, opt.out_dir + "/" + run->dir, status, run->run_id);
      run->process_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - started[pid]).count();
      started.erase(pid);
      if (pidfds.count(pid) && pidfds[pid] >= 0) ::close(pidfds[pid]);
      pidfds.erase(pid);
      // Killed by the signal the batch forwarded (before its handler was installed): stopped.
      if (run->status == "crashed" && forwarded != 0 && WIFSIGNALED(status) &&
          (WTERMSIG(status) == forwarded || WTERMSIG(status) == SIGKILL)) {
        run->status = "interrupted";
        run->message = fmt::format("stopped by signal {} (forwarded by the batch)", WTERMSIG(status));
      }
      if (opt.on_done) opt.on_done(*run);
      continue;
    }
    if (pid < 0 && errno == ECHILD) {  // cannot happen unless someone reaped our children
      for (auto& [p, run] : running) {
        run->status = "error";
        run->message = "the run's process vanished (reaped elsewhere)";
      }
      running.clear();
      for (const auto& [p, fd] : pidfds) if (fd >= 0) ::close(fd);
      pidfds.clear();
    }
    awaitRunsOrSignal(pidfds, 100);
    const auto now = std::chrono::steady_clock::now();
    if (opt.on_tick && now - last_tick > std::chrono::milliseconds(100)) {
      last_tick = now;
      opt.on_tick();
    }
  }
  return forwarded;
}

}  // namespace morpheus
