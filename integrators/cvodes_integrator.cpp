// CVODES back-end: BDF or Adams + Newton + dense direct linear solver (SUNDIALS 6.4 API; the
// solver is ours, dense_lu_solver.hpp).
//
// Shape: buildSession() owns every SUNDIALS object of one run (RAII, so nothing leaks on any
// path); marchToSamples() advances to each sample time; the C callbacks never let an exception
// out, they record it in CallbackState and return -1 so CVODES stops. integrateWithSensitivities()
// runs the same path: prepareSensitivities() checks its extra input, addSensitivities() puts
// CVodeSensInit on the memory buildSession() made, and marchToSamples() also fetches S.
#include "integrators/cvodes_integrator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "integrators/dense_lu_solver.hpp"
#include "integrators/serial_vector_ops.hpp"

namespace flexplan {
namespace {

// 12 significant digits: enough to tell neighbouring sample times apart in messages.
std::string num(double v) {
  std::ostringstream os;
  os << std::setprecision(12) << v;
  return os.str();
}

[[noreturn]] void badField(const char* object, const char* field, const char* expected,
                           const std::string& actual) {
  throw std::invalid_argument(std::string(object) + "." + field + ": expected " + expected +
                              ", got " + actual);
}

constexpr const char* kOptions = "IntegratorOptions";
[[noreturn]] void badOption(const char* field, const char* expected, const std::string& actual) {
  badField(kOptions, field, expected, actual);
}

// An enum field holding neither of its two enumerators (an integer cast into it) is refused.
template <class Enum>
void requireEither(const char* object, const char* field, Enum value, Enum first, Enum second,
                   const char* names) {
  if (value == first || value == second) return;
  badField(object, field, names, std::to_string(static_cast<int>(value)));
}

// ---- RAII owners for the SUNDIALS handles (all are pointers to opaque structs) ----------------
struct ContextFree { void operator()(SUNContext c) const noexcept { SUNContext_Free(&c); } };
struct VectorFree { void operator()(N_Vector v) const noexcept { N_VDestroy(v); } };
struct MatrixFree { void operator()(SUNMatrix m) const noexcept { SUNMatDestroy(m); } };
struct LinSolFree { void operator()(SUNLinearSolver s) const noexcept { SUNLinSolFree(s); } };
struct CvodeFree { void operator()(void* mem) const noexcept { CVodeFree(&mem); } };
struct MallocFree { void operator()(char* p) const noexcept { std::free(p); } };
struct VectorArrayFree {
  int count = 0;
  void operator()(N_Vector* v) const noexcept { N_VDestroyVectorArray(v, count); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextFree>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorFree>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixFree>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolFree>;
using CvodePtr = std::unique_ptr<void, CvodeFree>;
using VectorArrayPtr = std::unique_ptr<N_Vector, VectorArrayFree>;

// Members are destroyed in reverse order: CVODES memory first (it refers to the solver, matrix
// and vector), the context last (everything else was created from it).
struct Session {
  ContextPtr ctx;
  VectorPtr y;    // the state: y0 on entry, y(t) after each CVode call
  VectorArrayPtr yS;  // sensitivities only: Ns columns of S, S0 on entry, S(t) after each sample
  MatrixPtr A;    // Newton matrix I - gamma J
  LinSolPtr ls;
  CvodePtr mem;
};

// CVodeGetReturnFlagName returns a malloc'ed string; copy it and free it here.
std::string flagName(int flag) {
  const std::unique_ptr<char, MallocFree> name(CVodeGetReturnFlagName(flag));
  return name ? std::string(name.get()) : "CV_UNKNOWN(" + std::to_string(flag) + ")";
}

IntegratorStatus statusFromFlag(int flag) {
  switch (flag) {
    case CV_TOO_MUCH_WORK: return IntegratorStatus::TooMuchWork;
    case CV_TOO_MUCH_ACC: return IntegratorStatus::ToleranceTooSmall;
    case CV_ERR_FAILURE: return IntegratorStatus::ErrorTestFailure;
    case CV_CONV_FAILURE: return IntegratorStatus::ConvergenceFailure;
    case CV_RHSFUNC_FAIL:
    case CV_UNREC_RHSFUNC_ERR:
    case CV_REPTD_RHSFUNC_ERR:
    case CV_FIRST_RHSFUNC_ERR:
    case CV_SRHSFUNC_FAIL:
    case CV_UNREC_SRHSFUNC_ERR:
    case CV_REPTD_SRHSFUNC_ERR:
    case CV_FIRST_SRHSFUNC_ERR: return IntegratorStatus::RhsFailure;
    default: return IntegratorStatus::SetupFailure;
  }
}

// ---- What the C callbacks share with integrate() ----------------------------------------------
constexpr std::size_t kMaxWarnings = 20;  // CVODES repeats some warnings; keep the first few

struct CallbackState {
  OdeSystem* system = nullptr;
  std::exception_ptr exception;    // first exception a user callback threw; kept, not rethrown
  std::string callback_error;      // why a user callback failed; non-empty => run is stopping
  std::string sundials_error;      // last error message CVODES reported to the handler
  std::vector<std::string> warnings;
  // Exact sensitivity rhs only: contiguous size() x Ns copies of yS and ySdot, sized once per
  // integration so the callback does not allocate.
  Eigen::MatrixXd S, Sdot;
  bool callbackFailed() const { return exception || !callback_error.empty(); }
};

std::string exceptionText(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& ex) {
    return ex.what();
  } catch (...) {
    return "unknown exception (not derived from std::exception)";
  }
}

// Called from inside a catch block of a callback. Must not throw itself.
void recordException(CallbackState& s, const char* callback, double t) noexcept {
  s.exception = std::current_exception();
  try {
    s.callback_error = std::string(callback) + " threw at t = " + num(t) + ": " +
                       exceptionText(s.exception);
  } catch (...) {  // out of memory while describing it: exception is still set, CVODES stops
  }
}

Eigen::Map<Eigen::VectorXd> view(N_Vector v) {
  return {N_VGetArrayPointer(v), static_cast<Eigen::Index>(N_VGetLength(v))};
}

int rhsCallback(sunrealtype t, N_Vector y, N_Vector ydot, void* data) noexcept {
  auto& s = *static_cast<CallbackState*>(data);
  try {
    auto out = view(ydot);
    s.system->rhs(t, view(y), out);
    // A NaN would otherwise make CVODES shrink the step until it gives up with an unrelated
    // error; stopping here names the culprit.
    if (!out.allFinite()) {
      s.callback_error = detail::nonFiniteMessage(out, "rhs", "ydot", t);
      return -1;
    }
    return 0;
  } catch (...) {
    recordException(s, "rhs", t);
    return -1;  // negative = unrecoverable: CVODES returns at once instead of retrying
  }
}

// Empty when every entry of M is finite; otherwise names the first bad entry, e.g.
// "jacobian returned a non-finite value: J(1,0) = nan at t = 0.5".
std::string nonFiniteMatrixMessage(const Eigen::Ref<const Eigen::MatrixXd>& M, const char* what,
                                   const char* name, double t) {
  for (Eigen::Index j = 0; j < M.cols(); ++j) {
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
      if (!std::isfinite(M(i, j))) {
        return std::string(what) + " returned a non-finite value: " + name + "(" +
               std::to_string(i) + "," + std::to_string(j) + ") = " + num(M(i, j)) +
               " at t = " + num(t);
      }
    }
  }
  return {};
}

int jacobianCallback(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* data,
                     N_Vector /*tmp1*/, N_Vector /*tmp2*/, N_Vector /*tmp3*/) noexcept {
  auto& s = *static_cast<CallbackState*>(data);
  try {
    // Dense SUNMatrix storage is one contiguous column-major block, like Eigen's default.
    Eigen::Map<Eigen::MatrixXd> jac(SUNDenseMatrix_Data(J), SUNDenseMatrix_Rows(J),
                                    SUNDenseMatrix_Columns(J));
    jac.setZero();  // systems may fill only the non-zero entries
    s.system->jacobian(t, view(y), view(fy), jac);
    if (!jac.allFinite()) {
      s.callback_error = nonFiniteMatrixMessage(jac, "jacobian", "J", t);
      return -1;
    }
    return 0;
  } catch (...) {
    recordException(s, "jacobian", t);
    return -1;
  }
}

// The N_Vector columns of yS are separate allocations; the system sees them as one matrix.
int sensitivityRhsCallback(int ns, sunrealtype t, N_Vector y, N_Vector ydot, N_Vector* yS,
                           N_Vector* ySdot, void* data, N_Vector /*tmp1*/,
                           N_Vector /*tmp2*/) noexcept {
  auto& s = *static_cast<CallbackState*>(data);
  try {
    for (int j = 0; j < ns; ++j) s.S.col(j) = view(yS[j]);
    s.Sdot.setZero();  // systems may fill only the non-zero entries
    s.system->sensitivityRhs(t, view(y), view(ydot), s.S, s.Sdot);
    if (!s.Sdot.allFinite()) {
      s.callback_error = nonFiniteMatrixMessage(s.Sdot, "sensitivityRhs", "Sdot", t);
      return -1;
    }
    for (int j = 0; j < ns; ++j) view(ySdot[j]) = s.Sdot.col(j);
    return 0;
  } catch (...) {
    recordException(s, "sensitivityRhs", t);
    return -1;
  }
}

// Replaces CVODES' default handler (which prints to stderr) so messages end up in the result.
void errorHandler(int code, const char* /*module*/, const char* function, char* msg,
                  void* data) noexcept {
  auto& s = *static_cast<CallbackState*>(data);
  try {
    std::string text = std::string(function ? function : "CVODES") + ": " + (msg ? msg : "");
    if (code == CV_WARNING) {
      if (s.warnings.size() < kMaxWarnings) s.warnings.push_back(std::move(text));
    } else {
      s.sundials_error = std::move(text);
    }
  } catch (...) {  // losing a message is better than unwinding through C
  }
}

// ---- Building the CVODES memory ---------------------------------------------------------------
struct SetupError {
  int flag = CV_SUCCESS;
  std::string call;  // the SUNDIALS function that failed
  explicit operator bool() const { return flag != CV_SUCCESS; }
};

// Creates context, state vector, CVODES memory, dense solver and sets every option. On failure
// returns the first failing call; whatever was built is released by Session's destructors.
// atol_vector: empty for the scalar atol, else size() per-component absolute tolerances.
SetupError buildSession(const IntegratorOptions& opt, bool analytic_jacobian, double t0,
                        const Eigen::VectorXd& y0, const Eigen::VectorXd& atol_vector,
                        CallbackState& cb, Session& s) {
  auto fail = [](int flag, const char* call) { return SetupError{flag, call}; };
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0 || !ctx) return fail(CV_MEM_FAIL, "SUNContext_Create");
  s.ctx.reset(ctx);

