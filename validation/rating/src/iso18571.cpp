// ISO/TS 18571 objective rating: see hbm/rating/iso18571.hpp for every formula and decision.
#include "hbm/rating/iso18571.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

namespace hbm::rating {

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Throws unless the curve is non-empty, t and y have one length, everything is finite and t
// strictly increases. name: "sim" or "ref".
void check_curve(const Curve& c, const char* name) {
  const std::string n = name;
  if (c.t.empty()) throw std::invalid_argument(n + ".t: empty (the curve has no samples)");
  if (c.y.size() != c.t.size())
    throw std::invalid_argument(n + ".y: " + std::to_string(c.y.size()) + " values for " +
                                std::to_string(c.t.size()) + " times in " + n + ".t");
  for (std::size_t i = 0; i < c.t.size(); ++i) {
    if (!std::isfinite(c.t[i]))
      throw std::invalid_argument(n + ".t[" + std::to_string(i) + "] = " + num(c.t[i]) +
                                  " s is not finite");
    if (!std::isfinite(c.y[i]))
      throw std::invalid_argument(n + ".y[" + std::to_string(i) + "] = " + num(c.y[i]) +
                                  " is not finite");
    if (i > 0 && !(c.t[i] > c.t[i - 1]))
      throw std::invalid_argument(n + ".t[" + std::to_string(i) + "] = " + num(c.t[i]) +
                                  " s is not greater than " + n + ".t[" + std::to_string(i - 1) +
                                  "] = " + num(c.t[i - 1]) + " s (times must strictly increase)");
  }
}

void check_sampled(std::span<const double> y, const char* name) {
  for (std::size_t i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      throw std::invalid_argument(std::string(name) + ".y[" + std::to_string(i) +
                                  "] = " + num(y[i]) + " is not finite");
}

// Linear interpolation of c at the increasing times tq (all inside [c.t.front(), c.t.back()]).
std::vector<double> interpolate(const Curve& c, const std::vector<double>& tq) {
  std::vector<double> out(tq.size());
  std::size_t j = 0;  // c.t[j] <= tq[k] < c.t[j + 1], or j + 1 the last sample
  for (std::size_t k = 0; k < tq.size(); ++k) {
    const double x = tq[k];
    while (j + 2 < c.t.size() && c.t[j + 1] <= x) ++j;
    if (c.t.size() == 1 || x <= c.t[j]) {
      out[k] = c.y[j];
    } else if (x >= c.t[j + 1]) {
      out[k] = c.y[j + 1];
    } else {
      const double f = (x - c.t[j]) / (c.t[j + 1] - c.t[j]);
      out[k] = c.y[j] + f * (c.y[j + 1] - c.y[j]);
    }
  }
  return out;
}

// ||a - b||_1 / ||b||_1, with 0/0 = 0 and x/0 = +inf (see the header).
double relative_l1(std::span<const double> a, std::span<const double> b) {
  double num_sum = 0.0, den = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    num_sum += std::fabs(a[i] - b[i]);
    den += std::fabs(b[i]);
  }
  if (den == 0.0) return num_sum == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  return num_sum / den;
}

double clamp01(double x) {
  return std::clamp(x, 0.0, 1.0);
}

// Pearson correlation of a and b (same length); false when either is constant.
bool pearson(std::span<const double> a, std::span<const double> b, double& r) {
  const double m = static_cast<double>(a.size());
  double ma = 0.0, mb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= m;
  mb /= m;
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  if (!(saa > 0.0) || !(sbb > 0.0)) return false;
  r = sab / std::sqrt(saa * sbb);
  return true;
}

}  // namespace

Resampled resample_common(const Curve& sim, const Curve& ref) {
  check_curve(sim, "sim");
  check_curve(ref, "ref");
  const double ts = std::max(sim.t.front(), ref.t.front());  // s
  const double te = std::min(sim.t.back(), ref.t.back());    // s
  if (!(te > ts))
    throw std::invalid_argument("sim.t, ref.t: no common interval (sim.t spans " +
                                num(sim.t.front()) + " to " + num(sim.t.back()) +
                                " s, ref.t spans " + num(ref.t.front()) + " to " +
                                num(ref.t.back()) + " s)");
  const double steps = (te - ts) / kSamplePeriod;
  const std::size_t n = static_cast<std::size_t>(std::floor(steps * (1.0 + 1e-9))) + 1;
  if (n < 3)
    throw std::invalid_argument("sim.t, ref.t: the common interval " + num(ts) + " to " + num(te) +
                                " s gives " + std::to_string(n) + " samples at " +
                                num(kSampleRateHz) + " Hz, the rating needs at least 3");
  Resampled r;
  r.t.resize(n);
  for (std::size_t k = 0; k < n; ++k)
    r.t[k] = std::min(ts + static_cast<double>(k) * kSamplePeriod, te);
  r.sim = interpolate(sim, r.t);
  r.ref = interpolate(ref, r.t);
  return r;
}

