// The 1-D characteristic law of a lumped joint resistance: the moment (N m) or force (N) that the
// ligaments, discs, capsules and passive muscles of a joint oppose to a deflection x (rad or m) of
// one joint coordinate and to its rate xdot (rad/s or m/s). Happee et al. (1998), "MODEL SETUP":
// "lumped joint resistance ... non-linear stiffness functions and energy dissipation using
// hysteresis or damping". Model/Data style: a Characteristic is constant once built; the history
// it needs (the last excursion on each side) lives apart in a HysteresisState.
//
// THE LAW. The resistance R (the load the tissue opposes to the deflection; the generalized force
// the joint receives is -R) is
//
//     R(x, xdot; h) = E(x; h) + c xdot
//
// with, writing d = |x|, L(d) = g(d) + S(d) the loading function of the side x lies on (its
// loading curve g plus its range-of-motion stop S, both below) and g = the loading curve of the
// side x lies on (g_pos for x > 0, g_neg for x < 0, both >= 0 functions of the magnitude d with
// g(0) = 0, strictly increasing):
//
//   * loading curve g(d): monotone piecewise-cubic Hermite interpolation (Fritsch & Carlson 1980,
//     SIAM J Numer Anal 17:238, "PCHIP": interior knot slopes the weighted harmonic mean of the
//     adjacent secants, end slopes the secant of the end interval) through a table (d_i, g_i) in
//     physical units, with d_0 = 0, g_0 = 0; C1, strictly increasing, no overshoot; beyond the
//     last point it continues linearly with the end slope (C1).
//
//   * hysteresis over the whole loading function, stop included (elastic part E): let d_m >= 0
//     be the largest excursion reached on this side since the joint last passed through (or stood
//     at) its neutral position, and eta in [0, 1) the fraction of the loading energy dissipated on
//     unloading (per side). Then
//         E = sign(x) L(d)                                  if d >= d_m      (loading)
//         E = sign(x) L( max(0, d - eta d_m) / (1 - eta) )  if d <  d_m      (unloading/reloading)
//     i.e. the unloading curve is the loading function compressed along the deflection axis towards
//     the turning point (d_m, L(d_m)): it passes through the turning point, reaches zero load at
//     the residual deflection eta d_m and carries no load between 0 and eta d_m. Its area is
//     (1 - eta) times the area under the loading function, so a load-unload half cycle from 0 to
//     d_m dissipates exactly eta * integral_0^d_m L, of the stop's energy as of the curve's
//     (issue 22: with the stop outside the hysteresis, a joint driven onto its stop returned all
//     the stop's energy; MADYMO's joint restraints, the paper's, apply their hysteresis to the
//     whole characteristic). Reloading below d_m follows the same unloading
//     curve back to the turning point (no further loss, as in MADYMO's hysteresis models in which
//     the unloading function is scaled to pass through the point of maximum deflection), and
//     continues on the loading function beyond it. The history of a side is cleared (d_m = 0) when
//     the deflection is at or beyond neutral on the other side: a full swing through neutral closes
//     the loop, so cyclic loading through neutral dissipates eta per half cycle.
//
//     Continuity (why the integrators are happy): for a FIXED history, E is a continuous function
//     of x: at d = d_m both expressions give L(d_m); at d = eta d_m the unloading curve is L(0) =
//     0; at x = 0 both sides give 0. The history changes only in update_history(), between
//     integrator steps, and only in ways that leave E(x) at the current x unchanged: raising d_m to
//     the current d (E = L(d) before and after), or clearing the history of the side x is not on.
//     So the load never jumps; only the slope switches (from L'/(1 - eta) to L' at a turning
//     point), which the step-size control absorbs.
//
//   * range-of-motion stop S (per side, added to the loading curve beyond the anatomical limit d_s,
//     part of the loading function L and so of its hysteresis):
//         S = sign(x) k_s w [ exp(u) - 1 - u ],  u = (d - d_s) / w,   for d > d_s;  0 otherwise
//     a steep exponential that is C1 at the onset (value and slope zero) and whose slope reaches
//     k_s (e - 1) one width w beyond the onset. For u > 30 it continues linearly (C1) so that it
//     stays finite. Parameters: onset d_s (rad or m), stiffness k_s (N m/rad or N/m), width w.
//
//   * viscous damping c xdot (c in N m s/rad or N s/m, >= 0), linear.
//
// WHY THE HISTORY IS UPDATED OUTSIDE THE RIGHT-HAND SIDE. The integrators evaluate the ODE
// right-hand side at trial states: inside stages, Newton iterations, difference-quotient Jacobians
// and steps that are then rejected (see hbm/sim/integrator.hpp). If the RHS moved d_m, a rejected
// trial would leave its trace in the history, results would depend on the sequence of evaluations
// (breaking the bit-identical save/restore contract) and the Jacobian would be taken of a function
// that changes under it. So resistance() is a pure function of (x, xdot, history), and
// update_history() is called once per accepted step (or per communication step: after each
// Integrator::advance_to), with the accepted state. Within a step the loading branch is still
// exact (d > d_m is evaluated on the loading curve); what lags by one step is only the recorded
// turning point, an error of at most one step's deflection increment. The alternative, d_m as a
// continuous internal variable integrated in the ODE state (dd_m/dt = max(0, ddot) while d >= d_m),
// has a discontinuous right-hand side in d_m itself and a reset at neutral that no smooth ODE can
// express without an extra relaxation time constant; it was not chosen.
#pragma once

#include <string>
#include <vector>