  const auto n = static_cast<sunindextype>(y0.size());
  s.y.reset(N_VNew_Serial(n, ctx));
  if (!s.y) return fail(CV_MEM_FAIL, "N_VNew_Serial");
  // Fused/array operations on (else chains of two-vector ones); CVODES' clones of y inherit them.
  if (opt.vector_operations == VectorOperations::Project) {
    installSerialVectorOps(s.y.get());
  } else if (N_VEnableFusedOps_Serial(s.y.get(), SUNTRUE) != 0) {
    return fail(CV_MEM_FAIL, "N_VEnableFusedOps_Serial");
  }
  view(s.y.get()) = y0;

  s.mem.reset(CVodeCreate(opt.method == MultistepMethod::Adams ? CV_ADAMS : CV_BDF, ctx));
  if (!s.mem) return fail(CV_MEM_FAIL, "CVodeCreate");
  void* mem = s.mem.get();
  // The handler goes first so that every later error is captured instead of printed.
  if (int f = CVodeSetErrHandlerFn(mem, errorHandler, &cb)) return fail(f, "CVodeSetErrHandlerFn");
  if (int f = CVodeInit(mem, rhsCallback, t0, s.y.get())) return fail(f, "CVodeInit");
  if (int f = CVodeSetUserData(mem, &cb)) return fail(f, "CVodeSetUserData");
  if (atol_vector.size() == 0) {
    if (int f = CVodeSStolerances(mem, opt.rtol, opt.atol)) return fail(f, "CVodeSStolerances");
  } else {
    const VectorPtr atol(N_VClone(s.y.get()));  // CVODES copies it
    if (!atol) return fail(CV_MEM_FAIL, "N_VClone");
    view(atol.get()) = atol_vector;
    if (int f = CVodeSVtolerances(mem, opt.rtol, atol.get())) return fail(f, "CVodeSVtolerances");
  }
  if (int f = CVodeSetMaxNumSteps(mem, opt.max_steps)) return fail(f, "CVodeSetMaxNumSteps");
  if (int f = CVodeSetMaxOrd(mem, opt.max_order)) return fail(f, "CVodeSetMaxOrd");
  if (int f = CVodeSetStabLimDet(mem, opt.stability_limit_detection ? SUNTRUE : SUNFALSE)) {
    return fail(f, "CVodeSetStabLimDet");
  }
  if (opt.max_step > 0.0) {
    if (int f = CVodeSetMaxStep(mem, opt.max_step)) return fail(f, "CVodeSetMaxStep");
  }
  if (opt.initial_step > 0.0) {
    if (int f = CVodeSetInitStep(mem, opt.initial_step)) return fail(f, "CVodeSetInitStep");
  }
  s.A.reset(SUNDenseMatrix(n, n, ctx));
  if (!s.A) return fail(CV_MEM_FAIL, "SUNDenseMatrix");
  const bool ours = opt.linear_solver == DenseLinearSolver::EigenLu;
  s.ls.reset(ours ? newDenseLuSolver(n, ctx, opt.first_order_elimination)
                  : SUNLinSol_Dense(s.y.get(), s.A.get(), ctx));
  if (!s.ls) return fail(CV_MEM_FAIL, ours ? "newDenseLuSolver" : "SUNLinSol_Dense");
  if (int f = CVodeSetLinearSolver(mem, s.ls.get(), s.A.get())) {
    return fail(f, "CVodeSetLinearSolver");
  }
  // Without a user Jacobian CVODES keeps its internal difference-quotient one.
  if (analytic_jacobian) {
    if (int f = CVodeSetJacFn(mem, jacobianCallback)) return fail(f, "CVodeSetJacFn");
  }
  return {};
}

// ---- Forward sensitivities --------------------------------------------------------------------
// integrateWithSensitivities()' extra input, as the caller gave it.
struct SensitivityRequest {
  const Eigen::MatrixXd& S0;
  const SensitivityOptions& options;
};

// The request checked against the system and resolved, before SUNDIALS runs.
struct SensitivitySetup {
  int ns = 0;
  const Eigen::MatrixXd* S0 = nullptr;
  const SensitivityOptions* options = nullptr;
  double* parameters = nullptr;  // DQ only: the system's p, which CVODES perturbs in place
  std::vector<double> scales;    // DQ only: pbar, Ns entries
};

// CVODES' DQ writes p_i +- delta into the system's parameters and returns without restoring
// them when the rhs fails mid-quotient; this puts the entry values back on every path.
class ParameterRestorer {
 public:
  ParameterRestorer() = default;
  ParameterRestorer(const ParameterRestorer&) = delete;
  ParameterRestorer& operator=(const ParameterRestorer&) = delete;
  ~ParameterRestorer() {
    if (p_) std::copy(saved_.begin(), saved_.end(), p_);
  }
  void save(double* p, int ns) {
    saved_.assign(p, p + ns);
    p_ = p;
  }