double corridor_score(std::span<const double> c, std::span<const double> t) {
  if (c.size() != t.size() || c.empty())
    throw std::invalid_argument("corridor_score: curves of " + std::to_string(c.size()) + " and " +
                                std::to_string(t.size()) + " samples");
  double tnorm = 0.0;  // the curves' unit
  for (double v : t) tnorm = std::max(tnorm, std::fabs(v));
  const double di = kInnerCorridor * tnorm, dout = kOuterCorridor * tnorm;  // the curves' unit
  double sum = 0.0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double d = std::fabs(c[i] - t[i]);
    if (tnorm == 0.0) {
      sum += d == 0.0 ? 1.0 : 0.0;
    } else if (d < di) {
      sum += 1.0;
    } else if (d <= dout) {
      const double q = (dout - d) / (dout - di);
      sum += q * q;
    }
  }
  return sum / static_cast<double>(c.size());
}

Shift best_shift(std::span<const double> c, std::span<const double> t) {
  if (c.size() != t.size() || c.empty())
    throw std::invalid_argument("best_shift: curves of " + std::to_string(c.size()) + " and " +
                                std::to_string(t.size()) + " samples");
  const double n_grid = static_cast<double>(c.size());
  const double limit = kMaxShiftFraction * n_grid;  // samples, 0.2 N (not rounded)
  const int max_shift = static_cast<int>(std::floor(limit));
  Shift best;
  bool found = false;
  for (int k = 0; k <= 2 * max_shift; ++k) {
    const int n = (k % 2 == 1) ? (k + 1) / 2 : -(k / 2);  // 0, 1, -1, 2, -2, ...
    const Shifted s = apply_shift(c, t, n);
    double r = 0.0;
    if (!pearson(s.c, s.t, r)) continue;
    if (!found || r > best.correlation) {
      found = true;
      best.samples = n;
      best.correlation = r;
    }
  }
  best.score = max_shift == 0 ? 1.0 : clamp01((limit - std::abs(best.samples)) / limit);
  return best;
}

Shifted apply_shift(std::span<const double> c, std::span<const double> t, int n) {
  const std::size_t len = c.size();
  const std::size_t a = static_cast<std::size_t>(std::abs(n));
  if (t.size() != len || a >= len)
    throw std::invalid_argument("apply_shift: shift " + std::to_string(n) + " for curves of " +
                                std::to_string(c.size()) + " and " + std::to_string(t.size()) +
                                " samples");
  const std::size_t m = len - a;
  const std::size_t c0 = n >= 0 ? a : 0, t0 = n >= 0 ? 0 : a;
  Shifted s;
  s.c.assign(c.begin() + static_cast<std::ptrdiff_t>(c0),
             c.begin() + static_cast<std::ptrdiff_t>(c0 + m));
  s.t.assign(t.begin() + static_cast<std::ptrdiff_t>(t0),
             t.begin() + static_cast<std::ptrdiff_t>(t0 + m));
  return s;
}

Warped dtw(std::span<const double> c, std::span<const double> t, std::size_t window) {
  const std::size_t m = c.size();
  if (t.size() != m || m == 0)
    throw std::invalid_argument("dtw: curves of " + std::to_string(c.size()) + " and " +
                                std::to_string(t.size()) + " samples (one length needed)");
  const std::size_t w = std::min(window, m - 1);
  const std::size_t band = 2 * w + 1;  // cells per row: j = i - w .. i + w
  const double inf = std::numeric_limits<double>::infinity();
  // Accumulated cost of the previous and current rows (band-indexed: j = i - w + b), and the step
  // taken into every cell: 0 diagonal, 1 from (i-1, j), 2 from (i, j-1), 3 the origin.
  std::vector<double> prev(band, inf), cur(band, inf);
  std::vector<std::uint8_t> step(m * band, 3);
  const auto in_band = [&](std::size_t i, std::size_t j) { return j + w >= i && j <= i + w; };
  for (std::size_t i = 0; i < m; ++i) {
    std::fill(cur.begin(), cur.end(), inf);
    const std::size_t jlo = i > w ? i - w : 0, jhi = std::min(m - 1, i + w);
    for (std::size_t j = jlo; j <= jhi; ++j) {
      const std::size_t b = j + w - i;
      const double d = (c[i] - t[j]) * (c[i] - t[j]);
      if (i == 0 && j == 0) {
        cur[b] = d;
        step[i * band + b] = 3;
        continue;
      }
      // Predecessors: (i-1, j-1) is prev[b], (i-1, j) is prev[b + 1], (i, j-1) is cur[b - 1].
      double best = inf;
      std::uint8_t s = 0;
      if (i > 0 && j > 0 && in_band(i - 1, j - 1)) {
        best = prev[b];
        s = 0;
      }
      if (i > 0 && in_band(i - 1, j) && b + 1 < band && prev[b + 1] < best) {
        best = prev[b + 1];
        s = 1;
      }
      if (j > 0 && in_band(i, j - 1) && b > 0 && cur[b - 1] < best) {
        best = cur[b - 1];
        s = 2;
      }
      cur[b] = d + best;
      step[i * band + b] = s;
    }
    std::swap(prev, cur);
  }
  // Trace back from (m-1, m-1).
  Warped out;
  std::size_t i = m - 1, j = m - 1;
  while (true) {
    out.c.push_back(c[i]);
    out.t.push_back(t[j]);
    const std::uint8_t s = step[i * band + (j + w - i)];
    if (s == 3) break;
    if (s == 0) {
      --i;
      --j;
    } else if (s == 1) {
      --i;
    } else {
      --j;
    }
  }
  std::reverse(out.c.begin(), out.c.end());
  std::reverse(out.t.begin(), out.t.end());
  return out;
}

