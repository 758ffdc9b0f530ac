#include "morpheus/integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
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
    case IntegratorMethod::kRk4:
      return "rk4";
  }
  return "?";
}

// RAII owner of every SUNDIALS object; destroyed in reverse order of creation.
struct Integrator::Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  void* mem = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  const Model* model = nullptr;
  const ActuatorCommand* cmd = nullptr;  // the held input during one advance()
  ActuatorCommand cmd_last;              // the input held over the last tick
  double t_last = 0.0;                   // where the last tick ended
  double h0_last = 0.0;                  // first step taken after the last restart, s
  bool initialized = false;              // CVODE holds a valid history ending at t_last
  struct Counters {
    long steps = 0, rhs = 0, etf = 0, ncf = 0, lin_rhs = 0, jac = 0;
  } base;                                // CVODE's counters at the end of the previous tick
  char last_error[512] = {0};

  ~Cvode() {
    if (mem) CVodeFree(&mem);
    if (NLS) SUNNonlinSolFree(NLS);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  static int rhsFn(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
    auto* self = static_cast<Cvode*>(user_data);
    rhs(*self->model, *self->cmd, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    return 0;
  }

  static void errFn(int code, const char* module, const char* function, char* msg, void* data) {
    auto* self = static_cast<Cvode*>(data);
    std::snprintf(self->last_error, sizeof(self->last_error), "%s (%s, %s, code %d)", msg, module,
                  function, code);
  }
};

namespace {
void check(int flag, const char* what) {
  if (flag != 0) throw std::runtime_error(std::string("SUNDIALS setup failed in ") + what);
}
}  // namespace

Integrator::Integrator(const Model& model, const IntegratorConfig& config) : model_(model), config_(config) {
  if (config_.method == IntegratorMethod::kRk4) return;
  cvode_ = std::make_unique<Cvode>();
  Cvode& c = *cvode_;
  c.model = &model_;
  check(SUNContext_Create(nullptr, &c.ctx), "SUNContext_Create");
  c.y = N_VNew_Serial(idx::kSize, c.ctx);
  if (!c.y) throw std::runtime_error("N_VNew_Serial failed");
  N_VConst(0.0, c.y);
  NV_Ith_S(c.y, idx::kQ) = 1.0;
  const bool adams = config_.method == IntegratorMethod::kCvodeAdams;
  c.mem = CVodeCreate(adams ? CV_ADAMS : CV_BDF, c.ctx);
  if (!c.mem) throw std::runtime_error("CVodeCreate failed");
  check(CVodeSetErrHandlerFn(c.mem, &Cvode::errFn, &c), "CVodeSetErrHandlerFn");
  check(CVodeInit(c.mem, &Cvode::rhsFn, 0.0, c.y), "CVodeInit");
  check(CVodeSStolerances(c.mem, config_.rtol, config_.atol), "CVodeSStolerances");
  check(CVodeSetUserData(c.mem, &c), "CVodeSetUserData");
  check(CVodeSetMaxNumSteps(c.mem, config_.max_steps), "CVodeSetMaxNumSteps");
  if (config_.max_step > 0.0) check(CVodeSetMaxStep(c.mem, config_.max_step), "CVodeSetMaxStep");
  if (adams) {
    // The body and actuator lags of tens of ms are non-stiff: fixed-point iteration, no Jacobian.
    c.NLS = SUNNonlinSol_FixedPoint(c.y, 0, c.ctx);
    if (!c.NLS) throw std::runtime_error("SUNNonlinSol_FixedPoint failed");
    check(CVodeSetNonlinearSolver(c.mem, c.NLS), "CVodeSetNonlinearSolver");
  } else {
    c.A = SUNDenseMatrix(idx::kSize, idx::kSize, c.ctx);
    c.LS = SUNLinSol_Dense(c.y, c.A, c.ctx);
    if (!c.A || !c.LS) throw std::runtime_error("dense linear solver creation failed");
    check(CVodeSetLinearSolver(c.mem, c.LS, c.A), "CVodeSetLinearSolver");
  }
}

Integrator::~Integrator() = default;

bool Integrator::advance(double t0, double t1, const ActuatorCommand& cmd, StateVector& x) {
  ++stats_.ticks;
  if (config_.method == IntegratorMethod::kRk4) {
    const int n = config_.substeps;
    const double h = (t1 - t0) / n;
    StateVector k1, k2, k3, k4, tmp;
    for (int s = 0; s < n; ++s) {
      rhs(model_, cmd, x.data(), k1.data());
      tmp = x + 0.5 * h * k1;
      rhs(model_, cmd, tmp.data(), k2.data());
      tmp = x + 0.5 * h * k2;
      rhs(model_, cmd, tmp.data(), k3.data());
      tmp = x + h * k3;
      rhs(model_, cmd, tmp.data(), k4.data());
      x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    stats_.steps += n;
    stats_.rhs_evals += 4L * n;
    return true;
  }

  Cvode& c = *cvode_;
  double* y = N_VGetArrayPointer(c.y);
  // Continue CVODE's history when nothing jumped: same held input (bitwise), the state as CVODE
  // left it, and t0 where the last tick ended. Otherwise restart (reinit) at t0.
  bool same_state = c.initialized && t0 == c.t_last;
  if (same_state) {
    same_state = sameCommand(cmd, c.cmd_last);
  }
  for (int k = 0; same_state && k < idx::kSize; ++k) same_state = y[k] == x[k];
  c.cmd_last = cmd;
  c.cmd = &c.cmd_last;
  int flag = CV_SUCCESS;
  if (!same_state || !config_.continue_history) {
    for (int k = 0; k < idx::kSize; ++k) y[k] = x[k];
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
  while (flag >= 0 && t < t1) {
    flag = CVode(c.mem, t1, c.y, &t, CV_NORMAL);
  }
  c.t_last = t1;
  if (flag >= 0 && config_.reuse_initial_step) {
    sunrealtype h0 = 0.0;
    if (CVodeGetActualInitStep(c.mem, &h0) == CV_SUCCESS && h0 > 0.0) c.h0_last = h0;
  }
  // CVODE's counters run since the last reinit: add what this tick added.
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
  stats_.rhs_evals += (now.rhs - c.base.rhs) + (now.lin_rhs - c.base.lin_rhs);
  stats_.error_test_failures += now.etf - c.base.etf;
  stats_.nonlinear_failures += now.ncf - c.base.ncf;
  stats_.jacobian_evals += now.jac - c.base.jac;
  c.base = now;
  if (flag < 0) {
    c.initialized = false;
    char* name = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
    error_ = std::string("CVODE failed: ") + (name ? name : "?") + ": " + c.last_error;
    std::free(name);
    return false;
  }
  for (int k = 0; k < idx::kSize; ++k) x[k] = y[k];
  return true;
}

}  // namespace morpheus
