// The ISO/TS 18571 rating (hbm/rating/iso18571.hpp) on half-sine pulses and rectangular pulses
// whose scores follow by hand from the formulas of /work/shared/docs/RATING-AND-INJURY.md:
// identical, scaled, time-shifted, offset and noisy copies, the components on small hand cases,
// the resampling, the grades and the refused inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "hbm/rating/iso18571.hpp"

namespace hbm::rating {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = kSamplePeriod;  // s
constexpr int kN = 1001;               // samples: 0 to 0.1 s at 10 kHz
constexpr double kAmp = 3.0;           // the curves' unit (e.g. kN)

// A half-sine pulse of amplitude kAmp from t_on for tp (s), zero elsewhere, at time t (s).
double half_sine(double t, double t_on = 0.03, double tp = 0.04) {
  if (t <= t_on || t >= t_on + tp) return 0.0;
  return kAmp * std::sin(kPi * (t - t_on) / tp);
}

// The grid times i dt, i = 0 .. kN-1 (s): what resample_common() makes of a curve on them.
std::vector<double> grid() {
  std::vector<double> t(kN);
  for (int i = 0; i < kN; ++i) t[i] = static_cast<double>(i) * kDt;
  return t;
}

// The reference: half_sine on the grid. delay: samples by which the copy lags.
Curve pulse(int delay = 0, double scale = 1.0, double offset = 0.0) {
  Curve c{grid(), {}};
  for (int i = 0; i < kN; ++i) c.y.push_back(scale * half_sine((i - delay) * kDt) + offset);
  return c;
}

// Corridor score of one sample with |C - T| = d against max|T| = tnorm, written out again from the
// doc (the library's corridor_score is checked against it).
double corridor_sample(double d, double tnorm) {
  const double di = 0.05 * tnorm, dout = 0.5 * tnorm;
  if (d < di) return 1.0;
  if (d > dout) return 0.0;
  return std::pow((dout - d) / (dout - di), 2);
}

// The message of the std::invalid_argument f throws ("" if it throws none).
template <class F>
std::string invalid_argument_message(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Rating, IdenticalCurvesRateOne) {
  const Rating r = rate(pulse(), pulse());
  EXPECT_EQ(r.samples, kN);
  EXPECT_EQ(r.shift_samples, 0);
  EXPECT_DOUBLE_EQ(r.corridor, 1.0);
  EXPECT_DOUBLE_EQ(r.phase, 1.0);
  EXPECT_DOUBLE_EQ(r.magnitude, 1.0);
  EXPECT_DOUBLE_EQ(r.slope, 1.0);
  EXPECT_DOUBLE_EQ(r.overall, 1.0);
  EXPECT_EQ(r.grade, "excellent");
}

// C = 1.2 T: the correlation is scale-free (no shift, EP = 1); the derivatives scale too, so
// e = 0.2 and ES = (2 - 0.2)/2 = 0.9 exactly; |C - T| = 0.2 |T| gives the corridor sample by
// sample. The diagonal DTW path would give e = 0.2, EM = 0.6; the warping moves it up for a
// smooth pulse (a flank sample 1.2 T(t) of C finds the equal value of T higher up the pulse, within
// the 100-sample window; only the top, where 1.2 T exceeds max T, keeps an error).
TEST(Rating, ScaledCopyLosesMagnitudeAndCorridor) {
  const Curve ref = pulse(), sim = pulse(0, 1.2);
  const Rating r = rate(sim, ref);
  EXPECT_EQ(r.shift_samples, 0);
  EXPECT_DOUBLE_EQ(r.phase, 1.0);
  EXPECT_NEAR(r.slope, 0.9, 1e-12);
  double z = 0.0;
  for (int i = 0; i < kN; ++i) z += corridor_sample(0.2 * std::fabs(ref.y[i]), kAmp);
  z /= kN;
  EXPECT_NEAR(r.corridor, z, 1e-12);
  EXPECT_LT(r.corridor, 1.0);
  EXPECT_GT(r.magnitude, 0.6);  // measured 0.8966: the warping matches most of the flanks
  EXPECT_LT(r.magnitude, 0.95);
  EXPECT_NEAR(r.overall, 0.4 * r.corridor + 0.2 * (1.0 + r.magnitude + 0.9), 1e-12);
  std::printf("1.2 x half-sine: Z %.6f EP %.6f EM %.6f ES %.6f R %.6f %s\n", r.corridor, r.phase,
              r.magnitude, r.slope, r.overall, r.grade.c_str());
}

// A rectangular pulse scaled by 1.2: no warping can lower the DTW cost below the diagonal path's
// (a pulse sample of C costs 0.04 A^2 against a pulse sample of T, more against anything else),
// so Cw, Tw are the curves themselves up to repeated zero pairs: e = 0.2, EM = 0.6 exactly. The
// corridor by hand: 1 outside the pulse, ((0.5 - 0.2)/0.45)^2 = 4/9 on its Np samples.
TEST(Rating, ScaledRectangularPulseMagnitudeIsExact) {
  Curve ref{grid(), std::vector<double>(kN, 0.0)};
  int np = 0;
  for (int i = 300; i < 700; ++i, ++np) ref.y[i] = kAmp;
  Curve sim = ref;
  for (double& v : sim.y) v *= 1.2;
  const Rating r = rate(sim, ref);
  EXPECT_EQ(r.shift_samples, 0);
  EXPECT_DOUBLE_EQ(r.phase, 1.0);
  EXPECT_NEAR(r.magnitude, 0.6, 1e-12);
  EXPECT_NEAR(r.slope, 0.9, 1e-12);
  const double z = (kN - np + np * 4.0 / 9.0) / kN;
  EXPECT_NEAR(r.corridor, z, 1e-12);
  EXPECT_NEAR(r.overall, 0.4 * z + 0.2 * (1.0 + 0.6 + 0.9), 1e-12);
}

// C(t) = T(t - n dt): the correlation is 1 at the shift n exactly (the overlap of the shifted
// curves is the same pulse), EP = (0.2 N - |n|)/(0.2 N) with 0.2 N = 200.2; the shifted curves
// coincide, EM = ES = 1 up to rounding. The sign says who leads.
TEST(Rating, TimeShiftedCopyLosesPhase) {
  const double limit = 0.2 * kN;  // samples
  for (int n : {50, -30, 1}) {
    const Rating r = rate(pulse(n), pulse());
    EXPECT_EQ(r.shift_samples, n) << n;
    EXPECT_NEAR(r.phase, (limit - std::abs(n)) / limit, 1e-12) << n;
    EXPECT_NEAR(r.magnitude, 1.0, 1e-9) << n;
    EXPECT_NEAR(r.slope, 1.0, 1e-9) << n;
    // One sample moves the pulse by at most pi A dt / tp = 0.008 A, inside the inner corridor.
    if (std::abs(n) > 1) {
      EXPECT_LT(r.corridor, 1.0) << n;
    } else {
      EXPECT_DOUBLE_EQ(r.corridor, 1.0) << n;
    }
    std::printf("shift %d: Z %.6f EP %.6f EM %.6f ES %.6f R %.6f %s\n", n, r.corridor, r.phase,
                r.magnitude, r.slope, r.overall, r.grade.c_str());
  }
}

// A delay of 250 samples, beyond the limit floor(0.2 N) = 200: the shift stops at the limit
// (the correlation grows towards the true delay) and EP = (200.2 - 200)/200.2.
TEST(Rating, ShiftBeyondTheLimitStopsThere) {
  const Rating r = rate(pulse(250), pulse());
  EXPECT_EQ(r.shift_samples, 200);
  EXPECT_NEAR(r.phase, 0.2 / 200.2, 1e-12);
}

// C = T + c: |C - T| = c on every sample, so Z is one corridor sample: c < 0.05 A gives 1,
// c = 0.2 A gives ((0.5 - 0.2)/(0.5 - 0.05))^2 = 4/9, c > 0.5 A gives 0. The correlation and the
// derivatives ignore the offset: EP = 1, ES = 1.
TEST(Rating, ConstantOffsetCorridorByHand) {
  struct Case {
    double offset;    // the curves' unit
    double corridor;  // -
  };
  for (const Case& k : {Case{0.03 * kAmp, 1.0}, Case{0.2 * kAmp, 4.0 / 9.0},
                        Case{0.35 * kAmp, std::pow(0.15 / 0.45, 2)}, Case{0.6 * kAmp, 0.0},
                        Case{-0.2 * kAmp, 4.0 / 9.0}}) {
    const Rating r = rate(pulse(0, 1.0, k.offset), pulse());
    EXPECT_NEAR(r.corridor, k.corridor, 1e-12) << k.offset;
    EXPECT_EQ(r.shift_samples, 0) << k.offset;
    EXPECT_DOUBLE_EQ(r.phase, 1.0) << k.offset;
    EXPECT_NEAR(r.slope, 1.0, 1e-9) << k.offset;
    std::printf("offset %.2f A: Z %.6f EP %.6f EM %.6f ES %.6f R %.6f %s\n", k.offset / kAmp,
                r.corridor, r.phase, r.magnitude, r.slope, r.overall, r.grade.c_str());
  }
}

// Uniform noise of +-2 % of the amplitude: within the inner corridor everywhere (Z = 1), no
// shift, a magnitude error of about the noise's mean |.| relative to the pulse's; but the
// derivative of the noise (about 0.02 A / 2 dt = 300 A/s) dwarfs the pulse's (pi A / tp = 79 A/s)
// even after the 9-point average: the slope score drops most.
TEST(Rating, NoisyCopyLosesSlopeMost) {
  const Curve ref = pulse();
  Curve sim = ref;
  std::mt19937 gen(18571);
  std::uniform_real_distribution<double> noise(-0.02 * kAmp, 0.02 * kAmp);
  for (double& v : sim.y) v += noise(gen);
  const Rating r = rate(sim, ref);
  EXPECT_DOUBLE_EQ(r.corridor, 1.0);
  EXPECT_EQ(r.shift_samples, 0);
  EXPECT_GT(r.magnitude, 0.9);
  EXPECT_LT(r.slope, 0.8);
  EXPECT_LT(r.slope, r.magnitude);
  EXPECT_LT(r.slope, r.phase);
  EXPECT_LT(r.slope, r.corridor);
  std::printf("noisy copy: Z %.6f EP %.6f EM %.6f ES %.6f R %.6f %s\n", r.corridor, r.phase,
              r.magnitude, r.slope, r.overall, r.grade.c_str());
}

// ----------------------------------------------------------------------------------------------
// The components on small hand cases

TEST(Rating, SmoothedDerivativeEndsAndInside) {
  // A ramp: every difference, central or one-sided, and every average of them is the slope.
  std::vector<double> ramp;
  for (int i = 0; i < 12; ++i) ramp.push_back(2.0 + 0.5 * i);
  for (double d : smoothed_derivative(ramp, 0.1)) EXPECT_NEAR(d, 5.0, 1e-12);
  // y = i^2, dt = 1: differences 1 (forward at 0), 2i inside, 2(m-1) - 1 (backward at the end);
  // the average over 1, 3, 5, 7, 9 points towards each end.
  std::vector<double> sq;
  const int m = 12;
  for (int i = 0; i < m; ++i) sq.push_back(double(i) * i);
  const std::vector<double> d = smoothed_derivative(sq, 1.0);
  EXPECT_DOUBLE_EQ(d[0], 1.0);
  EXPECT_DOUBLE_EQ(d[1], (1.0 + 2.0 + 4.0) / 3.0);
  EXPECT_DOUBLE_EQ(d[2], (1.0 + 2.0 + 4.0 + 6.0 + 8.0) / 5.0);
  EXPECT_DOUBLE_EQ(d[3], (1.0 + 2.0 + 4.0 + 6.0 + 8.0 + 10.0 + 12.0) / 7.0);
  // 9 points: the forward difference 1 at i = 0 instead of 2 * 0 still enters at i = 4.
  EXPECT_DOUBLE_EQ(d[4], (1.0 + 2.0 + 4.0 + 6.0 + 8.0 + 10.0 + 12.0 + 14.0 + 16.0) / 9.0);
  EXPECT_DOUBLE_EQ(d[6], 12.0);
  EXPECT_DOUBLE_EQ(d[m - 1], 2.0 * (m - 1) - 1.0);
  EXPECT_DOUBLE_EQ(d[m - 2], (18.0 + 20.0 + 21.0) / 3.0);
}

TEST(Rating, DtwHandCase) {
  // c repeats its first sample, t its last: with a window of 1 the path (0,0) (1,0) (2,1) (3,2)
  // (3,3) costs 0 and the warped curves coincide; with window 0 only the diagonal remains.
  const std::vector<double> c{0, 0, 1, 2}, t{0, 1, 2, 2};
  const Warped w1 = dtw(c, t, 1);
  EXPECT_EQ(w1.c, (std::vector<double>{0, 0, 1, 2, 2}));
  EXPECT_EQ(w1.t, (std::vector<double>{0, 0, 1, 2, 2}));
  const Warped w0 = dtw(c, t, 0);
  EXPECT_EQ(w0.c, c);
  EXPECT_EQ(w0.t, t);
  // magnitude_score with a grid of 10 samples (window 1): e = 0, EM = 1; a grid of 9 (window 0):
  // e = (0 + 1 + 1 + 0)/(0 + 1 + 2 + 2) = 0.4, EM = (0.5 - 0.4)/0.5 = 0.2.
  EXPECT_DOUBLE_EQ(magnitude_score(c, t, 10), 1.0);
  EXPECT_NEAR(magnitude_score(c, t, 9), 0.2, 1e-12);
}

// The cheapest warping path of two curves, by enumerating every path of steps (1,1), (1,0), (0,1)
// from (0,0) to (m-1,m-1) inside the band |i - j| <= w.
double cheapest_path(const std::vector<double>& c, const std::vector<double>& t, int w, int i,
                     int j) {
  const int m = static_cast<int>(c.size());
  const double here = (c[i] - t[j]) * (c[i] - t[j]);
  if (i == m - 1 && j == m - 1) return here;
  double best = std::numeric_limits<double>::infinity();
  const int steps[3][2] = {{1, 1}, {1, 0}, {0, 1}};
  for (const auto& s : steps) {
    const int a = i + s[0], b = j + s[1];
    if (a < m && b < m && std::abs(a - b) <= w) best = std::min(best, cheapest_path(c, t, w, a, b));
  }
  return here + best;
}

TEST(Rating, DtwPathIsTheCheapest) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> c(6), t(6);
    for (int i = 0; i < 6; ++i) {
      c[i] = u(gen);
      t[i] = u(gen);
    }
    for (int w : {0, 1, 2, 5}) {
      const Warped p = dtw(c, t, static_cast<std::size_t>(w));
      double cost = 0.0;
      for (std::size_t k = 0; k < p.c.size(); ++k) cost += (p.c[k] - p.t[k]) * (p.c[k] - p.t[k]);
      EXPECT_NEAR(cost, cheapest_path(c, t, w, 0, 0), 1e-12) << trial << " " << w;
      EXPECT_EQ(p.c.front(), c.front());
      EXPECT_EQ(p.t.back(), t.back());
    }
  }
}

