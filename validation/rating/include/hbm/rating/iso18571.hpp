// ISO/TS 18571 objective rating of a simulated curve C against a reference curve T (e.g. a test's
// mean response): corridor, phase, magnitude and slope scores, each in [0, 1], their weighted sum
// and a grade. The numbers follow /work/shared/docs/RATING-AND-INJURY.md ("ISO/TS 18571 objective
// rating"), repeated at each function below with what that text leaves open and how it is decided
// here. No FMI, no human model: two curves in, a rating out.
//
// UNITS: time in s (the 10 kHz grid assumes it); the ordinates y in any unit, the same for both
// curves (every score is a ratio, so the unit cancels). Scores and the overall rating are
// dimensionless, in [0, 1].
//
// THE PIPELINE (rate()):
//  1. Resampling. Both curves are interpolated linearly onto ONE time vector at 10 kHz over their
//     common interval [ts, te], ts = max(first times), te = min(last times): t_k = ts + k dt,
//     dt = 1e-4 s, k = 0 .. N-1, N = floor((te - ts)/dt) + 1 (a relative tolerance of 1e-9 steps
//     keeps an interval of whole steps from losing its last sample to rounding). The last sample
//     may fall short of te by less than dt; nothing is extrapolated. N >= 3 is required.
//  2. Corridor score Z on the resampled (unshifted) curves.
//  3. Phase score EP: the shift n maximising the Pearson correlation, |n| <= floor(0.2 N).
//  4. The phase-shifted curves: the overlapping parts after the shift (length M = N - |n|); see
//     best_shift() for the truncation. Magnitude EM and slope ES are computed on them.
//  5. R = 0.4 Z + 0.2 EP + 0.2 EM + 0.2 ES, and its grade.
//
// OPEN POINTS AND DECISIONS (the doc does not say; each is repeated where it applies):
//  - Which curves the slope score uses: the phase-shifted ones, like the magnitude (so a pure time
//    shift is charged to the phase score only). The corridor uses the unshifted curves.
//  - The DTW window: 10 % of N, the length of the common grid (the same N as the phase limit),
//    w = floor(0.1 N) samples; "symmetric steps" taken as the symmetric1 step pattern (the three
//    predecessors (i-1, j-1), (i-1, j), (i, j-1), each with weight 1).
//  - A constant reference over the common interval (in particular an all-zero one): rate() throws
//    std::invalid_argument. Every normalisation of the method is undefined for it (max|T| = 0 for
//    a zero curve, ||T'||_1 = 0, the Pearson correlation divides by the standard deviation of T);
//    rating against it would report numbers that mean nothing, and a zero reference is almost
//    always a wrong column.
//  - Degenerate ratios inside the component functions (which may see a segment of T that is
//    constant after truncation): e = ||a - b||_1 / ||b||_1 with ||b||_1 = 0 is taken as 0 when
//    a = b as well (score 1) and as +infinity otherwise (score 0).
//  - Grade boundaries: excellent R > 0.94, good 0.80 <= R <= 0.94, fair 0.58 <= R < 0.80, poor
//    R < 0.58 (the doc's "poor < 0.58" and "excellent > 0.94" fix two ends; the lower bound of
//    each middle band is taken as inclusive).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace hbm::rating {

/// The common grid's sample rate (Hz) and period (s).
inline constexpr double kSampleRateHz = 10000.0;
inline constexpr double kSamplePeriod = 1.0 / kSampleRateHz;

/// Weights of the overall rating (dimensionless; they sum to 1).
inline constexpr double kCorridorWeight = 0.4;
inline constexpr double kPhaseWeight = 0.2;
inline constexpr double kMagnitudeWeight = 0.2;
inline constexpr double kSlopeWeight = 0.2;

/// Method constants (dimensionless fractions).
inline constexpr double kInnerCorridor = 0.05;       // inner corridor half-width / max|T|
inline constexpr double kOuterCorridor = 0.50;       // outer corridor half-width / max|T|
inline constexpr double kMaxShiftFraction = 0.2;     // phase shift limit / N
inline constexpr double kDtwWindowFraction = 0.1;    // Sakoe-Chiba half-width / N
inline constexpr double kMagnitudeErrorLimit = 0.5;  // e at which EM reaches 0
inline constexpr double kSlopeErrorLimit = 2.0;      // e at which ES reaches 0

/// A sampled curve: strictly increasing finite times and finite values, as many of each.
struct Curve {
  std::vector<double> t;  // s
  std::vector<double> y;  // the curve's unit (the same for simulation and reference)
};

/// The rating of a simulation against a reference.
struct Rating {
  double corridor = 0.0;   // Z, - in [0, 1]
  double phase = 0.0;      // EP, - in [0, 1]
  double magnitude = 0.0;  // EM, - in [0, 1]
  double slope = 0.0;      // ES, - in [0, 1]
  double overall = 0.0;    // R = 0.4 Z + 0.2 EP + 0.2 EM + 0.2 ES, - in [0, 1]
  int shift_samples = 0;   // samples of 1/kSampleRateHz; > 0: the simulation lags the reference
  int samples = 0;         // N, samples of the common grid
  std::string grade;       // "excellent", "good", "fair" or "poor" (grade())
};

