#include "morpheus/integrate/integrator.hpp"

#include "morpheus/integrate/nvector_ops.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace morpheus {

const char* methodName(IntegratorMethod m) {
  switch (m) {
    case IntegratorMethod::kCvodeAdams:
      return "cvode_adams";
    case IntegratorMethod::kCvodeBdf:
      return "cvode_bdf";
    case IntegratorMethod::kArkodeErk:
      return "arkode_erk";
    case IntegratorMethod::kRk4:
      return "rk4";
  }
  return "?";
}

// Error weights of the reduced state, ewt_i = 1 / (rtol |y_i| + atol_i), except that
//  - position gets rtol x 1 m in place of rtol |p_W|: its error should not depend on how far the
//    vehicle is from the world origin (a relative tolerance on an absolute position lets a flight
//    at 50 m accumulate 50 times the error of one at 1 m);
//  - L_B (N m s) gets atol times the smallest principal moment of inertia, so that the bound it
//    puts on w_B is no looser than atol (rad/s).
struct ReducedWeights {
  static constexpr double kPositionScale = 1.0;  // m, stands in for |p_W| in the relative part
  double rtol = 1e-10, atol = 1e-10, atol_L = 1e-10;
  ReducedWeights() = default;
  ReducedWeights(const Model& model, const IntegratorConfig& config)
      : rtol(config.rtol),
        atol(config.atol),
        atol_L(config.atol * Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(model.J_B).eigenvalues().minCoeff()) {}
  void apply(const double* y, double* ewt) const {
    for (int k = ridx::kP; k < ridx::kP + 3; ++k) ewt[k] = 1.0 / (rtol * kPositionScale + atol);
    for (int k = ridx::kV; k < ridx::kL; ++k) ewt[k] = 1.0 / (rtol * std::abs(y[k]) + atol);
    for (int k = ridx::kL; k < ridx::kSize; ++k) ewt[k] = 1.0 / (rtol * std::abs(y[k]) + atol_L);
  }
};

// Second-order servo constraint events (dynamics.hpp), located after every internal step on the
// solver's dense output. (CVODE's and ARKODE's own root finding does the same, but Debian's
// unoptimised SUNDIALS spent 16 % of a second-order-servo flip's instructions in it; here it costs
// one evaluation of the event functions per step, and a bisection at an actual event.)
struct ServoEvents {
  double g_lo[kNumServoEvents] = {};  // the event functions at the start of the current step
  N_Vector y_event = nullptr;         // work vector (owned by the solver's struct)

  void start(const Model& m, const double* y) { servoConstraintEvents(m, y, g_lo); }
  bool crossed(const double* g) const {
    for (int i = 0; i < kNumServoEvents; ++i) {
      if (g_lo[i] < 0.0 && g[i] >= 0.0) return true;
    }
    return false;
  }
  // After a step [t_lo, t_hi] that left y: if an event function crossed zero upward, find the
  // earliest crossing by bisection on the dense output (dky(t, out) fills out with y(t)), put the
  // state there, projected, into y and return true with t_hi moved to the event. The next step
  // starts from the returned state either way.
  template <class Dky>
  bool afterStep(const Model& m, double t_lo, double& t_hi, double* y, int n, Dky dky) {
    double g[kNumServoEvents];
    servoConstraintEvents(m, y, g);
    const bool hit = crossed(g);
    if (hit) {
      double* ye = N_VGetArrayPointer(y_event);
      for (int it = 0; it < 64 && t_hi - t_lo > 4.0 * DBL_EPSILON * std::max(std::abs(t_hi), 1.0); ++it) {
        const double t_mid = 0.5 * (t_lo + t_hi);
        if (dky(t_mid, y_event) != 0) break;
        servoConstraintEvents(m, ye, g);
        (crossed(g) ? t_hi : t_lo) = t_mid;
      }
      if (dky(t_hi, y_event) == 0) std::copy(ye, ye + n, y);
      projectServoStates(m, y);
    }
    start(m, y);
    return hit;
  }
};

// Contact events located by the integrator itself after every internal step (ARKODE): the
// event functions at the step's end against their values at its start, and at a sign change
// the earliest zero on the solver's dense output by the Illinois variant of regula falsi (as
// the RK4 path does on its one-step map). SUNDIALS's own root finding checks and interpolates
// at both ends of every step and every call (its rootfinding was 15 % of the water tower's
// instructions); here a step without an event costs one evaluation of the event functions.
struct ContactWatch {
  double g_lo[kNumContactEvents] = {};  // the event functions at the start of the current step
  N_Vector y_event = nullptr;           // work vector (owned by the solver's struct)
};

