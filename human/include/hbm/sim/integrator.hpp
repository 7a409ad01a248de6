// Generic time integration of ordinary differential equations dy/dt = f(t, y).
//
// This module knows nothing of the multibody engine: anything that can evaluate a right-hand
// side (and optionally put a state back on its manifold) can be integrated.
//
// Units: time t in seconds (s); the units of y are the system's own, those of f are y's per
// second. Tolerances are dimensionless (rtol) or in y's units (atol).
//
// CONTRACT
//
// * Methods. CvodeBdf: CVODE variable-order BDF (orders 1..5), Newton iteration with a dense
//   direct linear solver (SUNLinSol_Dense + SUNDenseMatrix) and a difference-quotient Jacobian;
//   for stiff systems. CvodeAdams: CVODE variable-order Adams-Moulton (orders 1..12) with a
//   fixed-point (functional) nonlinear solver; for non-stiff systems. ArkodeErk: ARKODE ERKStep,
//   adaptive explicit Runge-Kutta with the Dormand-Prince 5(4) table. Rk4: the classical
//   fixed-step 4th-order Runge-Kutta method implemented here (step IntegratorOptions::rk4_step;
//   the last step of each advance_to is shortened so that it lands on t_end).
//
// * Exact stops. advance_to(t_end) integrates from time() to t_end and afterwards
//   time() == t_end bitwise. The SUNDIALS methods use a stop time (CVodeSetStopTime with
//   CV_NORMAL; ERKStepSetStopTime with ARK_ONE_STEP calls until ARK_TSTOP_RETURN), so they never
//   step past t_end; the returned state is the one SUNDIALS reports at t_end. An interval too short
//   for SUNDIALS to start on
//   (|t_end - t| <= 64 machine epsilons of max(|t|, |t_end|, 1 s)) is covered by one RK4 step.
//
// * Deterministic restarts (save/restore). SUNDIALS's internal history (the Nordsieck array of
//   CVODE, the error-controller history of ARKODE) cannot be copied through its public API.
//   Therefore EVERY advance_to re-initialises the SUNDIALS integrator (CVodeReInit /
//   ERKStepReInit, which also clears the error and step-size history) from the current (t, y),
//   with the initial step size set to h_next: the step size the integrator proposed for its next
//   step at the end of the previous advance_to (after reset() / on the first advance it is
//   IntegratorOptions::initial_step, 0 = SUNDIALS's automatic estimate). Consequently the result
//   of a sequence of advance_to calls depends only on (t, y, h_next) at each call's start, and
//   restore(save()) followed by the same advance_to calls reproduces the states bit for bit, in
//   the same Integrator or in another one built with the same system and options. The price: each
//   advance_to restarts CVODE at order 1, so very short communication intervals cost extra steps.
//   ArkodeErk is driven step by step (ARK_ONE_STEP) so that the last accepted (t, y) is known.
//   The system's rhs() and project() must be deterministic functions of their arguments.
//
// * Projection (OdeSystem::project, e.g. re-normalising unit quaternions). The scheme is:
//     1. at the start of every advance_to, y <- project(t, y) (all methods);
//     2. after every internal step: CvodeBdf through CVODE's projection interface
//        (CVodeSetProjFn; the correction handed to CVODE is project(ycur) - ycur, error
//        projection off), ArkodeErk through ERKStepSetPostprocessStepFn, Rk4 after each step.
//        CvodeAdams: CVODE supports projection only with BDF, so there is NO projection inside an
//        Adams advance; the state drifts off the manifold within one advance_to and is put back
//        by steps 1 and 3 only;
//     3. the state returned at t_end (interpolated by SUNDIALS) <- project(t_end, y).
//   project() must be idempotent (projecting a projected state leaves it unchanged, up to
//   rounding). The default project() does nothing.
//
// * Failures. SUNDIALS is C: no exception crosses its callbacks. If rhs() or project() throws,
//   the callback stores the message and returns an unrecoverable flag; advance_to then throws
//   IntegratorError containing that message. If rhs() returns a non-finite ydot, the callback
//   returns a recoverable flag (the integrator may cut its step and retry); if the integration
//   finally fails the message says so. CVODE retries by itself; ERKStep (SUNDIALS 6.4) cannot,
//   so the Integrator restarts it from the last accepted step with a 4x smaller initial step, at
//   most 10 times per advance_to. Any SUNDIALS failure throws IntegratorError naming the
//   method, the time reached, the SUNDIALS flag name (e.g. CV_TOO_MUCH_WORK) and SUNDIALS's own
//   message. Rk4 throws IntegratorError on a non-finite ydot at once (it cannot cut its step).
//   After an IntegratorError, time(), state() and save() are those at the start of the failed
//   advance_to (strong guarantee); the Integrator may be reset, restored, reused or destroyed.
//
// * Argument errors (bad options, wrong vector sizes, non-finite inputs, t_end < time()) throw
//   std::invalid_argument naming the field or argument and its value; using the Integrator
//   before reset() throws std::logic_error.
//
// * Threads and resources. Each Integrator owns its own SUNContext and all SUNDIALS objects
//   (freed by its destructor, also after failures); there are no globals, so distinct Integrators
//   may be used concurrently on distinct threads. One Integrator must not be used by two threads
//   at a time. An Integrator keeps a reference to its OdeSystem, which must outlive it.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace hbm::sim {