double magnitude_score(std::span<const double> c, std::span<const double> t, std::size_t n_grid) {
  const auto window = static_cast<std::size_t>(
      std::floor(kDtwWindowFraction * static_cast<double>(n_grid)));  // samples
  const Warped wp = dtw(c, t, window);
  const double e = relative_l1(wp.c, wp.t);  // -
  return clamp01((kMagnitudeErrorLimit - e) / kMagnitudeErrorLimit);
}

std::vector<double> smoothed_derivative(std::span<const double> y, double dt) {
  const std::size_t m = y.size();
  if (m < 2)
    throw std::invalid_argument("smoothed_derivative: " + std::to_string(m) +
                                " samples, at least 2 needed");
  if (!(dt > 0.0)) throw std::invalid_argument("smoothed_derivative: dt = " + num(dt) + " s");
  std::vector<double> d(m);  // the curve's unit per s
  d[0] = (y[1] - y[0]) / dt;
  d[m - 1] = (y[m - 1] - y[m - 2]) / dt;
  for (std::size_t i = 1; i + 1 < m; ++i) d[i] = (y[i + 1] - y[i - 1]) / (2.0 * dt);
  // Centred moving average, half-width min(4, i, m-1-i); prefix sums for O(m).
  std::vector<double> prefix(m + 1, 0.0);
  for (std::size_t i = 0; i < m; ++i) prefix[i + 1] = prefix[i] + d[i];
  std::vector<double> out(m);
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t h = std::min<std::size_t>({4, i, m - 1 - i});
    out[i] = (prefix[i + h + 1] - prefix[i - h]) / static_cast<double>(2 * h + 1);
  }
  return out;
}

double slope_score(std::span<const double> c, std::span<const double> t) {
  if (c.size() != t.size())
    throw std::invalid_argument("slope_score: curves of " + std::to_string(c.size()) + " and " +
                                std::to_string(t.size()) + " samples");
  const std::vector<double> dc = smoothed_derivative(c, kSamplePeriod);
  const std::vector<double> dt = smoothed_derivative(t, kSamplePeriod);
  const double e = relative_l1(dc, dt);  // -
  return clamp01((kSlopeErrorLimit - e) / kSlopeErrorLimit);
}

std::string grade(double overall) {
  if (overall > 0.94) return "excellent";
  if (overall >= 0.80) return "good";
  if (overall >= 0.58) return "fair";
  return "poor";
}

Rating rate_sampled(std::span<const double> sim, std::span<const double> ref) {
  if (sim.size() != ref.size())
    throw std::invalid_argument("sim.y: " + std::to_string(sim.size()) + " samples, ref.y: " +
                                std::to_string(ref.size()) + " (one time vector needed)");
  if (sim.size() < 3)
    throw std::invalid_argument("sim.y: " + std::to_string(sim.size()) +
                                " samples, the rating needs at least 3");
  check_sampled(sim, "sim");
  check_sampled(ref, "ref");
  const auto [lo, hi] = std::minmax_element(ref.begin(), ref.end());
  if (*lo == *hi)
    throw std::invalid_argument("ref.y: constant (" + num(*lo) +
                                ") over the common interval: the corridor, phase, magnitude and "
                                "slope normalisations are undefined for a constant reference");
  Rating r;
  r.samples = static_cast<int>(sim.size());
  r.corridor = corridor_score(sim, ref);
  const Shift s = best_shift(sim, ref);
  r.shift_samples = s.samples;
  r.phase = s.score;
  const Shifted sh = apply_shift(sim, ref, s.samples);
  r.magnitude = magnitude_score(sh.c, sh.t, sim.size());
  r.slope = slope_score(sh.c, sh.t);
  r.overall = kCorridorWeight * r.corridor + kPhaseWeight * r.phase +
              kMagnitudeWeight * r.magnitude + kSlopeWeight * r.slope;
  r.grade = grade(r.overall);
  return r;
}

Rating rate(const Curve& sim, const Curve& ref) {
  const Resampled g = resample_common(sim, ref);
  return rate_sampled(g.sim, g.ref);
}

}  // namespace hbm::rating