namespace {
// Contact event function i changed sign from a to b in the direction it is watched (the gaps and
// the force zeros both ways, the validity ball only when the tip leaves it).
inline bool contactCrossed(int i, double a, double b) {
  const bool down = a > 0.0 && b <= 0.0, up = a < 0.0 && b >= 0.0;
  return contactEventKind(i) == 2 ? down : (down || up);
}

// After a step [t_lo, t_hi] that left y, with w.g_lo the functions at t_lo: if a function crossed
// zero, find the earliest zero (the far side of it, to 4 ulp of t), put the state there into y,
// move t_hi to it and set found[i] (+1 rising, -1 falling, else 0) for every function crossed by
// then; return true. events(t, y, g) evaluates the functions, dky(t, out) the dense output.
template <class Events, class Dky>
bool locateContactEvent(ContactWatch& w, double t_lo, double& t_hi, double* y, int n, Events events, Dky dky,
                        int* found) {
  double g_hi[kNumContactEvents], gm[kNumContactEvents];
  events(t_hi, y, g_hi);
  double* ye = N_VGetArrayPointer(w.y_event);
  double t_best = INFINITY;
  for (int i = 0; i < kNumContactEvents; ++i) {
    if (!contactCrossed(i, w.g_lo[i], g_hi[i])) continue;
    double lo = t_lo, hi = t_hi, f_lo = w.g_lo[i], f_hi = g_hi[i];
    int side = 0;  // Illinois: the end kept twice in a row has its value halved
    for (int it = 0; it < 100 && hi - lo > 4.0 * DBL_EPSILON * std::max(std::abs(t_hi), 1.0); ++it) {
      double tm = hi - f_hi * (hi - lo) / (f_hi - f_lo);
      if (!(tm > lo && tm < hi)) tm = 0.5 * (lo + hi);
      if (dky(tm, w.y_event) != 0) break;
      events(tm, ye, gm);
      if (contactCrossed(i, w.g_lo[i], gm[i])) {
        hi = tm;
        f_hi = gm[i];
        if (side == -1) f_lo *= 0.5;
        side = -1;
      } else {
        lo = tm;
        f_lo = gm[i];
        if (side == 1) f_hi *= 0.5;
        side = 1;
      }
    }
    t_best = std::min(t_best, hi);
  }
  if (!(t_best < INFINITY)) {
    std::copy(g_hi, g_hi + kNumContactEvents, w.g_lo);
    return false;
  }
  if (t_best < t_hi && dky(t_best, w.y_event) == 0) {
    std::copy(ye, ye + n, y);
    t_hi = t_best;
    events(t_hi, y, g_hi);
  }
  for (int i = 0; i < kNumContactEvents; ++i) {
    found[i] = contactCrossed(i, w.g_lo[i], g_hi[i]) ? (g_hi[i] > w.g_lo[i] ? 1 : -1) : 0;
  }
  return true;
}
}  // namespace

// What CVODE's and ARKODE's callbacks share (one path for both solvers): the right-hand side of
// whichever state is integrated, the contact event functions, the error weights, the
// finite-difference Jacobian, the stop request and the error text. The solvers' user data is
// this base.
struct SolverCallbacks {
  const Model* model = nullptr;
  int n = idx::kSize;                    // the solver's state size: idx::kSize, or ridx::kSize when reduced
  bool reduced = false;                  // exact actuators: y is the reduced body state
  ActuatorFlow flow;                     // reduced: the actuators over the current tick
  ActuatorCommand cmd;                   // the input held over the current (or the last) tick
  const ContactPatch* patch = nullptr;   // contact: the integrator's patch, else nullptr
  ReducedWeights weights;                // reduced: error weights
  const volatile std::sig_atomic_t* stop = nullptr;  // Integrator::setStopFlag
  bool stopped = false;                  // the RHS refused to go on (stop set)
  long jac_rhs_evals = 0;                // RHS evaluations made by jacFn
  char last_error[512] = {0};

  void* userData() { return this; }
  static SolverCallbacks* of(void* user_data) { return static_cast<SolverCallbacks*>(user_data); }