 private:
  double* p_ = nullptr;
  std::vector<double> saved_;
};

// The DQ-only part of prepareSensitivities(): the parameter values and their scales pbar.
std::string prepareDifferenceQuotient(OdeSystem& system, const SensitivityOptions& o,
                                      SensitivitySetup& out) {
  double* p = system.sensitivityParameters();
  if (!p) {
    return "SensitivityRhs::DifferenceQuotient needs the parameter values, but "
           "system.sensitivityParameters() is nullptr; expose them or use SensitivityRhs::Exact";
  }
  for (int i = 0; i < out.ns; ++i) {
    if (!std::isfinite(p[i])) {
      return "system.sensitivityParameters()[" + std::to_string(i) + "] = " + num(p[i]) +
             " is not finite";
    }
  }
  out.parameters = p;
  out.scales = o.parameter_scales;
  if (out.scales.empty()) {
    for (int i = 0; i < out.ns; ++i) out.scales.push_back(std::max(std::abs(p[i]), 1.0));
  }
  return {};
}

// Empty when the request fits the system; otherwise says which value broke which rule.
std::string prepareSensitivities(OdeSystem& system, double t0, const SensitivityRequest& req,
                                 SensitivitySetup& out) {
  try {
    req.options.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  const int n = system.size();
  const int ns = system.numSensitivityParameters();
  if (ns < 1) return "system.numSensitivityParameters() must be >= 1, got " + std::to_string(ns);
  if (req.S0.rows() != n || req.S0.cols() != ns) {
    return "S0 is " + std::to_string(req.S0.rows()) + " x " + std::to_string(req.S0.cols()) +
           ", expected system.size() x system.numSensitivityParameters() = " +
           std::to_string(n) + " x " + std::to_string(ns);
  }
  if (std::string bad = nonFiniteMatrixMessage(req.S0, "initial sensitivity", "S0", t0);
      !bad.empty()) {
    return bad;
  }
  const auto& scales = req.options.parameter_scales;
  if (!scales.empty() && scales.size() != static_cast<std::size_t>(ns)) {
    return "SensitivityOptions.parameter_scales has " + std::to_string(scales.size()) +
           " entries, expected system.numSensitivityParameters() = " + std::to_string(ns);
  }
  out.ns = ns;
  out.S0 = &req.S0;
  out.options = &req.options;
  if (req.options.rhs == SensitivityRhs::DifferenceQuotient) {
    return prepareDifferenceQuotient(system, req.options, out);
  }
  if (!system.hasSensitivityRhs()) {
    return "SensitivityRhs::Exact needs system.sensitivityRhs(), but system.hasSensitivityRhs() "
           "is false; implement it or use SensitivityRhs::DifferenceQuotient";
  }
  return {};
}

// Adds forward sensitivities to the memory buildSession() made: S0 into yS, CVodeSensInit with
// the exact or the DQ rhs, tolerances, error control and (DQ) the parameters.
SetupError addSensitivities(const IntegratorOptions& opt, const SensitivitySetup& sens,
                            const Eigen::VectorXd& scales, CallbackState& cb, Session& s) {
  auto fail = [](int flag, const char* call) { return SetupError{flag, call}; };
  const SensitivityOptions& o = *sens.options;
  s.yS = VectorArrayPtr(N_VCloneVectorArray(sens.ns, s.y.get()), VectorArrayFree{sens.ns});
  if (!s.yS) return fail(CV_MEM_FAIL, "N_VCloneVectorArray");
  for (int j = 0; j < sens.ns; ++j) view(s.yS.get()[j]) = sens.S0->col(j);

  void* mem = s.mem.get();
  const bool exact = o.rhs == SensitivityRhs::Exact;
  const int ism = o.method == SensitivityMethod::Simultaneous ? CV_SIMULTANEOUS : CV_STAGGERED;
  // A null rhs selects CVODES' internal difference quotient. CVODES hands the user data set by
  // buildSession() to the exact callback.
  if (int f = CVodeSensInit(mem, sens.ns, ism, exact ? sensitivityRhsCallback : nullptr,
                            s.yS.get())) {
    return fail(f, "CVodeSensInit");
  }
  const double rtol = o.rtol > 0.0 ? o.rtol : opt.rtol;
  const double atol_s = o.atol > 0.0 ? o.atol : opt.atol;
  if (scales.size() == 0) {
    std::vector<double> atol(static_cast<std::size_t>(sens.ns), atol_s);
    if (int f = CVodeSensSStolerances(mem, rtol, atol.data())) {  // CVODES copies atol
      return fail(f, "CVodeSensSStolerances");
    }
  } else {
    const VectorArrayPtr atol(N_VCloneVectorArray(sens.ns, s.y.get()), VectorArrayFree{sens.ns});
    if (!atol) return fail(CV_MEM_FAIL, "N_VCloneVectorArray");
    for (int j = 0; j < sens.ns; ++j) view(atol.get()[j]) = atol_s * scales;
    if (int f = CVodeSensSVtolerances(mem, rtol, atol.get())) {  // CVODES copies them
      return fail(f, "CVodeSensSVtolerances");
    }
  }
  if (int f = CVodeSetSensErrCon(mem, o.error_control ? SUNTRUE : SUNFALSE)) {
    return fail(f, "CVodeSetSensErrCon");
  }
  if (exact) {
    const Eigen::Index n = view(s.y.get()).size();
    cb.S.resize(n, sens.ns);
    cb.Sdot.resize(n, sens.ns);
    return {};
  }
  // CVODES keeps the p pointer (it perturbs the system's own values) and copies pbar.
  if (int f = CVodeSetSensParams(mem, sens.parameters, const_cast<double*>(sens.scales.data()),
                                 nullptr)) {
    return fail(f, "CVodeSetSensParams");
  }
  return {};
}

// ---- Running and reporting --------------------------------------------------------------------
void collectStats(void* mem, IntegratorStats& st) {
  long v = 0;
  if (CVodeGetNumSteps(mem, &v) == CV_SUCCESS) st.steps = v;
  long rhs = 0, lin_rhs = 0;
  CVodeGetNumRhsEvals(mem, &rhs);
  CVodeGetNumLinRhsEvals(mem, &lin_rhs);  // f calls made by the DQ Jacobian
  st.rhs_evaluations = rhs + lin_rhs;
  if (CVodeGetNumJacEvals(mem, &v) == CV_SUCCESS) st.jacobian_evaluations = v;
  if (CVodeGetNumLinSolvSetups(mem, &v) == CV_SUCCESS) st.linear_setups = v;
  if (CVodeGetNumErrTestFails(mem, &v) == CV_SUCCESS) st.error_test_failures = v;
  if (CVodeGetNumNonlinSolvIters(mem, &v) == CV_SUCCESS) st.nonlinear_iterations = v;
  if (CVodeGetNumNonlinSolvConvFails(mem, &v) == CV_SUCCESS) st.nonlinear_failures = v;
}

void collectSensitivityStats(void* mem, IntegratorStats& st) {
  long v = 0;
  if (CVodeGetSensNumRhsEvals(mem, &v) == CV_SUCCESS) st.sensitivity_rhs_evaluations = v;
  // f calls made by the DQ sensitivity rhs, so that rhs_evaluations counts every call of f.
  if (CVodeGetNumRhsEvalsSens(mem, &v) == CV_SUCCESS) st.rhs_evaluations += v;
  if (CVodeGetSensNumErrTestFails(mem, &v) == CV_SUCCESS) st.sensitivity_error_test_failures = v;
  if (CVodeGetSensNumNonlinSolvIters(mem, &v) == CV_SUCCESS) {
    st.sensitivity_nonlinear_iterations = v;
  }
}

// A failed CVode call: a user-callback failure wins over the flag CVODES derived from it (a
// throwing Jacobian surfaces as CV_LSETUP_FAIL, but the cause is the user's function).
void reportRunFailure(const CallbackState& cb, int flag, double t_fail, double tout,
                      IntegrationResult& r) {
  r.flag = flag;
  r.flag_name = flagName(flag);
  const std::string where = r.flag_name + " at t = " + num(t_fail) +
                            " while integrating to sample t = " + num(tout);
  const std::string sundials = cb.sundials_error.empty() ? "" : ": " + cb.sundials_error;
  if (cb.callbackFailed()) {
    r.status = IntegratorStatus::RhsFailure;
    const std::string why = cb.callback_error.empty() ? exceptionText(cb.exception)
                                                      : cb.callback_error;
    r.message = why + " (CVODES stopped with " + where + sundials + ")";
  } else {
    r.status = statusFromFlag(flag);
    r.message = "CVODES failed with " + where + sundials;
  }
}

// Copies y (and S, with sensitivities) into sample k; r was sized for all samples up front.
void recordSample(const Session& s, std::size_t k, IntegrationResult& r) {
  r.states.col(static_cast<Eigen::Index>(k)) = view(s.y.get());
  if (s.yS) {
    Eigen::MatrixXd& S = r.sensitivities[k];
    for (Eigen::Index j = 0; j < S.cols(); ++j) S.col(j) = view(s.yS.get()[j]);
  }
}

// One CVode call to tout, then (with sensitivities) S at the time reached. Returns the first
// negative flag, or CV_SUCCESS; tret is the time reached either way.
int advance(Session& s, double tout, sunrealtype& tret) {
  if (const int flag = CVode(s.mem.get(), tout, s.y.get(), &tret, CV_NORMAL); flag < 0) {
    return flag;
  }
  if (s.yS) {
    if (const int flag = CVodeGetSens(s.mem.get(), &tret, s.yS.get()); flag < 0) return flag;
  }
  return CV_SUCCESS;
}

// Advances to each sample in turn. Samples equal to the current time (t0, or a repeat) record the
// current state (and S: S0 at t0) without calling CVode, which would reject tout == t0. On
// failure keeps the samples reached so far and stops.
void marchToSamples(Session& s, CallbackState& cb, double t0, const std::vector<double>& samples,
                    IntegrationResult& r) {
  const Eigen::Index n = r.states.rows();
  double t_now = t0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double tout = samples[k];
    if (tout > t_now) {
      sunrealtype tret = t_now;
      if (const int flag = advance(s, tout, tret); flag < 0) {
        r.t_reached = tret;
        reportRunFailure(cb, flag, tret, tout, r);
        r.states.conservativeResize(n, static_cast<Eigen::Index>(r.times.size()));
        if (s.yS) r.sensitivities.resize(r.times.size());  // shrinks only
        return;
      }
      t_now = tret;
    }
    recordSample(s, k, r);
    r.times.push_back(tout);
    r.t_reached = t_now;
  }
}

void reportSetupFailure(const SetupError& err, const CallbackState& cb, IntegrationResult& r) {
  r.status = IntegratorStatus::SetupFailure;
  r.flag = err.flag;
  r.flag_name = flagName(err.flag);
  r.message = "CVODES setup failed in " + err.call + " (" + r.flag_name + ")" +
              (cb.sundials_error.empty() ? "" : ": " + cb.sundials_error);
  r.states.resize(r.states.rows(), 0);
  r.sensitivities.clear();
}

// The system's per-component atol factors, checked (finite, > 0); a message when they are not.
std::string toleranceScales(const OdeSystem& system, Eigen::VectorXd& w) {
  w.resize(system.size());
  system.toleranceScales(w);
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    if (!(std::isfinite(w[i]) && w[i] > 0.0)) {
      return "system.toleranceScales()[" + std::to_string(i) +
             "]: expected a finite value > 0, got " + num(w[i]);
    }
  }
  return {};
}

