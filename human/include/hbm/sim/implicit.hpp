// Implicit time stepping of a mechanical system on its configuration manifold, and its
// linearisation (the stiffness audit and the seated start use both).
//
// THE SYSTEM (MechanicalSystem). A configuration q (nq values, unit quaternions among them) with
// a retraction q (+) dq by a tangent vector dq (nv values: rad, m), a velocity v (nv, rad/s, m/s)
// in the same tangent coordinates (dq/dt = v), and first-order auxiliary states u (na):
//   dv/dt = a(t, q, v, u),   du/dt = w(t, q, v, u).
//
// LINEARISATION (jacobian()). J = d(a, w) / d(dq, v, u), a dense (nv + na) x (2 nv + na) matrix,
// columns [dq | v | u], by forward differences: column j = (f(x + eps_j e_j) - f(x)) / eps_j,
// dq perturbed through the retraction, eps_j = kFdStep (1 + |x_j|) (kFdStep = 1e-7: rad, m, m/s
// and the auxiliary states' units alike). 2 nv + na + 1 evaluations of the rates.
//
// BACKWARD (IMPLICIT) EULER with modified Newton (step()):
//   v1 = v0 + h a(t1, q1, v1, u1),   u1 = u0 + h w(t1, q1, v1, u1),   q1 = q0 (+) h v1
// in the unknowns x = (v1, u1), from the guess x = (v0, u0). The Newton matrix is
//   N = I - h [ J_v + h J_q , J_u ]      (rows a and w; J_q, J_v, J_u the column blocks of J)
// with J kept from step to step while Newton converges within Options::slow_iterations,
// rebuilt at the next step's start otherwise, and rebuilt at once when an iteration stops
// contracting (a correction larger than 0.9 times the previous one) (Hairer & Wanner, Solving ODEs
// II, IV.8: the simplified Newton iteration). Newton has converged when the WRMS norm of its last
// correction, weights 1 / (rtol |x_i| + atol), is at most 1. A step whose Newton iteration fails
// with a fresh Jacobian returns false and leaves the state as it was: the caller takes a smaller
// step. The method is first order and L-stable: every mode with h |lambda| >> 1 is damped out,
// which is what a dynamic relaxation to rest wants and what a crash's transient does not (it is not
// the crash integrator).
//
// Deterministic: the same calls give the same results bit for bit (no threads, no randomness).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <span>
#include <utility>
#include <vector>

namespace hbm::sim {

/// A second-order system on a manifold with auxiliary first-order states (see the header).
class MechanicalSystem {
 public:
  virtual ~MechanicalSystem() = default;
  virtual int nq() const = 0;  // configuration size
  virtual int nv() const = 0;  // tangent (velocity) size
  virtual int na() const = 0;  // auxiliary states, >= 0
  /// out = q (+) dq (a configuration, normalised); dq in tangent coordinates (nv).
  virtual void retract(const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                       Eigen::VectorXd& out) = 0;
  /// a (nv) and w (na) at (t, q, v, u); false when a value is not finite.
  virtual bool rates(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                     const Eigen::VectorXd& u, Eigen::VectorXd& a, Eigen::VectorXd& w) = 0;
  /// The rate of dq, for q(t) = q0 (+) dq(t), from the velocity v at q0 (+) dq, in place: the
  /// inverse of the retraction's differential (for a rotation in body coordinates, q0 exp(dq),
  /// d(dq)/dt = omega + dq x omega / 2 + O(|dq|^2)). Default: flat, v unchanged.
  virtual void tangent_rate(const Eigen::VectorXd& dq, Eigen::VectorXd& v) {
    (void)dq;
    (void)v;
  }
};

/// The state of a MechanicalSystem.
struct MechanicalState {
  Eigen::VectorXd q;  // (nq) configuration
  Eigen::VectorXd v;  // (nv) rad/s, m/s
  Eigen::VectorXd u;  // (na) auxiliary states
};

inline constexpr double kFdStep = 1e-7;  // relative forward-difference step (see the header)

/// J = d(a, w)/d(dq, v, u) at (t, x), (nv + na) x (2 nv + na), by forward differences. Returns
/// false (J unspecified) when an evaluation is not finite.
bool jacobian(MechanicalSystem& sys, double t, const MechanicalState& x, Eigen::MatrixXd& J);
/// The same with the columns shared between sys and `helpers`, each helper an independent copy of
/// sys (its own workspace; the same rates for the same arguments) evaluated on a thread of its
/// own beside the caller's. J is the same, bit for bit, whatever the number of helpers: each
/// column is computed from the same arguments by the same function.
bool jacobian(MechanicalSystem& sys, std::span<MechanicalSystem* const> helpers, double t,
              const MechanicalState& x, Eigen::MatrixXd& J);

/// The threads a Jacobian is shared among (jacobian()'s helpers + 1): the machine's hardware
/// threads, at most 2 (the environment variable HBM_JACOBIAN_THREADS, 1 to 8, overrides it; 1:
/// the caller's thread alone).
int jacobian_threads();

/// Backward Euler with simplified Newton (see the header).
class ImplicitEuler {
 public:
  struct Options {
    double rtol = 1e-5;       // 1, Newton's relative tolerance on (v, u)
    double atol = 1e-5;       // m/s, rad/s (and the auxiliary states' units): absolute
    int max_iterations = 10;  // Newton iterations per attempt
    int slow_iterations = 8;  // an accepted step that needed more: rebuild J at the next step
  };
  struct Stats {
    long steps = 0;        // accepted steps
    long evaluations = 0;  // calls of rates(), Jacobians included
    long jacobians = 0;    // Jacobians built
    long factorizations = 0;
    long failures = 0;  // step attempts whose Newton iteration failed
  };