TEST(Rating, PhaseShiftTruncation) {
  // n = 2: C[2..] against T[..N-3]; n = -1: C[..N-2] against T[1..].
  const std::vector<double> c{1, 2, 3, 4, 5}, t{10, 20, 30, 40, 50};
  const Shifted p = apply_shift(c, t, 2);
  EXPECT_EQ(p.c, (std::vector<double>{3, 4, 5}));
  EXPECT_EQ(p.t, (std::vector<double>{10, 20, 30}));
  const Shifted q = apply_shift(c, t, -1);
  EXPECT_EQ(q.c, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(q.t, (std::vector<double>{20, 30, 40, 50}));
}

TEST(Rating, CorridorScoreAgainstTheFormula) {
  // T = (0, 1, -2), max|T| = 2: di = 0.1, do = 1; differences 0.05, 0.4, 1.5.
  const std::vector<double> t{0, 1, -2}, c{0.05, 1.4, -0.5};
  EXPECT_NEAR(corridor_score(c, t), (1.0 + std::pow(0.6 / 0.9, 2) + 0.0) / 3.0, 1e-12);
}

TEST(Rating, Grades) {
  EXPECT_EQ(grade(0.95), "excellent");
  EXPECT_EQ(grade(0.94), "good");
  EXPECT_EQ(grade(0.80), "good");
  EXPECT_EQ(grade(0.7999), "fair");
  EXPECT_EQ(grade(0.58), "fair");
  EXPECT_EQ(grade(0.5799), "poor");
  EXPECT_EQ(grade(0.0), "poor");
}

// ----------------------------------------------------------------------------------------------
// Resampling

TEST(Rating, ResamplesOntoTheCommonInterval) {
  // sim on 0 .. 0.1 s at 1 kHz, ref on 0.02 .. 0.15 s at irregular steps, both the line
  // y = 3 + 40 t: the common interval 0.02 .. 0.1 s at 10 kHz is 801 samples, the line exact.
  Curve sim, ref;
  for (int i = 0; i <= 100; ++i) sim.t.push_back(i * 1e-3);
  for (double t = 0.02; t < 0.15; t += 0.0013) ref.t.push_back(t);
  ref.t.push_back(0.15);
  for (double t : sim.t) sim.y.push_back(3.0 + 40.0 * t);
  for (double t : ref.t) ref.y.push_back(3.0 + 40.0 * t);
  const Resampled g = resample_common(sim, ref);
  ASSERT_EQ(g.t.size(), 801u);
  EXPECT_DOUBLE_EQ(g.t.front(), 0.02);
  EXPECT_NEAR(g.t.back(), 0.1, 1e-12);
  for (std::size_t k = 0; k < g.t.size(); ++k) {
    EXPECT_NEAR(g.sim[k], 3.0 + 40.0 * g.t[k], 1e-12);
    EXPECT_NEAR(g.ref[k], 3.0 + 40.0 * g.t[k], 1e-12);
  }
  // A half-sine at 1 kHz rated against itself: 1.
  Curve a;
  for (int i = 0; i <= 100; ++i) {
    a.t.push_back(i * 1e-3);
    a.y.push_back(half_sine(i * 1e-3));
  }
  const Rating r = rate(a, a);
  EXPECT_EQ(r.samples, 1001);
  EXPECT_DOUBLE_EQ(r.overall, 1.0);
}

// ----------------------------------------------------------------------------------------------
// Refused inputs: std::invalid_argument naming the field and the value

TEST(Rating, RefusesInvalidInput) {
  const Curve good = pulse();
  auto msg = [&](Curve sim, Curve ref) {
    return invalid_argument_message([&] { rate(sim, ref); });
  };
  EXPECT_NE(msg(Curve{}, good).find("sim.t: empty"), std::string::npos);
  Curve c = good;
  c.y.pop_back();
  EXPECT_NE(msg(good, c).find("ref.y: 1000 values for 1001 times"), std::string::npos);
  c = good;
  c.y[2] = std::nan("");
  EXPECT_NE(msg(good, c).find("ref.y[2] = nan"), std::string::npos);
  c = good;
  c.t[7] = std::numeric_limits<double>::infinity();
  EXPECT_NE(msg(c, good).find("sim.t[7] = inf s is not finite"), std::string::npos);
  c = good;
  c.t[4] = c.t[3];
  EXPECT_NE(msg(c, good).find("sim.t[4] = 0.0003 s is not greater than sim.t[3] = 0.0003 s"),
            std::string::npos);
  c = good;
  for (double& t : c.t) t += 0.2;
  EXPECT_NE(msg(c, good).find("no common interval (sim.t spans 0.2 to 0.3 s, ref.t spans 0 to 0.1"),
            std::string::npos);
  c = good;
  for (double& t : c.t) t += 0.09995;  // overlap 0.05 ms: 1 sample
  EXPECT_NE(msg(c, good).find("gives 1 samples"), std::string::npos);
  const Curve zero{good.t, std::vector<double>(kN, 0.0)};
  EXPECT_NE(msg(good, zero).find("ref.y: constant (0)"), std::string::npos);
  const Curve constant{good.t, std::vector<double>(kN, 2.5)};
  EXPECT_NE(msg(good, constant).find("ref.y: constant (2.5)"), std::string::npos);
  // A constant simulation is rated (badly), not refused.
  EXPECT_NO_THROW(rate(constant, good));
  EXPECT_NE(invalid_argument_message([] {
              rate_sampled(std::vector<double>{1, 2}, std::vector<double>{1, 2});
            }).find("at least 3"),
            std::string::npos);
}

}  // namespace
}  // namespace hbm::rating