// integrate() (request == nullptr) and integrateWithSensitivities() share this whole path.
void runCvodes(const IntegratorOptions& opt, OdeSystem& system, double t0,
               const Eigen::VectorXd& y0, const std::vector<double>& samples,
               const SensitivityRequest* request, IntegrationResult& r) {
  std::string bad = validateIntegrationInput(system, t0, y0, samples);
  SensitivitySetup sens;
  if (bad.empty() && request) bad = prepareSensitivities(system, t0, *request, sens);
  if (!bad.empty()) {
    r.status = IntegratorStatus::InvalidInput;
    r.message = std::move(bad);
    return;
  }
  Eigen::VectorXd scales;
  if (system.hasToleranceScales()) {
    if (std::string why = toleranceScales(system, scales); !why.empty()) {
      r.status = IntegratorStatus::InvalidInput;
      r.message = std::move(why);
      return;
    }
  }
  ParameterRestorer restorer;
  if (sens.parameters) restorer.save(sens.parameters, sens.ns);
  r.states.resize(y0.size(), static_cast<Eigen::Index>(samples.size()));
  r.times.reserve(samples.size());
  if (request) {
    r.sensitivities.resize(samples.size());
    for (Eigen::MatrixXd& S : r.sensitivities) S.resize(y0.size(), sens.ns);  // kept if the same
  }

  CallbackState cb;
  cb.system = &system;
  Session s;
  const Eigen::VectorXd atol_vector = opt.atol * scales;  // empty without scales
  SetupError err = buildSession(opt, system.hasJacobian() && opt.use_system_jacobian, t0, y0,
                                atol_vector, cb, s);
  if (!err && request) err = addSensitivities(opt, sens, scales, cb, s);
  if (err) {
    reportSetupFailure(err, cb, r);
  } else {
    marchToSamples(s, cb, t0, samples, r);
    if (r.ok()) r.flag_name = flagName(CV_SUCCESS);
    collectStats(s.mem.get(), r.stats);
    if (request) collectSensitivityStats(s.mem.get(), r.stats);
  }
  r.warnings = std::move(cb.warnings);
}

