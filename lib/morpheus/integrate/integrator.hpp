// Time integration of the model over one control tick with the command held (zero-order hold).
//
// With exact actuators (the default, actuator_flow.hpp) CVODE integrates the 13 body states and
// keeps one history across all ticks. With the full 37-state integration it is restarted at every
// tick whose held input differs from the last one:
// CVodeReInit at t_k and a stop time at t_{k+1}, so the integrator never smooths across the jump
// of the held input. When the input and the state are unchanged at a tick, there is no jump and
// CVODE continues its history with the new stop time (exact same solution, no order-1 restart).
// Its counters are zeroed by every reinit, so IntegratorStats accumulates the per-tick increments. RK4 is a fixed-step
// reference with `substeps` steps per tick. ARKODE's explicit Runge-Kutta (ERKStep, Dormand-Prince
// 5(4)) is an option: with exact actuators it continues across ticks like CVODE (no reset while
// the state is the one it returned), else it is reset at every tick with the step size the last
// one ended with.
// Tool-tip contact (setContactSurface, docs/contact.md): CVODE locates the contact events by its
// own root finding, ARKODE ERK by the integrator's check after every step (ContactWatch: Illinois
// on the cubic Hermite dense output); both restart at each; RK4 splits a substep at the zero.
#pragma once

#include <csignal>
#include <memory>
#include <string>

#include "morpheus/model/actuator_flow.hpp"
#include "morpheus/model/contact.hpp"
#include "morpheus/model/dynamics.hpp"

namespace morpheus {

enum class IntegratorMethod { kCvodeAdams, kCvodeBdf, kArkodeErk, kRk4 };

const char* methodName(IntegratorMethod m);

struct IntegratorConfig {
  IntegratorMethod method = IntegratorMethod::kCvodeAdams;
  double rtol = 1e-10;         // CVODE/ARKODE relative tolerance
  double atol = 1e-10;         // absolute tolerance of every state component in SI units; with
                               // exact actuators the position's relative part uses 1 m for |p_W|
                               // and L_B's atol is atol times the smallest principal moment of
                               // inertia (the same bound on w_B)
  double max_step = 0.0;       // s, CVODE maximum internal step; 0 = no limit beyond the tick
  long max_steps = 5000;       // CVODE internal steps allowed per tick
  int substeps = 10;           // RK4 steps per tick
  // CVODE's maximum method order; 0: automatic, i.e. 3 for Adams with exact actuators (its
  // history spans a kink of the solution at every tick boundary, where higher orders do not
  // pay: measured 5 % fewer instructions at the same accuracy), else CVODE's default (12 Adams,
  // 5 BDF).
  int max_order = 0;
  // Keep CVODE's history across a tick boundary where nothing jumps: with exact actuators when
  // the state is the one the last tick left (whatever the command), with the full state when
  // also the held input did not change. ARKODE with exact actuators likewise continues (its
  // step-size controller and Dormand-Prince's first-same-as-last stage) instead of a reset.
  // false restarts at every tick.
  bool continue_history = true;
  // Start each restart with the first step the previous restart took instead of CVODE's
  // estimate (saves its step-size search; the error test still applies).
  bool reuse_initial_step = true;
  // CVODE and ARKODE: solve the first-order actuator lags in closed form within each tick and
  // integrate only the 13 body states, with the total angular momentum in place of w_B
  // (actuator_flow.hpp). The body right-hand side is then continuous across ticks, so CVODE
  // keeps its history when the held command changes. Ignored (full 37-state integration) for
  // second-order servos and ideal actuators; RK4 always integrates the full state.
  bool exact_actuators = true;
  // Serial N_Vector kernels compiled here instead of Debian's unoptimised ones (nvector_ops.hpp).
  // Not a scenario key: it changes speed only (tests and benchmarks compare the two).
  bool fast_vector_ops = true;
};

struct IntegratorStats {
  long ticks = 0;              // advance() calls
  long steps = 0;              // internal steps (RK4: substeps)
  long rhs_evals = 0;          // right-hand-side evaluations, including finite-difference Jacobians
  long error_test_failures = 0;
  long nonlinear_failures = 0; // nonlinear-solver convergence failures
  long jacobian_evals = 0;     // BDF only
  long restarts = 0;           // CVODE reinitialisations (input or state changed at a tick, or a
                               // second-order servo met a constraint within one, or a contact event)
  bool exact_actuators = false;  // the reduced, exact-actuator formulation was used
  long contact_events = 0;     // contact event-function zeros located (onset, release, force
                               // reaching zero, the tip leaving the patch's ball), each counted once
  long patch_refreshes = 0;    // ContactSurface::refreshPatch calls (tick starts and events [2])
};

// The last contact events located within the ticks (root finding; RK4: its own search), oldest
// first, in a fixed ring (no allocation).
struct ContactEvent {
  double t = 0.0;      // s
  int function = -1;   // what crossed zero (contactEventKind): 0 a gap, 1 a force zero, 2 the ball left
  int plane = -1;      // the patch's plane (index into ContactPatch::planes; -1 for the ball)
  int direction = 0;   // +1 the function rose through zero, -1 it fell
};
struct ContactEventLog {
  static constexpr int kCapacity = 64;
  long count = 0;      // events ever recorded
  ContactEvent ring[kCapacity];
  int size() const { return static_cast<int>(count < kCapacity ? count : kCapacity); }
  // i-th oldest retained event, 0 <= i < size()
  const ContactEvent& at(int i) const {
    const long first = count < kCapacity ? 0 : count - kCapacity;
    return ring[(first + i) % kCapacity];
  }
  void add(double t, int function, int plane, int direction) {
    ring[count % kCapacity] = ContactEvent{t, function, plane, direction};
    ++count;
  }
};

class Integrator {
 public:
  Integrator(const Model& model, const IntegratorConfig& config);
  ~Integrator();
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // Integrate x from t0 to t1 with cmd held. Returns false on integrator failure; error()
  // then describes it (CVODE's flag name and message).
  bool advance(double t0, double t1, const ActuatorCommand& cmd, StateVector& x);