  ImplicitEuler(MechanicalSystem& sys, Options options);
  ImplicitEuler(MechanicalSystem& sys) : ImplicitEuler(sys, Options{}) {}

  /// One step of h (s, > 0) from (t, x): x becomes the state at t + h and true is returned, or
  /// false and x is unchanged (Newton did not converge even with a fresh Jacobian).
  bool step(double t, double h, MechanicalState& x);
  /// Drops the kept Jacobian (the next step builds one): after a jump of the state or the loads.
  void invalidate() { have_jacobian_ = false; }
  /// Copies of the system the Jacobians are shared with (jacobian()'s helpers; empty: none).
  void set_helpers(std::vector<MechanicalSystem*> helpers) { helpers_ = std::move(helpers); }
  const Stats& stats() const { return stats_; }

 private:
  bool attempt(double t, double h, MechanicalState& x);
  MechanicalSystem& sys_;
  std::vector<MechanicalSystem*> helpers_;
  Options opt_;
  Stats stats_;
  Eigen::MatrixXd J_, N_;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu_;
  bool have_jacobian_ = false;
  double h_factored_ = 0.0;
  Eigen::VectorXd q1_, v1_, u1_, a_, w_, r_, dx_, hv_;
};

/// The linearly implicit Rosenbrock method ROS2 (Verwer, Spee, Blom & Hundsdorfer 1999, SIAM J.
/// Sci. Comput. 20:1456), gamma = 1 + 1/sqrt(2), on a MechanicalSystem, z = (dq, v, u):
///   W k1 = F(z_n),   W k2 = F(z_n + h k1) - 2 k1,   W = I - gamma h A,
///   z_n+1 = z_n + h (3/2 k1 + 1/2 k2),   error estimate e = W^-1 h (k1 + k2) / 2
/// (z_n+1 against the first-order z_n + h k1, filtered by W^-1: the first-order solution is not
/// L-stable, its factor for a mode with h lambda -> -inf is 1 - 1/gamma = 0.41, so that unfiltered
/// the estimate keeps about 0.4 times a stiff component's own value and the stiff, damped modes of
/// the light vertebrae, not the accuracy of the motion, limit the step; W^-1 leaves the non-stiff
/// components as they are and scales a stiff one by 1 / (1 - gamma h lambda): Shampine 1982, ACM
/// TOMS 8:93, "Implementation of Rosenbrock methods"; Hairer & Wanner, Solving ODEs II, IV.8, the
/// same filter in RADAU5. NBDL case, default tolerances: 7357 steps unfiltered, 5037 filtered, and
/// the 11 channels rate R >= 0.967 against the reference either way). F = (dq/dt, a, w), dq/dt at
/// the stage point by MechanicalSystem::tangent_rate. A W-method: second order for ANY A (here a
/// Jacobian of jacobian(), kept over many steps), L-stable when A is the exact Jacobian. With A =
/// [0 I 0; J], W reduces to the (nv + na) Newton matrix of ImplicitEuler at gamma h:
///   N k_vu = F_vu + gamma h J_q F_q,   k_q = F_q + gamma h k_v.
/// The factorisations of N are kept per step size (at most kFactorizations) until the Jacobian
/// changes. N is factorised, and J_q applied, in single precision (the right-hand sides and the
/// stages stay double): what W is exactly does not matter to a W-method, and the rounding is a
/// perturbation of W of about 1e-7 relative, far below the Jacobian's own staleness (it is kept
/// for up to kRosJacobianAge of simulated time, hbm/sim/occupant.cpp). The float matrices (J_q
/// 220 x 211 and N's LU 220 x 220 for the 50th male: 380 KB together) fit the core's 1 MB
/// second-level cache where the double ones (760 KB, with the double J kept for N) did not: the
/// three solves of a step read them from memory. Measured on the NBDL case: see README "Speed".
class Ros2 {
 public:
  static constexpr double kGamma = 1.7071067811865475;  // 1 + 1/sqrt(2)
  static constexpr int kFactorizations = 8;
  explicit Ros2(MechanicalSystem& sys) : sys_(sys) {}
  /// The Jacobian (jacobian()'s layout) the W matrices are built from; drops the factorisations.
  void set_jacobian(const Eigen::MatrixXd& J);
  bool has_jacobian() const { return J_.size() > 0; }
  /// One step of h (s) from (t, x) into `out`; `err` the WRMS norm of the error estimate with
  /// weights 1 / (atol + rtol s_i), s_i = 1 for dq, |v_i| or |u_i| (larger of start and end)
  /// otherwise. False (out unspecified) when an evaluation is not finite.
  bool step(double t, double h, const MechanicalState& x, MechanicalState& out, double rtol,
            double atol, double& err);
  long evaluations() const { return evaluations_; }
  long factorizations() const { return factorizations_; }

 private:
  using LU = Eigen::PartialPivLU<Eigen::MatrixXf>;
  const LU& factor(double h);
  void solve(const LU& lu, double gh, const Eigen::VectorXd& F, Eigen::VectorXd& k);
  MechanicalSystem& sys_;
  Eigen::MatrixXd J_;    // (nv + na) x (2 nv + na): d(a, w)/d(dq, v, u)
  Eigen::MatrixXf Jqf_;  // J_'s first nv columns (d(a, w)/d dq), single precision
  std::vector<std::pair<double, LU>> lus_;
  long evaluations_ = 0, factorizations_ = 0;
  Eigen::VectorXd F_, k1_, k2_, a_, w_, dq_, v_, e_, ef_;
  Eigen::VectorXf Fqf_, rhsf_, kf_;
  MechanicalState x2_;
};

}  // namespace hbm::sim