namespace hbm::forces {

/// A loading curve: monotone C1 piecewise-cubic Hermite interpolation (Fritsch-Carlson, PCHIP)
/// through (d_i, g_i), continued linearly beyond the last point with the end slope.
/// d: deflection magnitude (rad or m), g: load magnitude (N m or N).
class Curve {
 public:
  Curve() = default;
  /// Throws std::invalid_argument (message names `what`) unless: at least 2 points, same sizes,
  /// all finite, d[0] == 0 and g[0] == 0, d strictly increasing, g strictly increasing.
  Curve(std::vector<double> d, std::vector<double> g, const std::string& what = "curve");

  /// g(d) for d >= 0 (d < 0 is treated as 0).
  double value(double d) const;
  /// dg/dd at d >= 0.
  double slope(double d) const;
  /// The d at which g(d) = load (load >= 0); inverse of value() (bisection on the segment, to
  /// machine precision), extrapolated linearly beyond the table.
  double inverse(double load) const;
  /// Integral of g from 0 to d: the loading energy (J: N m x rad, or N x m); exact for the cubics.
  double energy(double d) const;

  const std::vector<double>& deflection() const { return d_; }  // rad or m, table abscissae
  const std::vector<double>& load() const { return g_; }        // N m or N, table ordinates
  bool empty() const { return d_.empty(); }

 private:
  std::vector<double> d_;  // rad or m, knots (d_[0] = 0)
  std::vector<double> g_;  // N m or N, values at the knots (g_[0] = 0)
  std::vector<double> m_;  // N m/rad or N/m, PCHIP slopes at the knots
  // Segment k's cubic in t = (d - d_k) / h_k, h_k = d_{k+1} - d_k, as value() evaluates it:
  // g = c0 + t (c1 + t (c2 + t c3)) with c0 = g_k, c1 = h_k m_k,
  // c2 = 3 (g_{k+1} - g_k) - h_k (2 m_k + m_{k+1}), c3 = 2 (g_k - g_{k+1}) + h_k (m_k + m_{k+1})
  // (the Hermite form collected in powers of t).
  struct Segment {
    double d0, inv_h, c0, c1, c2, c3;  // rad or m, 1/(rad or m), N m or N (all four)
  };
  std::vector<Segment> seg_;
};

/// The range-of-motion stop of one side (see the header comment for the formula).
struct Stop {
  double onset = 0.0;      // rad or m, deflection magnitude where the stop begins (>= 0)
  double stiffness = 0.0;  // N m/rad or N/m, k_s (>= 0; 0 = no stop)
  double width = 1.0;      // rad or m, e-folding width w (> 0)

  /// S(d) >= 0 for a deflection magnitude d (load magnitude, N m or N).
  double value(double d) const;
  /// dS/dd.
  double slope(double d) const;
};

/// One side (positive or negative deflections) of a characteristic law.
struct Side {
  Curve loading;                 // g(d): loading curve, magnitude vs magnitude
  double energy_fraction = 0.0;  // eta, dimensionless, [0, 1): energy dissipated on unloading
  Stop stop;                     // range-of-motion stop beyond the anatomical limit
};

/// The history of one joint coordinate (one per DoF, apart from the constant law).
struct HysteresisState {
  double max_pos = 0.0;  // rad or m, largest positive deflection since last at/below neutral
  double max_neg = 0.0;  // rad or m, largest |negative deflection| since last at/above neutral
  bool operator==(const HysteresisState&) const = default;
};

/// The 1-D law (see the header comment). Constant once built.
class Characteristic {
 public:
  Characteristic() = default;
  /// Throws std::invalid_argument naming `what` and the field if: a side has no curve,
  /// energy_fraction outside [0, 1), stop onset < 0, stop stiffness < 0, stop width <= 0,
  /// damping < 0, or any number non-finite.
  Characteristic(Side positive, Side negative, double damping, const std::string& what = "law");

  /// A linear spring-damper with stiffness k (N m/rad or N/m) on both sides, no hysteresis, no
  /// stop; for tests and placeholders.
  static Characteristic linear(double stiffness, double damping);

  /// R(x, xdot; h) = E(x; h) + c xdot: the resistance (N m or N; the joint receives -R).
  /// A pure function of its arguments.
  double resistance(double x, double xdot, const HysteresisState& h) const;
  /// E(x; h): the rate-independent part (the loading curve and the stop, with hysteresis).
  double elastic(double x, const HysteresisState& h) const;
  /// The loading-curve resistance without history: sign(x) (g(|x|) + S(|x|)).
  double loading(double x) const;
  /// d loading / dx at x: the tangent stiffness of the loading curve plus stop (N m/rad or N/m).
  double loading_stiffness(double x) const;
  /// The deflection at which loading(x) = load (signed; inverse of loading() ignoring the stop).
  double loading_inverse(double load) const;

  /// Record the accepted deflection x in the history (see the header comment). Call once per
  /// accepted integrator step, never inside the right-hand side.
  void update_history(double x, HysteresisState& h) const;

  const Side& positive() const { return pos_; }
  const Side& negative() const { return neg_; }
  double damping() const { return c_; }  // N m s/rad or N s/m

 private:
  Side pos_, neg_;
  double c_ = 0.0;  // N m s/rad or N s/m
};

/// Critical-damping helper: c = 2 zeta sqrt(k I) (N m s/rad with k in N m/rad and I in kg m^2, or
/// N s/m with k in N/m and I a mass in kg).
double damping_from_ratio(double zeta, double stiffness, double inertia);

}  // namespace hbm::forces