  // A flag set asynchronously (a signal handler) to stop: CVODE and ARKODE then return from
  // inside the tick at their next right-hand-side evaluation (a volatile load per evaluation),
  // advance() returns false with stopped() true and x as it was at t0. RK4 ticks are short
  // (at most 1e5 steps) and stop at the next tick.
  void setStopFlag(const volatile std::sig_atomic_t* flag);
  bool stopped() const { return stopped_; }  // the last advance() was cut short by the stop flag

  // Tool-tip contact (model/contact.hpp, docs/contact.md) with `surface`; nullptr (the default)
  // turns it off. Contact acts when the model has a tool (params.tool.contact.enabled) and a
  // surface is set; otherwise every method is bitwise the contact-free one. The integrator owns
  // the patch the right-hand side uses: at the start of every tick it calls
  // surface->refreshPatch(p_T, r, patch) when the patch is invalid or the tip centre p_T is
  // outside its validity ball, and within a tick at the event where the tip leaves the ball
  // (the integrator then restarts there). `surface` must outlive the integrator (or the next
  // call). Call between ticks; it allocates (the root finders' memory), advance() does not.
  void setContactSurface(const ContactSurface* surface);
  // The right-hand side changed at a tick (an actuator fault, model/faults.hpp): CVODE restarts at
  // the next advance() instead of continuing its history.
  void restartNextTick();
  // The patch the last tick ended with (and the next tick starts from, unless refreshed):
  // nullptr while contact does not act. For a log row at a tick, rhs(..., contactPatch()) gives
  // the wrench with its contact part and contactSampleAt(model, contactPatch(), x, sample) the
  // contact's force, penetration and state.
  const ContactPatch* contactPatch() const;
  // What advance() does first: refresh the patch for state x if it is invalid or x's tip is
  // outside its ball (true if refreshed). For the log row at t0, before the first tick.
  bool updateContactPatch(const StateVector& x);
  bool contactOn() const { return surface_ != nullptr && model_.params.tool.contact.enabled; }
  const ContactEventLog& contactEventLog() const { return contact_log_; }

  const IntegratorStats& stats() const { return stats_; }
  const std::string& error() const { return error_; }
  const IntegratorConfig& config() const { return config_; }
  // True if a change of the held command does not interrupt the integrator's history (exact
  // actuators with CVODE): the caller should then leave the state alone at such ticks (no
  // quaternion renormalisation unless it has drifted), since any change of it forces a restart.
  bool keepsHistoryAcrossInputChanges() const;

 private:
  struct Cvode;
  struct Erk;
  bool advanceErk(double t0, double t1, const ActuatorCommand& cmd, StateVector& x);
  bool advanceRk4(double t0, double t1, const ActuatorCommand& cmd, StateVector& x);
  bool advanceCvode(double t0, double t1, const ActuatorCommand& cmd, StateVector& x);
  void addCvodeStats();  // add CVODE's counters since the last call (or reinit) to stats_
  // Contact: refresh the patch if invalid or the tip of state x (full or reduced) is outside its
  // ball; true if refreshed.
  bool refreshPatchIfOutside(const double* x);
  void refreshPatchAt(const double* x);
  // A root of the contact events at t (rootsfound from the solver): log, refresh at [2].
  void onContactRoots(double t, const int* rootsfound, const double* y);
  // A contact root returned by CVODE or ARKODE (its GetRootInfo function): the same path for both.
  void onSolverRoots(double t, const double* y, void* mem, int (*root_info)(void*, int*));
  void rk4Step(const ActuatorCommand& cmd, double h, const ContactPatch* patch, const StateVector& x0,
               StateVector& x) const;
  void rk4SubstepWithEvents(const ActuatorCommand& cmd, double t, double h, StateVector& x, double* g_start);
  const ContactSurface* surface_ = nullptr;
  ContactPatch patch_;
  ContactEventLog contact_log_;
  long rk4_event_evals_ = 0;  // extra RK4 steps taken to locate contact events
  const Model& model_;
  IntegratorConfig config_;
  IntegratorStats stats_;
  std::string error_;
  bool stopped_ = false;
  std::unique_ptr<Cvode> cvode_;
  std::unique_ptr<Erk> erk_;
};

}  // namespace morpheus