  // The right-hand side of whichever state the solver integrates.
  void eval(double t, const double* y, double* ydot) const {
    if (reduced) {
      reducedRhs(*model, flow, t, y, ydot, patch);
    } else {
      rhs(*model, cmd, y, ydot, nullptr, nullptr, patch);
    }
  }
  static int rhsFn(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    SolverCallbacks* self = of(user_data);
    // A stop request: an unrecoverable RHS failure makes the solver return at once.
    if (self->stop && *self->stop) {
      self->stopped = true;
      return -1;
    }
    self->eval(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
  }
  // The contact event functions at (t, y) of whichever state the solver integrates.
  void contactEvents(double t, const double* y, double* g) const {
    if (reduced) {
      reducedContactEvents(*model, flow, t, y, *patch, g);
    } else {
      contactEventsAt(*model, *patch, y, g);
    }
  }
  // The contact events (only registered while contact acts).
  static int rootFn(sunrealtype t, N_Vector y, sunrealtype* g, void* user_data) {
    of(user_data)->contactEvents(t, N_VGetArrayPointer(y), g);
    return 0;
  }
  static int ewtFn(N_Vector y, N_Vector ewt, void* user_data) {
    of(user_data)->weights.apply(N_VGetArrayPointer(y), N_VGetArrayPointer(ewt));
    return 0;
  }
  // Forward-difference Jacobian into CVODE's dense matrix, using CVODE's work vectors: the same
  // as CVODE's internal difference quotient, without the N_Vector it allocates per evaluation.
  static int jacFn(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user_data, N_Vector tmp1,
                   N_Vector /*tmp2*/, N_Vector /*tmp3*/) {
    SolverCallbacks* self = of(user_data);
    double* yd = N_VGetArrayPointer(y);
    const double* f0 = N_VGetArrayPointer(fy);
    double* f1 = N_VGetArrayPointer(tmp1);
    const double sqrt_eps = 1.4901161193847656e-08;  // sqrt(DBL_EPSILON)
    const int n = self->n;
    for (int j = 0; j < n; ++j) {
      const double yj = yd[j];
      const double h = sqrt_eps * std::max(std::abs(yj), 1e-3);
      yd[j] = yj + h;
      self->eval(t, yd, f1);
      yd[j] = yj;
      double* col = SUNDenseMatrix_Column(J, j);
      for (int i = 0; i < n; ++i) col[i] = (f1[i] - f0[i]) / h;
    }
    self->jac_rhs_evals += n;
    return 0;
  }
  static void errFn(int code, const char* module, const char* function, char* msg, void* user_data) {
    SolverCallbacks* self = of(user_data);
    std::snprintf(self->last_error, sizeof(self->last_error), "%s (%s, %s, code %d)", msg, module, function, code);
  }
};

// RAII owner of every SUNDIALS object; destroyed in reverse order of creation.
struct Integrator::Cvode : SolverCallbacks {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  void* mem = nullptr;
  ServoEvents events;                    // second-order servos: their constraint events
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  StateVector x_last;                    // reduced: the full state the last tick returned
  Eigen::Vector3d wind_last = Eigen::Vector3d::Zero();  // the wind held over the last tick (Model::wind_W)
  double t_last = 0.0;                   // where the last tick ended
  double h0_last = 0.0;                  // first step taken after the last restart, s
  bool initialized = false;              // CVODE holds a valid history ending at t_last
  struct Counters {
    long steps = 0, rhs = 0, etf = 0, ncf = 0, lin_rhs = 0, jac = 0;
  } base;                                // CVODE's counters at the end of the previous tick

