#include "morpheus/integrator.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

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
  c.cmd = &cmd;
  double* y = N_VGetArrayPointer(c.y);
  for (int k = 0; k < idx::kSize; ++k) y[k] = x[k];
  int flag = CVodeReInit(c.mem, t0, c.y);
  if (flag == CV_SUCCESS) flag = CVodeSetStopTime(c.mem, t1);
  sunrealtype t = t0;
  while (flag >= 0 && t < t1) {
    flag = CVode(c.mem, t1, c.y, &t, CV_NORMAL);
  }
  long v = 0;
  if (CVodeGetNumSteps(c.mem, &v) == CV_SUCCESS) stats_.steps += v;
  if (CVodeGetNumRhsEvals(c.mem, &v) == CV_SUCCESS) stats_.rhs_evals += v;
  if (CVodeGetNumErrTestFails(c.mem, &v) == CV_SUCCESS) stats_.error_test_failures += v;
  if (CVodeGetNumNonlinSolvConvFails(c.mem, &v) == CV_SUCCESS) stats_.nonlinear_failures += v;
  if (config_.method == IntegratorMethod::kCvodeBdf) {
    if (CVodeGetNumLinRhsEvals(c.mem, &v) == CV_SUCCESS) stats_.rhs_evals += v;
    if (CVodeGetNumJacEvals(c.mem, &v) == CV_SUCCESS) stats_.jacobian_evals += v;
  }
  c.cmd = nullptr;
  if (flag < 0) {
    char* name = CVodeGetReturnFlagName(flag);  // malloc'd by SUNDIALS
    error_ = std::string("CVODE failed: ") + (name ? name : "?") + ": " + c.last_error;
    std::free(name);
    return false;
  }
  for (int k = 0; k < idx::kSize; ++k) x[k] = y[k];
  return true;
}

}  // namespace morpheus