// The never-throwing, timed shell around runCvodes(). `result` is reset; its states and
// sensitivity matrices keep their storage, so a caller that reuses one result does not allocate
// them again for the same shape.
void runGuarded(const IntegratorOptions& opt, OdeSystem& system, double t0,
                const Eigen::VectorXd& y0, const std::vector<double>& samples,
                const SensitivityRequest* request, IntegrationResult& result) {
  const auto start = std::chrono::steady_clock::now();
  result.status = IntegratorStatus::Success;
  result.flag = 0;
  result.flag_name.clear();
  result.message.clear();
  result.times.clear();
  result.warnings.clear();
  result.stats = {};
  result.t_reached = t0;
  if (!request) result.sensitivities.clear();
  try {
    runCvodes(opt, system, t0, y0, samples, request, result);
  } catch (const std::exception& e) {  // e.g. std::bad_alloc sizing the result: report, not throw
    result.status = IntegratorStatus::SetupFailure;
    result.message = std::string("integration aborted: ") + e.what();
  } catch (...) {
    result.status = IntegratorStatus::SetupFailure;
    result.message = "integration aborted by an unknown exception";
  }
  // Whatever path ended the run (early invalid input included), no stale column of a previous
  // run is left beyond the samples reached.
  const auto reached = static_cast<Eigen::Index>(result.times.size());
  if (result.states.cols() != reached) result.states.conservativeResize(y0.size(), reached);
  if (request && result.sensitivities.size() != result.times.size()) {
    result.sensitivities.resize(result.times.size());
  }
  result.stats.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

// ---- Public API -------------------------------------------------------------------------------
void IntegratorOptions::validate() const {
  if (!(std::isfinite(rtol) && rtol > 0.0)) badOption("rtol", "a finite value > 0", num(rtol));
  if (!(std::isfinite(atol) && atol > 0.0)) badOption("atol", "a finite value > 0", num(atol));
  if (max_steps <= 0) badOption("max_steps", "a value > 0", std::to_string(max_steps));
  if (!(std::isfinite(max_step) && max_step >= 0.0)) {
    badOption("max_step", "a finite value >= 0 (0 = unlimited)", num(max_step));
  }
  if (!(std::isfinite(initial_step) && initial_step >= 0.0)) {
    badOption("initial_step", "a finite value >= 0 (0 = CVODES' estimate)", num(initial_step));
  }
  requireEither(kOptions, "method", method, MultistepMethod::Bdf, MultistepMethod::Adams,
                "Bdf or Adams");
  requireEither(kOptions, "linear_solver", linear_solver, DenseLinearSolver::EigenLu,
                DenseLinearSolver::SundialsDense, "EigenLu or SundialsDense");
  requireEither(kOptions, "vector_operations", vector_operations, VectorOperations::Project,
                VectorOperations::Sundials, "Project or Sundials");
  const bool adams = method == MultistepMethod::Adams;
  const int highest = adams ? 12 : 5;
  if (max_order < 1 || max_order > highest) {
    badOption("max_order", adams ? "an integer in [1, 12] (Adams)" : "an integer in [1, 5] (BDF)",
              std::to_string(max_order));
  }
}

void SensitivityOptions::validate() const {
  constexpr const char* kObject = "SensitivityOptions";
  requireEither(kObject, "method", method, SensitivityMethod::Simultaneous,
                SensitivityMethod::Staggered, "Simultaneous or Staggered");
  requireEither(kObject, "rhs", rhs, SensitivityRhs::Exact, SensitivityRhs::DifferenceQuotient,
                "Exact or DifferenceQuotient");
  if (!(std::isfinite(rtol) && rtol >= 0.0)) {
    badField(kObject, "rtol", "a finite value >= 0 (0 = the state rtol)", num(rtol));
  }
  if (!(std::isfinite(atol) && atol >= 0.0)) {
    badField(kObject, "atol", "a finite value >= 0 (0 = the state atol)", num(atol));
  }
  for (std::size_t i = 0; i < parameter_scales.size(); ++i) {
    const double v = parameter_scales[i];
    if (!(std::isfinite(v) && v != 0.0)) {
      const std::string field = "parameter_scales[" + std::to_string(i) + "]";
      badField(kObject, field.c_str(), "a finite, non-zero value", num(v));
    }
  }
}

const char* toString(IntegratorStatus status) {
  switch (status) {
    case IntegratorStatus::Success: return "Success";
    case IntegratorStatus::TooMuchWork: return "TooMuchWork";
    case IntegratorStatus::ToleranceTooSmall: return "ToleranceTooSmall";
    case IntegratorStatus::ErrorTestFailure: return "ErrorTestFailure";
    case IntegratorStatus::ConvergenceFailure: return "ConvergenceFailure";
    case IntegratorStatus::RhsFailure: return "RhsFailure";
    case IntegratorStatus::SetupFailure: return "SetupFailure";
    case IntegratorStatus::InvalidInput: return "InvalidInput";
  }
  return "Unknown";
}

std::string validateIntegrationInput(const OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                                     const std::vector<double>& sample_times) {
  const int n = system.size();
  if (n < 1) return "system.size() must be >= 1, got " + std::to_string(n);
  if (y0.size() != n) {
    return "y0 has " + std::to_string(y0.size()) + " entries, system.size() is " +
           std::to_string(n);
  }
  if (!std::isfinite(t0)) return "t0 must be finite, got " + num(t0);
  if (std::string bad = detail::nonFiniteMessage(y0, "initial state", "y0", t0); !bad.empty()) {
    return bad;
  }
  double previous = t0;
  for (std::size_t k = 0; k < sample_times.size(); ++k) {
    const double t = sample_times[k];
    // The text is formed only for a bad sample: a valid run checks thousands of them.
    auto at = [&] { return "sample_times[" + std::to_string(k) + "] = " + num(t); };
    if (!std::isfinite(t)) return at() + " is not finite";
    if (t < t0) return at() + " is before t0 = " + num(t0);
    if (t < previous) {
      return at() + " is before sample_times[" + std::to_string(k - 1) + "] = " + num(previous) +
             "; sample times must be non-decreasing";
    }
    previous = t;
  }
  return {};
}

namespace detail {
std::string nonFiniteMessage(const Eigen::Ref<const Eigen::VectorXd>& v, const char* what,
                             const char* name, double t) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      return std::string(what) + " returned a non-finite value: " + name + "[" +
             std::to_string(i) + "] = " + num(v[i]) + " at t = " + num(t);
    }
  }
  return {};
}
}  // namespace detail

