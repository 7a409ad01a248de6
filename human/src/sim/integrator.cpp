// Time integration: CVODE (BDF, Adams), ARKODE ERKStep and a fixed-step RK4 behind one
// interface. See hbm/sim/integrator.hpp for the contract.
#include "hbm/sim/integrator.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <type_traits>

namespace hbm::sim {

namespace {

// ---------------------------------------------------------------------------------------------
// Formatting helpers.

// Shortest representation of a double that reads back to the same value, e.g. "0.00137".
std::string num(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return res.ec == std::errc() ? std::string(buf, res.ptr) : std::string("?");
}

[[noreturn]] void bad_arg(const std::string& what) {
  throw std::invalid_argument(what);
}

// ---------------------------------------------------------------------------------------------
// RAII owners of the SUNDIALS objects.

struct ContextDeleter {
  void operator()(SUNContext c) const noexcept { SUNContext_Free(&c); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const noexcept { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const noexcept { SUNMatDestroy(m); }
};
struct LinSolDeleter {
  void operator()(SUNLinearSolver s) const noexcept { SUNLinSolFree(s); }
};
struct NonlinSolDeleter {
  void operator()(SUNNonlinearSolver s) const noexcept { SUNNonlinSolFree(s); }
};
struct CvodeDeleter {
  void operator()(void* m) const noexcept { CVodeFree(&m); }
};
struct ErkDeleter {
  void operator()(void* m) const noexcept { ERKStepFree(&m); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;
using NonlinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinSolDeleter>;
using CvodePtr = std::unique_ptr<void, CvodeDeleter>;
using ErkPtr = std::unique_ptr<void, ErkDeleter>;

// A SUNDIALS return-flag name as a std::string (the C functions return malloc'ed memory).
std::string flag_name(Method m, int flag) {
  char* p =
      (m == Method::ArkodeErk) ? ERKStepGetReturnFlagName(flag) : CVodeGetReturnFlagName(flag);
  std::string s = p ? p : "UNKNOWN_FLAG";
  std::free(p);
  return s;
}

// ---------------------------------------------------------------------------------------------
// State shared with the C callbacks (through SUNDIALS's user_data pointer). Nothing here may
// throw out of a callback.

struct CallbackData {
  OdeSystem* sys = nullptr;
  Eigen::Index n = 0;
  Eigen::VectorXd ybuf;      // copy of the SUNDIALS state handed to rhs/project, size n
  Eigen::VectorXd ydotbuf;   // rhs output, size n
  long rhs_evals = 0;        // calls of sys->rhs
  bool aborted = false;      // rhs/project threw (or broke a contract) in this advance
  std::string user_error;    // message of that exception (first one)
  std::string nonfinite;     // description of the first non-finite ydot in this advance
  std::string sundials_msg;  // last error message reported by SUNDIALS in this advance

  // Forget the failures of a previous advance.
  void clear() noexcept {
    aborted = false;
    user_error.clear();
    nonfinite.clear();
    sundials_msg.clear();
  }
  // Record a failure message (keeps the first); never throws.
  static void record(std::string& slot, const char* prefix, double t, const char* msg) noexcept {
    if (!slot.empty()) return;
    try {
      slot = std::string(prefix) + " at t = " + num(t) + " s: " + msg;
    } catch (...) {  // out of memory while formatting: the message is lost, the flag is not
    }
  }
  // Record an exception (or contract breach) of rhs/project: the advance is aborted.
  void abort(const char* prefix, double t, const char* msg) noexcept {
    aborted = true;
    record(user_error, prefix, t, msg);
  }
  // Copy a SUNDIALS vector into ybuf.
  void load(N_Vector v) { ybuf = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(v), n); }
};

// Compute ydot = f(t, y) into `ydot`; returns 0 on success, +1 for a non-finite ydot
// (recoverable), -1 if rhs threw or broke the size contract (unrecoverable).
int eval_rhs(CallbackData& cb, double t, N_Vector y, N_Vector ydot) noexcept {
  // After an exception the advance is doomed: fail every further call at once (SUNDIALS
  // solvers may otherwise keep trying, e.g. CVODE's fixed-point iteration).
  if (cb.aborted) return -1;
  try {
    cb.load(y);
    ++cb.rhs_evals;
    cb.sys->rhs(t, cb.ybuf, cb.ydotbuf);
    if (cb.ydotbuf.size() != cb.n) {
      const std::string msg = "OdeSystem::rhs resized ydot from " + std::to_string(cb.n) + " to " +
                              std::to_string(cb.ydotbuf.size());
      cb.ydotbuf.resize(cb.n);
      cb.abort("rhs failed", t, msg.c_str());
      return -1;
    }
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(ydot), cb.n) = cb.ydotbuf;
    if (!cb.ydotbuf.allFinite()) {
      Eigen::Index i = 0;
      while (i < cb.n && std::isfinite(cb.ydotbuf[i])) ++i;
      const std::string msg = "ydot[" + std::to_string(i) + "] = " + num(cb.ydotbuf[i]);
      CallbackData::record(cb.nonfinite, "rhs returned a non-finite derivative", t, msg.c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    cb.abort("rhs threw", t, e.what());
  } catch (...) {
    cb.abort("rhs threw", t, "unknown exception");
  }
  return -1;
}

// The callbacks are plain C++ functions with internal linkage (no extern "C", which would export
// their names); noexcept: nothing may unwind through SUNDIALS's C frames.
int rhs_callback(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) noexcept {
  return eval_rhs(*static_cast<CallbackData*>(user_data), t, y, ydot);
}

// cb.ybuf <- project(t, y), guarded: false (and the integration aborted with a message) if
// project throws or changes the size of y.
bool project_into_buffer(CallbackData& cb, sunrealtype t, N_Vector y) noexcept {
  try {
    cb.load(y);
    cb.sys->project(t, cb.ybuf);
    if (cb.ybuf.size() == cb.n) return true;
    cb.abort("project failed", t, "OdeSystem::project resized y");
    cb.ybuf.resize(cb.n);
  } catch (const std::exception& e) {
    cb.abort("project threw", t, e.what());
  } catch (...) {
    cb.abort("project threw", t, "unknown exception");
  }
  return false;
}

// CVODE projection: corr = project(ycur) - ycur (ycur itself is left alone).
int cvode_proj_callback(sunrealtype t, N_Vector ycur, N_Vector corr, sunrealtype /*eps_proj*/,
                        N_Vector /*err*/, void* user_data) noexcept {
  auto& cb = *static_cast<CallbackData*>(user_data);
  if (cb.aborted || !project_into_buffer(cb, t, ycur)) return -1;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(corr), cb.n) =
      cb.ybuf - Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(ycur), cb.n);
  return 0;
}

// ARKODE post-step processing: y <- project(t, y) in place.
int erk_postprocess_callback(sunrealtype t, N_Vector y, void* user_data) noexcept {
  auto& cb = *static_cast<CallbackData*>(user_data);
  if (cb.aborted || !project_into_buffer(cb, t, y)) return -1;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(y), cb.n) = cb.ybuf;
  return 0;
}

// SUNDIALS error/warning handler: keep the last error message instead of printing it.
void error_callback(int error_code, const char* module, const char* function, char* msg,
                    void* user_data) noexcept {
  if (error_code >= 0) return;  // warnings (e.g. "t + h = t") are not failures
  auto& cb = *static_cast<CallbackData*>(user_data);
  try {
    cb.sundials_msg = std::string(module ? module : "?") + "::" + (function ? function : "?") +
                      ": " + (msg ? msg : "");
  } catch (...) {
  }
}

// Throw IntegratorError if a SUNDIALS set-up call failed (not expected with valid options).
void check_setup(int flag, const char* call, Method m) {
  if (flag < 0) {
    throw IntegratorError(std::string(method_name(m)) + ": " + call + " failed with " +
                          flag_name(m, flag));
  }
}

// "a; b; c" from the non-empty parts.
void append_part(std::string& detail, const std::string& part) {
  if (part.empty()) return;
  if (!detail.empty()) detail += "; ";
  detail += part;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

Method parse_method(std::string_view name) {
  if (name == "cvode_bdf") return Method::CvodeBdf;
  if (name == "cvode_adams") return Method::CvodeAdams;
  if (name == "arkode_erk") return Method::ArkodeErk;
  if (name == "rk4") return Method::Rk4;
  if (name == "ros2") return Method::Ros2;
  throw std::invalid_argument("unknown integration method \"" + std::string(name) +
                              "\"; valid methods: cvode_bdf, cvode_adams, arkode_erk, rk4, ros2");
}

std::string_view method_name(Method m) {
  switch (m) {
    case Method::CvodeBdf:
      return "cvode_bdf";
    case Method::CvodeAdams:
      return "cvode_adams";
    case Method::ArkodeErk:
      return "arkode_erk";
    case Method::Rk4:
      return "rk4";
    case Method::Ros2:
      return "ros2";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------

struct Integrator::Impl {
  Impl(OdeSystem& s, const IntegratorOptions& o);

  void advance_to(double t_end);

  // y <- project(t, y), translating exceptions into IntegratorError.
  void project_or_throw(double t, Eigen::VectorXd& y, double t_from, double t_end);
  // Integrators; each works on y in place and updates h, throws IntegratorError.
  void integrate_cvode(double t0, double t_end, Eigen::VectorXd& y, double& h);
  void integrate_erk(double t0, double t_end, Eigen::VectorXd& y, double& h);
  void integrate_rk4(double t0, double t_end, Eigen::VectorXd& y, double step);
  // One classical RK4 step of size dt from (t, y) into y; throws IntegratorError.
  void rk4_step(double t, double dt, Eigen::VectorXd& y, double t_from, double t_end);
  // Build the IntegratorError message.
  [[noreturn]] void fail(double t_from, double t_end, double t_reached, const std::string& flag,
                         const std::string& detail) const;

  OdeSystem& sys;
  IntegratorOptions opt;
  Eigen::Index n;

  bool initialized = false;
  double t = 0.0;       // current time, s
  Eigen::VectorXd y;    // current state
  double h_next = 0.0;  // initial step of the next advance, s
  Stats stats;

  CallbackData cb;
  // RK4 work vectors.
  Eigen::VectorXd k1, k2, k3, k4, ytmp;

  // SUNDIALS objects; members are destroyed in reverse order, so the integrator memory goes
  // first and the context last.
  ContextPtr ctx;
  VectorPtr nv_y;
  MatrixPtr mat;
  LinSolPtr linsol;
  NonlinSolPtr nonlinsol;
  CvodePtr cvode;
  ErkPtr erk;
};

Integrator::Impl::Impl(OdeSystem& s, const IntegratorOptions& o) : sys(s), opt(o), n(0) {
  auto finite = [](const char* field, double v) {
    if (!std::isfinite(v))
      bad_arg(std::string("IntegratorOptions::") + field + " = " + num(v) + " is not finite");
  };
  finite("rtol", opt.rtol);
  finite("atol", opt.atol);
  finite("max_step", opt.max_step);
  finite("initial_step", opt.initial_step);
  finite("rk4_step", opt.rk4_step);
  if (!(opt.rtol > 0.0)) bad_arg("IntegratorOptions::rtol = " + num(opt.rtol) + " must be > 0");
  if (!(opt.atol >= 0.0)) bad_arg("IntegratorOptions::atol = " + num(opt.atol) + " must be >= 0");
  if (!(opt.max_step >= 0.0))
    bad_arg("IntegratorOptions::max_step = " + num(opt.max_step) + " must be >= 0 (0 = none)");
  if (!(opt.initial_step >= 0.0))
    bad_arg("IntegratorOptions::initial_step = " + num(opt.initial_step) +
            " must be >= 0 (0 = automatic)");
  if (!(opt.rk4_step > 0.0))
    bad_arg("IntegratorOptions::rk4_step = " + num(opt.rk4_step) + " must be > 0");
  if (opt.max_num_steps <= 0)
    bad_arg("IntegratorOptions::max_num_steps = " + std::to_string(opt.max_num_steps) +
            " must be > 0");
  switch (opt.method) {
    case Method::CvodeBdf:
    case Method::CvodeAdams:
    case Method::ArkodeErk:
    case Method::Rk4:
    case Method::Ros2:
      break;
    default:
      bad_arg("IntegratorOptions::method = " + std::to_string(static_cast<int>(opt.method)) +
              " is not a valid Method");
  }
  const int size = sys.size();
  if (size <= 0) bad_arg("OdeSystem::size() = " + std::to_string(size) + " must be > 0");
  n = size;

  cb.sys = &sys;
  cb.n = n;
  cb.ybuf.setZero(n);
  cb.ydotbuf.setZero(n);
  y.resize(0);
  h_next = opt.initial_step;
  // RK4 work vectors (also used by the SUNDIALS methods for intervals too short to start on).
  k1.setZero(n);
  k2.setZero(n);
  k3.setZero(n);
  k4.setZero(n);
  ytmp.setZero(n);
  // No SUNDIALS objects for RK4, nor for ROS2 (a MechanicalSystem method, driven elsewhere).
  if (opt.method == Method::Rk4 || opt.method == Method::Ros2) return;

  SUNContext c = nullptr;
  if (SUNContext_Create(nullptr, &c) != 0 || c == nullptr)
    throw std::runtime_error("hbm::sim::Integrator: SUNContext_Create failed");
  ctx.reset(c);
  nv_y.reset(N_VNew_Serial(static_cast<sunindextype>(n), ctx.get()));
  if (!nv_y) throw std::runtime_error("hbm::sim::Integrator: N_VNew_Serial failed");
  N_VConst(0.0, nv_y.get());
  const Method m = opt.method;

  if (m == Method::CvodeBdf || m == Method::CvodeAdams) {
    cvode.reset(CVodeCreate(m == Method::CvodeBdf ? CV_BDF : CV_ADAMS, ctx.get()));
    if (!cvode) throw std::runtime_error("hbm::sim::Integrator: CVodeCreate failed");
    void* mem = cvode.get();
    check_setup(CVodeSetErrHandlerFn(mem, error_callback, &cb), "CVodeSetErrHandlerFn", m);
    check_setup(CVodeInit(mem, rhs_callback, 0.0, nv_y.get()), "CVodeInit", m);
    check_setup(CVodeSetUserData(mem, &cb), "CVodeSetUserData", m);
    check_setup(CVodeSStolerances(mem, opt.rtol, opt.atol), "CVodeSStolerances", m);
    check_setup(CVodeSetMaxNumSteps(mem, opt.max_num_steps), "CVodeSetMaxNumSteps", m);
    check_setup(CVodeSetMaxStep(mem, opt.max_step), "CVodeSetMaxStep", m);  // 0 = no limit
    if (m == Method::CvodeBdf) {
      const auto sn = static_cast<sunindextype>(n);
      mat.reset(SUNDenseMatrix(sn, sn, ctx.get()));
      if (!mat) throw std::runtime_error("hbm::sim::Integrator: SUNDenseMatrix failed");
      linsol.reset(SUNLinSol_Dense(nv_y.get(), mat.get(), ctx.get()));
      if (!linsol) throw std::runtime_error("hbm::sim::Integrator: SUNLinSol_Dense failed");
      check_setup(CVodeSetLinearSolver(mem, linsol.get(), mat.get()), "CVodeSetLinearSolver", m);
      // No Jacobian function: CVODE's difference-quotient Jacobian is used.
      check_setup(CVodeSetProjFn(mem, cvode_proj_callback), "CVodeSetProjFn", m);
      check_setup(CVodeSetProjErrEst(mem, SUNFALSE), "CVodeSetProjErrEst", m);
    } else {
      nonlinsol.reset(SUNNonlinSol_FixedPoint(nv_y.get(), 0, ctx.get()));
      if (!nonlinsol)
        throw std::runtime_error("hbm::sim::Integrator: SUNNonlinSol_FixedPoint failed");
      check_setup(CVodeSetNonlinearSolver(mem, nonlinsol.get()), "CVodeSetNonlinearSolver", m);
    }
  } else {
    erk.reset(ERKStepCreate(rhs_callback, 0.0, nv_y.get(), ctx.get()));
    if (!erk) throw std::runtime_error("hbm::sim::Integrator: ERKStepCreate failed");
    void* mem = erk.get();
    check_setup(ERKStepSetErrHandlerFn(mem, error_callback, &cb), "ERKStepSetErrHandlerFn", m);
    check_setup(ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum", m);
    check_setup(ERKStepSetUserData(mem, &cb), "ERKStepSetUserData", m);
    check_setup(ERKStepSStolerances(mem, opt.rtol, opt.atol), "ERKStepSStolerances", m);
    check_setup(ERKStepSetMaxNumSteps(mem, opt.max_num_steps), "ERKStepSetMaxNumSteps", m);
    check_setup(ERKStepSetMaxStep(mem, opt.max_step), "ERKStepSetMaxStep", m);  // 0 = no limit
    check_setup(ERKStepSetPostprocessStepFn(mem, erk_postprocess_callback),
                "ERKStepSetPostprocessStepFn", m);
  }
}

void Integrator::Impl::fail(double t_from, double t_end, double t_reached, const std::string& flag,
                            const std::string& detail) const {
  std::string msg = std::string(method_name(opt.method)) + ": integration from t = " + num(t_from) +
                    " s to t = " + num(t_end) + " s failed at t = " + num(t_reached) + " s";
  if (!flag.empty()) msg += " with " + flag;
  if (!detail.empty()) msg += ": " + detail;
  throw IntegratorError(msg);
}

void Integrator::Impl::project_or_throw(double tp, Eigen::VectorXd& yp, double t_from,
                                        double t_end) {
  try {
    sys.project(tp, yp);
  } catch (const std::exception& e) {
    fail(t_from, t_end, tp, "", std::string("project threw at t = ") + num(tp) + " s: " + e.what());
  } catch (...) {
    fail(t_from, t_end, tp, "", "project threw at t = " + num(tp) + " s: unknown exception");
  }
  if (yp.size() != n) fail(t_from, t_end, tp, "", "OdeSystem::project resized y");
}

void Integrator::Impl::integrate_cvode(double t0, double t_end, Eigen::VectorXd& yv, double& h) {
  void* mem = cvode.get();
  const Method m = opt.method;
  Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(nv_y.get()), n) = yv;
  check_setup(CVodeReInit(mem, t0, nv_y.get()), "CVodeReInit", m);
  check_setup(CVodeSetInitStep(mem, h), "CVodeSetInitStep", m);  // 0 = automatic estimate
  check_setup(CVodeSetStopTime(mem, t_end), "CVodeSetStopTime", m);
  sunrealtype tret = t0;
  const int flag = CVode(mem, t_end, nv_y.get(), &tret, CV_NORMAL);

  long nst = 0, netf = 0, ncfn = 0;
  CVodeGetNumSteps(mem, &nst);
  CVodeGetNumErrTestFails(mem, &netf);
  CVodeGetNumNonlinSolvConvFails(mem, &ncfn);
  stats.steps += nst;
  stats.failed_steps += netf + ncfn;

  if (flag < 0) {
    std::string detail;
    append_part(detail, cb.user_error);
    append_part(detail, cb.nonfinite);
    append_part(detail, cb.sundials_msg);
    fail(t0, t_end, tret, flag_name(m, flag), detail);
  }
  yv = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(nv_y.get()), n);
  sunrealtype hcur = 0.0;
  CVodeGetCurrentStep(mem, &hcur);  // the step CVODE would try next
  h = (std::isfinite(hcur) && hcur > 0.0) ? hcur : 0.0;
}

void Integrator::Impl::integrate_erk(double t0, double t_end, Eigen::VectorXd& yv, double& h) {
  void* mem = erk.get();
  const Method m = opt.method;
  // ERKStep is driven in one-step mode so that the last accepted (t, y) is known: ERKStep
  // (SUNDIALS 6.4) treats a recoverable rhs failure (non-finite ydot) as fatal
  // (ARK_UNREC_RHSFUNC_ERR), and its failure return does not give the last accepted time. Recovery
  // is emulated: restart from the last accepted step with a 4x smaller step, at most kMaxRetries
  // times per advance_to. All of this is a deterministic function of (t0, y, h), so save/restore
  // stays bit-identical.
  constexpr int kMaxRetries = 10;
  double t_acc = t0;  // last accepted time, s
  Eigen::VectorXd y_acc = yv;
  double h_start = h;
  long steps = 0;  // accepted steps in this advance_to
  int retries = 0;
  bool done = false;
  while (!done) {
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(nv_y.get()), n) = y_acc;
    // ReInit (not Reset): also clears the error and step-size history of the controller.
    check_setup(ERKStepReInit(mem, rhs_callback, t_acc, nv_y.get()), "ERKStepReInit", m);
    check_setup(ERKStepSetInitStep(mem, h_start), "ERKStepSetInitStep", m);  // 0 = automatic
    check_setup(ERKStepSetStopTime(mem, t_end), "ERKStepSetStopTime", m);
    int flag = 0;
    sunrealtype tret = t_acc;
    while (true) {
      if (steps >= opt.max_num_steps) {
        flag = ARK_TOO_MUCH_WORK;
        break;
      }
      flag = ERKStepEvolve(mem, t_end, nv_y.get(), &tret, ARK_ONE_STEP);
      if (flag < 0) break;
      ++steps;
      t_acc = tret;
      y_acc = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(nv_y.get()), n);
      if (flag == ARK_TSTOP_RETURN || tret >= t_end) {
        done = true;
        break;
      }
    }
    long nst = 0, attempts = 0;
    ERKStepGetNumSteps(mem, &nst);
    ERKStepGetNumStepAttempts(mem, &attempts);
    stats.steps += nst;
    stats.failed_steps += attempts - nst;
    if (done) break;

    if (flag == ARK_UNREC_RHSFUNC_ERR && !cb.aborted && !cb.nonfinite.empty() &&
        retries < kMaxRetries) {
      sunrealtype h_fail = 0.0;
      ERKStepGetCurrentStep(mem, &h_fail);  // the step whose stage gave the non-finite ydot
      if (!(std::isfinite(h_fail) && h_fail > 0.0)) h_fail = t_end - t_acc;
      ++retries;
      ++stats.failed_steps;
      h_start = 0.25 * h_fail;
      continue;
    }
    std::string detail;
    if (flag == ARK_TOO_MUCH_WORK) {
      detail = "max_num_steps = " + std::to_string(opt.max_num_steps) +
               " internal steps taken before reaching t_end";
    }
    append_part(detail, cb.user_error);
    append_part(detail, cb.nonfinite);
    if (flag == ARK_UNREC_RHSFUNC_ERR && !cb.nonfinite.empty() && !cb.aborted)
      append_part(detail, "gave up after " + std::to_string(retries) + " step reductions");
    append_part(detail, cb.sundials_msg);
    fail(t0, t_end, flag == ARK_TOO_MUCH_WORK ? t_acc : tret, flag_name(m, flag), detail);
  }
  yv = y_acc;
  sunrealtype hcur = 0.0;
  ERKStepGetCurrentStep(mem, &hcur);  // the step ARKODE would try next
  h = (std::isfinite(hcur) && hcur > 0.0) ? hcur : 0.0;
}

void Integrator::Impl::rk4_step(double ts, double dt, Eigen::VectorXd& yv, double t_from,
                                double t_end) {
  auto f = [&](double tf, const Eigen::VectorXd& yf, Eigen::VectorXd& kf) {
    try {
      ++cb.rhs_evals;
      sys.rhs(tf, yf, kf);
    } catch (const std::exception& e) {
      fail(t_from, t_end, ts, "", std::string("rhs threw at t = ") + num(tf) + " s: " + e.what());
    } catch (...) {
      fail(t_from, t_end, ts, "", "rhs threw at t = " + num(tf) + " s: unknown exception");
    }
    if (kf.size() != n) {
      const auto sz = kf.size();
      kf.setZero(n);
      fail(t_from, t_end, ts, "",
           "OdeSystem::rhs resized ydot from " + std::to_string(n) + " to " + std::to_string(sz));
    }
    if (!kf.allFinite()) {
      Eigen::Index i = 0;
      while (i < n && std::isfinite(kf[i])) ++i;
      fail(t_from, t_end, ts, "",
           "rhs returned a non-finite derivative at t = " + num(tf) + " s: ydot[" +
               std::to_string(i) + "] = " + num(kf[i]) + " (rk4 cannot reduce its step)");
    }
  };
  const double half = 0.5 * dt;
  f(ts, yv, k1);
  ytmp = yv + half * k1;
  f(ts + half, ytmp, k2);
  ytmp = yv + half * k2;
  f(ts + half, ytmp, k3);
  ytmp = yv + dt * k3;
  f(ts + dt, ytmp, k4);
  yv += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

void Integrator::Impl::integrate_rk4(double t0, double t_end, Eigen::VectorXd& yv, double step) {
  // Steps t_k = t0 + k*step while the remainder exceeds step by more than a rounding margin;
  // then one last step onto t_end (length in (0, step*(1+1e-9)]). No tiny tail steps.
  long k = 0;
  double ts = t0;
  while (true) {
    const double remaining = t_end - ts;
    const bool last = remaining <= step * (1.0 + 1e-9);
    if (k >= opt.max_num_steps) {
      fail(t0, t_end, ts, "",
           "too much work: max_num_steps = " + std::to_string(opt.max_num_steps) +
               " rk4 steps of " + num(step) + " s taken before reaching t_end");
    }
    const double t_next = last ? t_end : t0 + static_cast<double>(k + 1) * step;
    rk4_step(ts, t_next - ts, yv, t0, t_end);
    ++k;
    ++stats.steps;
    ts = t_next;
    project_or_throw(ts, yv, t0, t_end);
    if (last) break;
  }
}

void Integrator::Impl::advance_to(double t_end) {
  if (!initialized) throw std::logic_error("Integrator::advance_to called before reset()");
  if (!std::isfinite(t_end))
    bad_arg("Integrator::advance_to: t_end = " + num(t_end) + " is not finite");
  if (t_end < t)
    bad_arg("Integrator::advance_to: t_end = " + num(t_end) + " s is before time() = " + num(t) +
            " s");
  if (t_end == t) return;

  cb.clear();
  Eigen::VectorXd yw = y;  // work copy: the state is committed only on success
  double h = h_next;
  const long evals_before = cb.rhs_evals;
  struct EvalCounter {  // add the rhs calls to the stats however we leave
    Stats& s;
    const CallbackData& c;
    long before;
    ~EvalCounter() { s.rhs_evals += c.rhs_evals - before; }
  } counter{stats, cb, evals_before};

  project_or_throw(t, yw, t, t_end);

  const double span = t_end - t;
  const double tiny =
      64.0 * std::numeric_limits<double>::epsilon() * std::max({std::abs(t), std::abs(t_end), 1.0});
  if (span <= tiny) {
    // Too short for SUNDIALS to start on (CV_TOO_CLOSE): one RK4 step; h_next is kept.
    rk4_step(t, span, yw, t, t_end);
    ++stats.steps;
    project_or_throw(t_end, yw, t, t_end);
  } else {
    switch (opt.method) {
      case Method::CvodeBdf:
      case Method::CvodeAdams:
        integrate_cvode(t, t_end, yw, h);
        project_or_throw(t_end, yw, t, t_end);
        break;
      case Method::ArkodeErk:
        integrate_erk(t, t_end, yw, h);
        project_or_throw(t_end, yw, t, t_end);
        break;
      case Method::Rk4:
        integrate_rk4(t, t_end, yw, opt.rk4_step);
        break;
      case Method::Ros2:
        throw std::logic_error(
            "Integrator::advance_to: ros2 integrates a MechanicalSystem (hbm/sim/implicit.hpp), "
            "not an OdeSystem");
    }
  }
  if (!yw.allFinite()) fail(t, t_end, t_end, "", "the integrated state is not finite");

  y.swap(yw);
  t = t_end;
  h_next = h;
}

// ---------------------------------------------------------------------------------------------

Integrator::Integrator(OdeSystem& sys, const IntegratorOptions& opt)
    : impl_(std::make_unique<Impl>(sys, opt)) {}
Integrator::~Integrator() = default;
Integrator::Integrator(Integrator&&) noexcept = default;
Integrator& Integrator::operator=(Integrator&&) noexcept = default;

void Integrator::reset(double t0, const Eigen::VectorXd& y0) {
  Impl& p = *impl_;
  if (!std::isfinite(t0)) bad_arg("Integrator::reset: t0 = " + num(t0) + " is not finite");
  if (y0.size() != p.n)
    bad_arg("Integrator::reset: y0.size() = " + std::to_string(y0.size()) +
            " but OdeSystem::size() = " + std::to_string(p.n));
  if (!y0.allFinite()) bad_arg("Integrator::reset: y0 is not finite");
  p.t = t0;
  p.y = y0;
  p.h_next = p.opt.initial_step;
  p.stats = Stats{};
  p.initialized = true;
}

void Integrator::advance_to(double t_end) {
  impl_->advance_to(t_end);
}

double Integrator::time() const {
  return impl_->t;
}
const Eigen::VectorXd& Integrator::state() const {
  return impl_->y;
}
double Integrator::next_step() const {
  return impl_->h_next;
}

IntegratorState Integrator::save() const {
  if (!impl_->initialized) throw std::logic_error("Integrator::save called before reset()");
  return IntegratorState{impl_->t, impl_->y, impl_->h_next};
}

void Integrator::restore(const IntegratorState& s) {
  Impl& p = *impl_;
  if (!std::isfinite(s.t))
    bad_arg("Integrator::restore: IntegratorState::t = " + num(s.t) + " is not finite");
  if (s.y.size() != p.n)
    bad_arg("Integrator::restore: IntegratorState::y.size() = " + std::to_string(s.y.size()) +
            " but OdeSystem::size() = " + std::to_string(p.n));
  if (!s.y.allFinite()) bad_arg("Integrator::restore: IntegratorState::y is not finite");
  if (!std::isfinite(s.h_next) || s.h_next < 0.0)
    bad_arg("Integrator::restore: IntegratorState::h_next = " + num(s.h_next) +
            " must be finite and >= 0");
  p.t = s.t;
  p.y = s.y;
  p.h_next = s.h_next;
  p.initialized = true;
}

Integrator::Stats Integrator::stats() const {
  return impl_->stats;
}
const IntegratorOptions& Integrator::options() const {
  return impl_->opt;
}

}  // namespace hbm::sim