  ~Cvode() {
    if (mem) CVodeFree(&mem);
    if (NLS) SUNNonlinSolFree(NLS);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (events.y_event) N_VDestroy(events.y_event);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

// RAII owner of the ARKODE ERKStep objects.
struct Integrator::Erk : SolverCallbacks {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  void* mem = nullptr;
  ServoEvents events;    // second-order servos: their constraint events
  ContactWatch contact;  // contact: its events (not ARKODE's root finding)
  double h_next = 0.0;  // s, the step the previous tick would have taken next
  long base_steps = 0, base_rhs = 0, base_etf = 0;  // ARKODE's counters after the previous tick
  // Continuing across a tick (as Cvode): ARKODE's state ends at t_last with the full state
  // x_last (reduced only), and nothing has changed the right-hand side since.
  StateVector x_last;
  Eigen::Vector3d wind_last = Eigen::Vector3d::Zero();
  double t_last = 0.0;
  bool initialized = false;
  ~Erk() {
    if (mem) ERKStepFree(&mem);
    if (contact.y_event) N_VDestroy(contact.y_event);
    if (events.y_event) N_VDestroy(events.y_event);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

namespace {
void check(int flag, const char* what) {
  if (flag != 0) throw std::runtime_error(std::string("SUNDIALS setup failed in ") + what);
}

// A SUNDIALS context and a state vector of n entries holding a valid state (unit quaternion;
// the full and the reduced state have it at the same index).
void createContextAndVector(SUNContext& ctx, N_Vector& y, int n, bool fast_ops) {
  check(SUNContext_Create(nullptr, &ctx), "SUNContext_Create");
  y = N_VNew_Serial(n, ctx);
  if (!y) throw std::runtime_error("N_VNew_Serial failed");
  if (fast_ops) installFastSerialOps(y);  // before any solver clones y
  N_VConst(0.0, y);
  NV_Ith_S(y, idx::kQ) = 1.0;
}
}  // namespace

Integrator::Integrator(const Model& model, const IntegratorConfig& config) : model_(model), config_(config) {
  if (config_.method == IntegratorMethod::kRk4) return;
  if (config_.method == IntegratorMethod::kArkodeErk) {
    erk_ = std::make_unique<Erk>();
    Erk& e = *erk_;
    e.model = &model_;
    e.reduced = config_.exact_actuators && hasExactActuatorFlow(model_);
    e.n = e.reduced ? ridx::kSize : idx::kSize;
    stats_.exact_actuators = e.reduced;
    createContextAndVector(e.ctx, e.y, e.reduced ? ridx::kSize : idx::kSize, config_.fast_vector_ops);
    if (hasServoConstraints(model_)) e.events.y_event = N_VClone(e.y);
    e.contact.y_event = N_VClone(e.y);
    e.mem = ERKStepCreate(&SolverCallbacks::rhsFn, 0.0, e.y, e.ctx);
    if (!e.mem) throw std::runtime_error("ERKStepCreate failed");
    check(ERKStepSetErrHandlerFn(e.mem, &SolverCallbacks::errFn, e.userData()), "ERKStepSetErrHandlerFn");
    if (e.reduced) {
      e.weights = ReducedWeights(model_, config_);
      check(ERKStepWFtolerances(e.mem, &SolverCallbacks::ewtFn), "ERKStepWFtolerances");
    } else {
      check(ERKStepSStolerances(e.mem, config_.rtol, config_.atol), "ERKStepSStolerances");
    }
    check(ERKStepSetUserData(e.mem, e.userData()), "ERKStepSetUserData");
    check(ERKStepSetTableNum(e.mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
    // Cubic Hermite dense output (from the values and derivatives at a step's two ends, which
    // Dormand-Prince has: first same as last) instead of ARKODE's default quartic, which costs a
    // right-hand-side evaluation inside the step at every call: ARKODE interpolates at every
    // stop time (every tick) even when the step ends there. The dense output serves the contact
    // and servo events' location (their tests hold to the same tolerances).
    check(ERKStepSetInterpolantDegree(e.mem, 3), "ERKStepSetInterpolantDegree");
    check(ERKStepSetMaxNumSteps(e.mem, config_.max_steps), "ERKStepSetMaxNumSteps");
    if (config_.max_step > 0.0) check(ERKStepSetMaxStep(e.mem, config_.max_step), "ERKStepSetMaxStep");
    return;
  }
  cvode_ = std::make_unique<Cvode>();
  Cvode& c = *cvode_;
  c.model = &model_;
  c.reduced = config_.exact_actuators && hasExactActuatorFlow(model_);
  c.n = c.reduced ? ridx::kSize : idx::kSize;
  stats_.exact_actuators = c.reduced;
  createContextAndVector(c.ctx, c.y, c.n, config_.fast_vector_ops);
  if (hasServoConstraints(model_)) c.events.y_event = N_VClone(c.y);
  const bool adams = config_.method == IntegratorMethod::kCvodeAdams;
  c.mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, c.ctx);
  if (!c.mem) throw std::runtime_error("CVodeCreate failed");
  check(CVodeSetErrHandlerFn(c.mem, &SolverCallbacks::errFn, c.userData()), "CVodeSetErrHandlerFn");
  check(CVodeInit(c.mem, &SolverCallbacks::rhsFn, 0.0, c.y), "CVodeInit");
  if (c.reduced) {
    c.weights = ReducedWeights(model_, config_);
    check(CVodeWFtolerances(c.mem, &SolverCallbacks::ewtFn), "CVodeWFtolerances");
  } else {
    check(CVodeSStolerances(c.mem, config_.rtol, config_.atol), "CVodeSStolerances");
  }
  check(CVodeSetUserData(c.mem, c.userData()), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(c.mem, config_.max_steps), "CVodeSetMaxNumSteps");
  if (config_.max_step > 0.0) check(CVodeSetMaxStep(c.mem, config_.max_step), "CVodeSetMaxStep");
  const int max_order = config_.max_order > 0 ? config_.max_order : (adams && c.reduced ? 3 : 0);
  if (max_order > 0) check(CVodeSetMaxOrd(c.mem, max_order), "CVodeSetMaxOrd");
  if (adams) {
    // The body and actuator lags of tens of ms are non-stiff: fixed-point iteration, no Jacobian.
    c.NLS = SUNNonlinSol_FixedPoint(c.y, 0, c.ctx);
    if (!c.NLS) throw std::runtime_error("SUNNonlinSol_FixedPoint failed");
    check(CVodeSetNonlinearSolver(c.mem, c.NLS), "CVodeSetNonlinearSolver");
  } else {
    c.A = SUNDenseMatrix(c.n, c.n, c.ctx);
    c.LS = SUNLinSol_Dense(c.y, c.A, c.ctx);
    if (!c.A || !c.LS) throw std::runtime_error("dense linear solver creation failed");
    check(CVodeSetLinearSolver(c.mem, c.LS, c.A), "CVodeSetLinearSolver");
    check(CVodeSetJacFn(c.mem, &SolverCallbacks::jacFn), "CVodeSetJacFn");
  }
}

Integrator::~Integrator() = default;

void Integrator::setStopFlag(const volatile std::sig_atomic_t* flag) {
  if (cvode_) cvode_->stop = flag;
  if (erk_) erk_->stop = flag;
}

// The contact event functions' root directions: the gap and the force's zero both ways, the
// validity ball only when the tip leaves it.
namespace {
constexpr int rootDirection(int i) { return contactEventKind(i) == 2 ? -1 : 0; }
}  // namespace

void Integrator::setContactSurface(const ContactSurface* surface) {
  surface_ = surface;
  patch_ = ContactPatch{};
  const bool on = contactOn();
  const int n = on ? kNumContactEvents : 0;
  int dirs[kNumContactEvents];  // SUNDIALS takes a non-const array
  for (int i = 0; i < kNumContactEvents; ++i) dirs[i] = rootDirection(i);
  if (cvode_) {
    cvode_->patch = on ? &patch_ : nullptr;
    check(CVodeRootInit(cvode_->mem, n, on ? &SolverCallbacks::rootFn : nullptr), "CVodeRootInit");
    if (on) check(CVodeSetRootDirection(cvode_->mem, dirs), "CVodeSetRootDirection");
    if (on) check(CVodeSetNoInactiveRootWarn(cvode_->mem), "CVodeSetNoInactiveRootWarn");
    cvode_->initialized = false;  // the right-hand side changed: restart at the next tick
  }
  if (erk_) {  // its events are located by advanceErk (ContactWatch)
    erk_->initialized = false;
    erk_->patch = on ? &patch_ : nullptr;
  }
}

void Integrator::restartNextTick() {
  if (cvode_) cvode_->initialized = false;
  if (erk_) erk_->initialized = false;
}

const ContactPatch* Integrator::contactPatch() const { return contactOn() ? &patch_ : nullptr; }

bool Integrator::updateContactPatch(const StateVector& x) {
  if (!refreshPatchIfOutside(x.data())) return false;
  // A new patch changes the right-hand side: CVODE and ARKODE restart at the next tick.
  if (cvode_) cvode_->initialized = false;
  if (erk_) erk_->initialized = false;
  return true;
}

void Integrator::refreshPatchAt(const double* x) {
  surface_->refreshPatch(tipPositionW(model_, x), model_.params.tool.contact.tip_radius, patch_);
  ++stats_.patch_refreshes;
}

bool Integrator::refreshPatchIfOutside(const double* x) {
  if (!contactOn()) return false;
  if (patch_.valid && !(patch_.radius <= (tipPositionW(model_, x) - patch_.centre_W).norm())) return false;
  refreshPatchAt(x);
  return true;
}

void Integrator::onContactRoots(double t, const int* rootsfound, const double* y) {
  for (int i = 0; i < kNumContactEvents; ++i) {
    if (rootsfound[i] == 0) continue;
    contact_log_.add(t, contactEventKind(i), contactEventPlane(i), rootsfound[i]);
    ++stats_.contact_events;
  }
  if (rootsfound[kContactBallEvent] != 0) refreshPatchAt(y);
}

void Integrator::onSolverRoots(double t, const double* y, void* mem, int (*root_info)(void*, int*)) {
  int found[kNumContactEvents] = {};
  root_info(mem, found);
  onContactRoots(t, found, y);
}

bool Integrator::keepsHistoryAcrossInputChanges() const {
  return ((cvode_ && cvode_->reduced) || (erk_ && erk_->reduced)) && config_.continue_history;
}

bool Integrator::advance(double t0, double t1, const ActuatorCommand& cmd, StateVector& x) {
  ++stats_.ticks;
  stopped_ = false;
  updateContactPatch(x);
  if (config_.method == IntegratorMethod::kRk4) return advanceRk4(t0, t1, cmd, x);
  if (erk_) return advanceErk(t0, t1, cmd, x);
  return advanceCvode(t0, t1, cmd, x);
}

// One RK4 step of length h from x0 into x (x may be x0), then the servo projection; `patch` as
// for rhs().
void Integrator::rk4Step(const ActuatorCommand& cmd, double h, const ContactPatch* patch, const StateVector& x0,
                         StateVector& x) const {
  StateVector k1, k2, k3, k4, tmp;
  // The gimbal angles' sines and cosines once per step; the stages, a fraction of a step away,
  // get theirs by angle addition (gimbalTrigFrom: the same values to rounding).
  GimbalTrig g0, g;
  gimbalTrig(x0.data(), g0);
  rhs(model_, cmd, x0.data(), k1.data(), nullptr, &g0, patch);
  tmp = x0 + 0.5 * h * k1;
  gimbalTrigFrom(tmp.data(), x0.data(), g0, g);
  rhs(model_, cmd, tmp.data(), k2.data(), nullptr, &g, patch);
  tmp = x0 + 0.5 * h * k2;
  gimbalTrigFrom(tmp.data(), x0.data(), g0, g);
  rhs(model_, cmd, tmp.data(), k3.data(), nullptr, &g, patch);
  tmp = x0 + h * k3;
  gimbalTrigFrom(tmp.data(), x0.data(), g0, g);
  rhs(model_, cmd, tmp.data(), k4.data(), nullptr, &g, patch);
  if (&x == &x0) {
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  } else {
    x = x0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  // Second-order servo constraints: the step may cross a stop or the rate limit (its stages
  // straddle the kink); project onto the constraint set, the impact at the step's end.
  projectServoStates(model_, x.data());
}

// Fixed-step RK4 on the full state: `substeps` steps per tick; with contact, a step in which a
// contact event function changes sign is split at the zero (rk4SubstepWithEvents).
bool Integrator::advanceRk4(double t0, double t1, const ActuatorCommand& cmd, StateVector& x) {
  const int n = config_.substeps;
  const double h = (t1 - t0) / n;
  const long evals_before = rk4_event_evals_;
  if (contactOn()) {
    double g[kNumContactEvents];
    contactEventsAt(model_, patch_, x.data(), g);
    for (int s = 0; s < n; ++s) rk4SubstepWithEvents(cmd, t0 + s * h, h, x, g);
  } else {
    for (int s = 0; s < n; ++s) rk4Step(cmd, h, nullptr, x, x);
  }
  stats_.steps += n;
  stats_.rhs_evals += 4L * n + 4L * (rk4_event_evals_ - evals_before);
  return true;
}


// One RK4 step [t, t + h] that stops at the contact events: when an event function changes sign
// over the step, the zero is located on the one-step map tau -> RK4(x0, tau) (the same map RK4
// would follow within the step) by the Illinois variant of regula falsi, the step is taken to
// the far side of the zero (the function's new sign), the event is logged (at [2] the patch is
// refreshed), and the rest of the step is integrated from there the same way. g_start holds the
// event functions at the step's start and receives them at its end.
void Integrator::rk4SubstepWithEvents(const ActuatorCommand& cmd, double t, double h, StateVector& x,
                                      double* g_start) {
  constexpr int kMaxEventsPerStep = 8;
  double left = h;
  for (int ev = 0;; ++ev) {
    const StateVector x0 = x;
    rk4Step(cmd, left, &patch_, x0, x);
    double g_end[kNumContactEvents];
    contactEventsAt(model_, patch_, x.data(), g_end);
    // The earliest zero over the functions that crossed.
    double tau_best = INFINITY;
    int which = -1, dir = 0;
    for (int i = 0; i < kNumContactEvents && ev < kMaxEventsPerStep; ++i) {
      if (!contactCrossed(i, g_start[i], g_end[i])) continue;
      double lo = 0.0, hi = left, g_lo = g_start[i], g_hi = g_end[i];
      int side = 0;  // Illinois: the end kept twice in a row has its value halved
      StateVector xm;
      for (int it = 0; it < 100 && hi - lo > 2.0 * DBL_EPSILON * std::max(std::abs(t) + hi, 1e-3); ++it) {
        double tm = hi - g_hi * (hi - lo) / (g_hi - g_lo);
        if (!(tm > lo && tm < hi)) tm = 0.5 * (lo + hi);
        rk4Step(cmd, tm, &patch_, x0, xm);
        ++rk4_event_evals_;
        double gm[kNumContactEvents];
        contactEventsAt(model_, patch_, xm.data(), gm);
        if (gm[i] == 0.0) {
          hi = tm;
          break;
        }
        if (contactCrossed(i, g_start[i], gm[i])) {
          hi = tm;
          g_hi = gm[i];
          if (side == -1) g_lo *= 0.5;
          side = -1;
        } else {
          lo = tm;
          g_lo = gm[i];
          if (side == 1) g_hi *= 0.5;
          side = 1;
        }
      }
      if (hi < tau_best) {
        tau_best = hi;
        which = i;
        dir = g_end[i] > g_start[i] ? 1 : -1;
      }
    }
    if (which < 0) {
      std::copy(g_end, g_end + kNumContactEvents, g_start);
      return;
    }
    if (tau_best < left) {
      rk4Step(cmd, tau_best, &patch_, x0, x);
      ++rk4_event_evals_;
    }
    contact_log_.add(t + (h - left) + tau_best, contactEventKind(which), contactEventPlane(which), dir);
    ++stats_.contact_events;
    if (which == kContactBallEvent) refreshPatchAt(x.data());
    contactEventsAt(model_, patch_, x.data(), g_start);
    left -= tau_best;
    if (!(left > 0.0)) return;
  }
}

// CVODE over one tick: continue the history or restart, then step to t1 (one step at a time,
// with the servo events checked, when second-order servos are in use).
bool Integrator::advanceCvode(double t0, double t1, const ActuatorCommand& cmd, StateVector& x) {
  Cvode& c = *cvode_;
  double* y = N_VGetArrayPointer(c.y);
  // Continue CVODE's history when nothing jumped: t0 where the last tick ended, the state as
  // the last tick left it, and (full state only) the same held input, bitwise. With exact
  // actuators a new input does not make the body right-hand side jump (actuator_flow.hpp).
  // Otherwise restart (reinit) at t0.
  bool same_state = c.initialized && t0 == c.t_last;
  if (c.reduced) {
    for (int k = 0; same_state && k < idx::kSize; ++k) same_state = c.x_last[k] == x[k];
    c.flow.begin(model_, cmd, x.data(), t0);
  } else {
    if (same_state) same_state = sameCommand(cmd, c.cmd);
    for (int k = 0; same_state && k < idx::kSize; ++k) same_state = y[k] == x[k];
  }
  // A new held wind makes the drag jump at t0 (docs/wind.md): restart there too.
  if (model_.wind_W) {
    same_state = same_state && *model_.wind_W == c.wind_last;
    c.wind_last = *model_.wind_W;
  }
  c.cmd = cmd;
  int flag = CV_SUCCESS;
  if (!same_state || !config_.continue_history) {
    if (c.reduced) {
      toReduced(model_, x.data(), y);
    } else {
      for (int k = 0; k < idx::kSize; ++k) y[k] = x[k];
    }
    flag = CVodeReInit(c.mem, t0, c.y);
    // CVODE's own first-step estimate (cvHin) costs several RHS evaluations and norms at every
    // restart; the first step that the previous restart actually took is a good guess, and the
    // error test still guards it.
    // Known limit: the reused step never grows again (it is the first restart's estimate unless
    // CVODE had to cut it); CVODE still grows the steps within the tick.
    if (flag == CV_SUCCESS && config_.reuse_initial_step && c.h0_last > 0.0) {
      flag = CVodeSetInitStep(c.mem, std::min(c.h0_last, t1 - t0));
    }
    c.base = {};
    ++stats_.restarts;
    c.initialized = true;
  }
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(c.mem, t1);
  sunrealtype t = t0;
  const bool events = c.events.y_event != nullptr;
  if (events) c.events.start(model_, y);
  while (flag >= 0 && t < t1) {
    const double t_lo = t;
    // With servo events one step at a time, each checked for an event.
    flag = CVode(c.mem, t1, c.y, &t, events ? CV_ONE_STEP : CV_NORMAL);
    const auto dky = [&c](double s, N_Vector out) { return CVodeGetDky(c.mem, s, 0, out); };
    // A second-order servo met a constraint within the step: restart at the event from the
    // projected state (the impact on a stop), unless at t1, where that state is returned.
    const bool hit = flag >= 0 && events && c.events.afterStep(model_, t_lo, t, y, c.n, dky);
    // A contact event (CVODE's root finding; ignored when a servo event came first: the restart
    // there finds it again): log it, refresh the patch at [2], and restart at the root so that
    // no step straddles the kink.
    const bool root = flag == CV_ROOT_RETURN && !hit;
    if (root) onSolverRoots(t, y, c.mem, &CVodeGetRootInfo);
    if ((hit || root) && t < t1) {
      addCvodeStats();
      flag = CVodeReInit(c.mem, t, c.y);
      if (flag == CV_SUCCESS) flag = CVodeSetStopTime(c.mem, t1);
      c.base = {};
      ++stats_.restarts;
    } else if (hit || root) {
      // Projected (or the patch refreshed) at t1: the next tick restarts from the state returned
      // instead of continuing CVODE's history.
      c.initialized = false;
    }
  }
  c.t_last = t1;
  if (flag >= 0 && config_.reuse_initial_step) {
    sunrealtype h0 = 0.0;
    if (CVodeGetActualInitStep(c.mem, &h0) == CV_SUCCESS && h0 > 0.0) c.h0_last = h0;
  }
  addCvodeStats();
  if (flag < 0) {
    c.initialized = false;
    if (c.stopped) {
      c.stopped = false;
      stopped_ = true;
      error_ = "stopped";
      return false;
    }
    char* name = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
    error_ = std::string("CVODE failed: ") + (name ? name : "?") + ": " + c.last_error;
    std::free(name);
    return false;
  }
  if (c.reduced) {
    fromReduced(model_, c.flow, t1, y, x.data());
    c.x_last = x;
  } else {
    for (int k = 0; k < idx::kSize; ++k) x[k] = y[k];
    projectServoStates(model_, x.data());  // (a change of x restarts the next tick)
  }
  return true;
}

void Integrator::addCvodeStats() {
  // CVODE's counters run since the last reinit: add what was added since the last call.
  Cvode& c = *cvode_;
  Cvode::Counters now;
  CVodeGetNumSteps(c.mem, &now.steps);
  CVodeGetNumRhsEvals(c.mem, &now.rhs);
  CVodeGetNumErrTestFails(c.mem, &now.etf);
  CVodeGetNumNonlinSolvConvFails(c.mem, &now.ncf);
  if (config_.method == IntegratorMethod::kCvodeBdf) {
    CVodeGetNumLinRhsEvals(c.mem, &now.lin_rhs);
    CVodeGetNumJacEvals(c.mem, &now.jac);
  }
  stats_.steps += now.steps - c.base.steps;
  stats_.rhs_evals += (now.rhs - c.base.rhs) + (now.lin_rhs - c.base.lin_rhs) + c.jac_rhs_evals;
  c.jac_rhs_evals = 0;
  stats_.error_test_failures += now.etf - c.base.etf;
  stats_.nonlinear_failures += now.ncf - c.base.ncf;
  stats_.jacobian_evals += now.jac - c.base.jac;
  c.base = now;
}

bool Integrator::advanceErk(double t0, double t1, const ActuatorCommand& cmd, StateVector& x) {
  Erk& e = *erk_;
  double* y = N_VGetArrayPointer(e.y);
  // With exact actuators the body right-hand side is continuous across a tick boundary whatever
  // the new command (actuator_flow.hpp): when the state is the one the last tick returned (and
  // the patch and the held wind are unchanged) ARKODE continues from its own state, keeping its
  // step-size controller and the first-same-as-last stage of Dormand-Prince (one RHS evaluation
  // per tick fewer than a reset). Otherwise it is reset at t0.
  bool same_state = e.reduced && config_.continue_history && e.initialized && t0 == e.t_last;
  for (int k = 0; same_state && k < idx::kSize; ++k) same_state = e.x_last[k] == x[k];
  if (model_.wind_W) {
    same_state = same_state && *model_.wind_W == e.wind_last;
    e.wind_last = *model_.wind_W;
  }
  e.cmd = cmd;
  if (e.reduced) e.flow.begin(model_, cmd, x.data(), t0);
  int flag = ARK_SUCCESS;
  if (!same_state) {
    if (e.reduced) {
      toReduced(model_, x.data(), y);
    } else {
      for (int k = 0; k < idx::kSize; ++k) y[k] = x[k];
    }
    flag = ERKStepReset(e.mem, t0, e.y);  // keeps every option; the counters run on
    ++stats_.restarts;
    if (flag == ARK_SUCCESS && e.h_next > 0.0) flag = ERKStepSetInitStep(e.mem, std::min(e.h_next, t1 - t0));
    e.initialized = true;
  }
  if (flag == ARK_SUCCESS) flag = ERKStepSetStopTime(e.mem, t1);
  sunrealtype t = t0;
  const bool events = e.events.y_event != nullptr;
  const bool contact = contactOn();
  if (events) e.events.start(model_, y);
  const auto contact_events = [&e](double s, const double* ys, double* g) { e.contactEvents(s, ys, g); };
  if (contact) contact_events(t, y, e.contact.g_lo);
  const int n = e.reduced ? ridx::kSize : idx::kSize;
  while (flag >= 0 && t < t1) {
    const double t_lo = t;
    flag = ERKStepEvolve(e.mem, t1, e.y, &t, events || contact ? ARK_ONE_STEP : ARK_NORMAL);
    const auto dky = [&e](double s, N_Vector out) { return ERKStepGetDky(e.mem, s, 0, out); };
    // A contact event function crossed zero within the step (the state moved to the earliest
    // zero), or a second-order servo met a constraint (before it: the contact event is found
    // again after the restart there): restart there (as with CVODE).
    int found[kNumContactEvents] = {};
    bool root = flag >= 0 && contact && locateContactEvent(e.contact, t_lo, t, y, n, contact_events, dky, found);
    const bool hit = flag >= 0 && events && e.events.afterStep(model_, t_lo, t, y, n, dky);
    root = root && !hit;
    if (root) onContactRoots(t, found, y);
    if (contact && (hit || root)) contact_events(t, y, e.contact.g_lo);  // a new patch or a moved state
    if ((hit || root) && t < t1) {
      flag = ERKStepReset(e.mem, t, e.y);
      if (flag == ARK_SUCCESS) flag = ERKStepSetStopTime(e.mem, t1);
      ++stats_.restarts;
    } else if (hit || root) {
      e.initialized = false;  // projected or refreshed at t1: the next tick resets
    }
  }
  e.t_last = t1;
  if (flag < 0) e.initialized = false;
  // Add this tick's work, whether or not the reset zeroed ARKODE's counters.
  auto add = [](long now, long& base, long& total) {
    total += now >= base ? now - base : now;
    base = now;
  };
  long v = 0;
  if (ERKStepGetNumSteps(e.mem, &v) == ARK_SUCCESS) add(v, e.base_steps, stats_.steps);
  if (ERKStepGetNumRhsEvals(e.mem, &v) == ARK_SUCCESS) add(v, e.base_rhs, stats_.rhs_evals);
  if (ERKStepGetNumErrTestFails(e.mem, &v) == ARK_SUCCESS) add(v, e.base_etf, stats_.error_test_failures);
  sunrealtype h = 0.0;
  // The step the integrator would take next (the last one may have been cut by the stop time).
  if (flag >= 0 && ERKStepGetCurrentStep(e.mem, &h) == ARK_SUCCESS && h > 0.0) e.h_next = h;
  if (flag < 0 && e.stopped) {
    e.stopped = false;
    stopped_ = true;
    error_ = "stopped";
    return false;
  }
  if (flag < 0) {
    error_ = std::string("ARKODE ERKStep failed (flag ") + std::to_string(flag) + "): " + e.last_error;
    return false;
  }
  if (e.reduced) {
    fromReduced(model_, e.flow, t1, y, x.data());
    e.x_last = x;
  } else {
    for (int k = 0; k < idx::kSize; ++k) x[k] = y[k];
    projectServoStates(model_, x.data());
  }
  return true;
}

}  // namespace morpheus