// An ODE system dy/dt = f(t, y) with an optional projection onto its manifold.
struct OdeSystem {
  virtual ~OdeSystem() = default;
  // Number of state variables n (> 0, constant for the object's lifetime).
  virtual int size() const = 0;
  // ydot = f(t, y): t in s, y of size n, ydot already sized n on entry (must stay so), in y's
  // units per second. May throw (the Integrator reports the message in an IntegratorError).
  virtual void rhs(double t, const Eigen::VectorXd& y, Eigen::VectorXd& ydot) = 0;
  // Put y (size n, at time t in s) back on its manifold in place (e.g. normalise quaternions).
  // Must be idempotent. Default: no projection. May throw.
  virtual void project(double t, Eigen::VectorXd& y) {
    (void)t;
    (void)y;
  }
};

// Integration method (see the contract at the top of this file).
enum class Method {
  CvodeBdf,    // "cvode_bdf": CVODE BDF, Newton + dense LU, DQ Jacobian (stiff)
  CvodeAdams,  // "cvode_adams": CVODE Adams-Moulton, fixed-point iteration (non-stiff)
  ArkodeErk,   // "arkode_erk": ARKODE ERKStep, adaptive Dormand-Prince 5(4)
  Rk4,         // "rk4": classical fixed-step RK4
  Ros2,        // "ros2": linearly implicit Rosenbrock (W-) method of order 2 on a
               // MechanicalSystem (hbm/sim/implicit.hpp, Ros2); not an OdeSystem method: the
               // occupant simulation drives it, Integrator::advance_to refuses it
};

// Parse "cvode_bdf", "cvode_adams", "arkode_erk", "rk4" or "ros2" (exact, lower case). Throws
// std::invalid_argument naming the bad value and listing the valid ones.
Method parse_method(std::string_view name);
// The name parse_method accepts for m, e.g. "cvode_bdf".
std::string_view method_name(Method m);

// Integrator settings. All fields are validated by the Integrator constructor, whatever the
// method (finite values only).
struct IntegratorOptions {
  Method method = Method::CvodeBdf;  // integration method
  double rtol = 1e-6;                // relative tolerance, dimensionless, > 0 (SUNDIALS methods)
  double atol = 1e-9;                // absolute tolerance, in y's units, >= 0 (SUNDIALS methods)
  double max_step = 0.0;        // largest internal step, s, >= 0; 0 = no limit (SUNDIALS methods)
  double initial_step = 0.0;    // first internal step after reset(), s, >= 0; 0 = automatic
  double rk4_step = 1e-4;       // fixed step of Rk4, s, > 0
  long max_num_steps = 100000;  // most internal steps within ONE advance_to call, > 0
};

// Everything needed to continue an integration bit-identically (see save/restore).
struct IntegratorState {
  double t = 0.0;       // time, s
  Eigen::VectorXd y;    // state at t, size n
  double h_next = 0.0;  // initial internal step for the next advance_to, s; 0 = automatic
};

// Thrown by advance_to when the integration fails (see the contract).
class IntegratorError : public std::runtime_error {
 public:
  explicit IntegratorError(const std::string& what) : std::runtime_error(what) {}
};

// Integrates an OdeSystem in time (see the contract at the top of this file).
class Integrator {
 public:
  // Keeps a reference to sys (must outlive *this). Validates opt: throws std::invalid_argument
  // naming the field and its value (rtol <= 0, atol < 0, max_step < 0, initial_step < 0,
  // rk4_step <= 0, max_num_steps <= 0, any NaN/Inf) or if sys.size() <= 0; std::runtime_error
  // (or IntegratorError) if SUNDIALS cannot be set up (out of memory).
  Integrator(OdeSystem& sys, const IntegratorOptions& opt);
  ~Integrator();
  // Movable (a moved-from Integrator may only be destroyed or assigned to), not copyable.
  Integrator(Integrator&&) noexcept;
  Integrator& operator=(Integrator&&) noexcept;
  Integrator(const Integrator&) = delete;
  Integrator& operator=(const Integrator&) = delete;

  // Start a new integration at time t0 (s) from y0 (size sys.size(), finite); h_next becomes
  // options().initial_step and the statistics are zeroed. y0 is stored as given (it is
  // projected at the start of the first advance_to). Throws std::invalid_argument.
  void reset(double t0, const Eigen::VectorXd& y0);
  // Integrate from time() to t_end (s); afterwards time() == t_end exactly. t_end == time() is a
  // no-op; t_end < time() or a non-finite t_end throws std::invalid_argument; a failed
  // integration throws IntegratorError and leaves the state unchanged.
  void advance_to(double t_end);

  // Current time, s.
  double time() const;
  // Current state, size n (empty before reset()).
  const Eigen::VectorXd& state() const;
  // Initial internal step the next advance_to will use, s (0 = automatic).
  double next_step() const;

  // Snapshot of (t, y, h_next). Throws std::logic_error before reset() / restore().
  IntegratorState save() const;
  // Continue from a snapshot: restore(save()) then advance_to(...) reproduces exactly what
  // advancing without the save/restore gives. Throws std::invalid_argument if s.y.size() !=
  // sys.size() or a value is non-finite or s.h_next < 0. Statistics are not changed. May be used
  // instead of reset() on a new Integrator (same system and options give the same results).
  void restore(const IntegratorState& s);

  // Work counters since construction or the last reset(), summed over all advance_to calls.
  struct Stats {
    long steps = 0;         // successful internal steps
    long rhs_evals = 0;     // calls of OdeSystem::rhs (including those for Jacobians)
    long failed_steps = 0;  // rejected step attempts (error test or nonlinear solver failures)
    long jacobians = 0;       // Jacobians built (ros2 only; 0 for the other methods)
    long factorizations = 0;  // LU factorisations of the step matrix (ros2 only)
  };
  Stats stats() const;

  // The options this Integrator was built with.
  const IntegratorOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hbm::sim