CvodesIntegrator::CvodesIntegrator(IntegratorOptions options) : options_(options) {
  options_.validate();
}

IntegrationResult CvodesIntegrator::integrate(OdeSystem& system, double t0,
                                              const Eigen::VectorXd& y0,
                                              const std::vector<double>& sample_times) const {
  IntegrationResult result;
  integrate(system, t0, y0, sample_times, result);
  return result;
}

void CvodesIntegrator::integrate(OdeSystem& system, double t0, const Eigen::VectorXd& y0,
                                 const std::vector<double>& sample_times,
                                 IntegrationResult& result) const {
  runGuarded(options_, system, t0, y0, sample_times, nullptr, result);
}

IntegrationResult CvodesIntegrator::integrateWithSensitivities(
    OdeSystem& system, double t0, const Eigen::VectorXd& y0, const Eigen::MatrixXd& S0,
    const std::vector<double>& sample_times, const SensitivityOptions& sensitivity) const {
  IntegrationResult result;
  integrateWithSensitivities(system, t0, y0, S0, sample_times, sensitivity, result);
  return result;
}

void CvodesIntegrator::integrateWithSensitivities(
    OdeSystem& system, double t0, const Eigen::VectorXd& y0, const Eigen::MatrixXd& S0,
    const std::vector<double>& sample_times, const SensitivityOptions& sensitivity,
    IntegrationResult& result) const {
  const SensitivityRequest request{S0, sensitivity};
  runGuarded(options_, system, t0, y0, sample_times, &request, result);
}

}  // namespace flexplan