/// Rates sim (C) against ref (T): resampling onto the common 10 kHz grid, then rate_sampled().
/// std::invalid_argument, naming the field and the value, for: an empty curve, t and y of
/// different lengths, a non-finite time or value, times not strictly increasing, no common
/// interval (or one shorter than 3 samples of the grid), a reference constant over the common
/// interval.
Rating rate(const Curve& sim, const Curve& ref);

/// Rates curves already sampled on one uniform time vector (same length N >= 3, finite values;
/// the period only scales the derivatives, so it does not enter the scores). Throws
/// std::invalid_argument as rate() does ("sim" and "ref" name the curves).
Rating rate_sampled(std::span<const double> sim, std::span<const double> ref);

/// Both curves linearly interpolated onto the common grid (step 1). Checks the curves as rate()
/// does. Returns {t, sim values, ref values} on the grid.
struct Resampled {
  std::vector<double> t;    // s
  std::vector<double> sim;  // the curves' unit
  std::vector<double> ref;  // the curves' unit
};
Resampled resample_common(const Curve& sim, const Curve& ref);

/// Corridor score Z (-): Tnorm = max|T|, di = 0.05 Tnorm, do = 0.50 Tnorm; per sample, with
/// d = |C - T|: 1 where d < di, 0 where d > do, else ((do - d)/(do - di))^2 (at d = di this is
/// 1, so the pieces join); Z = their mean. Tnorm = 0: 1 where d = 0, 0 elsewhere.
double corridor_score(std::span<const double> c, std::span<const double> t);

/// The phase shift. For a shift n (samples) the curves are compared on their overlap:
///   n >= 0: C[n .. N-1] against T[0 .. N-1-n]  (the simulation lags: C(t + n dt) ~ T(t)),
///   n <  0: C[0 .. N-1+n] against T[-n .. N-1] (the simulation leads),
/// both of length M = N - |n| (the samples shifted past either end are dropped; nothing is padded).
/// n ranges over |n| <= floor(0.2 N) and maximises the Pearson correlation of the two parts;
/// ties go to the smaller |n|, then to n > 0 (the candidates are tried as 0, 1, -1, 2, -2, ...
/// and only a strictly larger correlation replaces the best). A shift for which either part is
/// constant has no correlation and is not a candidate; if none is, n = 0.
/// EP = (0.2 N - |n|)/(0.2 N) (-), 1 without shift, 0 at |n| = 0.2 N; EP = 1 when
/// floor(0.2 N) = 0 (no shift possible).
struct Shift {
  int samples = 0;           // n
  double correlation = 0.0;  // Pearson correlation at n, - in [-1, 1] (0 when no candidate)
  double score = 1.0;        // EP, -
};
Shift best_shift(std::span<const double> c, std::span<const double> t);

/// The overlapping parts of c and t for the shift n (see best_shift()), each of length N - |n|.
struct Shifted {
  std::vector<double> c, t;  // the curves' unit
};
Shifted apply_shift(std::span<const double> c, std::span<const double> t, int n);

/// Dynamic time warping of two curves of one length M with a Sakoe-Chiba band |i - j| <= window
/// (samples), local cost (c_i - t_j)^2, accumulated cost D(i, j) = cost(i, j) +
/// min(D(i-1, j-1), D(i-1, j), D(i, j-1)) (symmetric1), the path from (0, 0) to (M-1, M-1) traced
/// back from the end, ties preferring the diagonal, then (i-1, j), then (i, j-1). Returns the
/// warped curves cw_k = c[i_k], tw_k = t[j_k] along the path (same length, >= M).
/// Cost: time M (2 window + 1); memory one byte per band cell for the trace-back, about 0.2 N^2
/// bytes in rate() (1.8 MB for a 0.3 s curve at 10 kHz, 180 MB for 3 s).
struct Warped {
  std::vector<double> c, t;  // the curves' unit
};
Warped dtw(std::span<const double> c, std::span<const double> t, std::size_t window);

/// Magnitude score EM (-) of phase-shifted curves: warped by dtw() with the window
/// floor(0.1 n_grid) (n_grid: N of the common grid, see the decisions above), e = ||Cw - Tw||_1 /
/// ||Tw||_1, EM = (0.5 - e)/0.5, clamped to [0, 1].
double magnitude_score(std::span<const double> c, std::span<const double> t, std::size_t n_grid);

/// The smoothed derivative (the curve's unit per s, for a period dt in s): central differences
/// (y[i+1] - y[i-1])/(2 dt) inside, one-sided differences at the two ends (the doc says "central
/// difference" only; the ends need one of their own), then a centred moving average over
/// min(9, 2i+1, 2(M-1-i)+1) points (9 inside, 1, 3, 5, 7 points towards each end). M >= 2.
std::vector<double> smoothed_derivative(std::span<const double> y, double dt);

/// Slope score ES (-) of phase-shifted curves: C', T' by smoothed_derivative(), e = ||C' - T'||_1 /
/// ||T'||_1, ES = (2 - e)/2, clamped to [0, 1].
double slope_score(std::span<const double> c, std::span<const double> t);

/// The grade of an overall rating R (-): "excellent" R > 0.94, "good" R >= 0.80, "fair"
/// R >= 0.58, else "poor".
std::string grade(double overall);

}  // namespace hbm::rating
