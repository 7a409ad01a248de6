#include "hbm/forces/characteristic.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hbm::forces {

namespace {

void require(bool ok, const std::string& what, const std::string& msg) {
  if (!ok) throw std::invalid_argument(what + ": " + msg);
}

constexpr double kStopLinearFrom = 30.0;  // u beyond which the stop exponential continues linearly

}  // namespace

// ---------------------------------------------------------------------------------------------
// Curve

Curve::Curve(std::vector<double> d, std::vector<double> g, const std::string& what)
    : d_(std::move(d)), g_(std::move(g)) {
  require(d_.size() == g_.size(), what, "deflection and load tables differ in length");
  require(d_.size() >= 2, what, "needs at least 2 points");
  for (size_t i = 0; i < d_.size(); ++i)
    require(std::isfinite(d_[i]) && std::isfinite(g_[i]), what,
            "non-finite value at point " + std::to_string(i));
  require(d_[0] == 0.0 && g_[0] == 0.0, what, "the first point must be (0, 0)");
  for (size_t i = 1; i < d_.size(); ++i) {
    require(d_[i] > d_[i - 1], what,
            "deflection not strictly increasing at point " + std::to_string(i));
    require(g_[i] > g_[i - 1], what, "load not strictly increasing at point " + std::to_string(i));
  }
  // Fritsch-Carlson slopes: weighted harmonic mean of the neighbouring secants inside (all secants
  // are positive, so no sign test is needed), the end interval's secant at both ends.
  const size_t n = d_.size();
  std::vector<double> h(n - 1), delta(n - 1);
  for (size_t k = 0; k + 1 < n; ++k) {
    h[k] = d_[k + 1] - d_[k];
    delta[k] = (g_[k + 1] - g_[k]) / h[k];
  }
  m_.assign(n, 0.0);
  m_[0] = delta[0];
  m_[n - 1] = delta[n - 2];
  for (size_t k = 1; k + 1 < n; ++k) {
    const double w1 = 2.0 * h[k] + h[k - 1];
    const double w2 = h[k] + 2.0 * h[k - 1];
    m_[k] = (w1 + w2) / (w1 / delta[k - 1] + w2 / delta[k]);
  }
  seg_.resize(n - 1);
  for (size_t k = 0; k + 1 < n; ++k) {
    const double dg = g_[k + 1] - g_[k];
    seg_[k] = {d_[k],
               1.0 / h[k],
               g_[k],
               h[k] * m_[k],
               3.0 * dg - h[k] * (2.0 * m_[k] + m_[k + 1]),
               -2.0 * dg + h[k] * (m_[k] + m_[k + 1])};
  }
}

namespace {

// The segment k with d_k <= d < d_{k+1} (k = n-2 for d beyond the last knot is handled apart).
size_t segment(const std::vector<double>& x, double d) {
  const auto it = std::upper_bound(x.begin(), x.end(), d);
  const size_t k = static_cast<size_t>(it - x.begin());
  return k == 0 ? 0 : std::min(k - 1, x.size() - 2);
}

}  // namespace

double Curve::value(double d) const {
  if (d <= 0.0) return 0.0;
  const size_t n = d_.size();
  if (d >= d_[n - 1]) return g_[n - 1] + m_[n - 1] * (d - d_[n - 1]);
  const Segment& s = seg_[segment(d_, d)];
  const double t = (d - s.d0) * s.inv_h;
  return s.c0 + t * (s.c1 + t * (s.c2 + t * s.c3));
}

double Curve::slope(double d) const {
  if (d <= 0.0) return m_[0];
  const size_t n = d_.size();
  if (d >= d_[n - 1]) return m_[n - 1];
  const size_t k = segment(d_, d);
  const double h = d_[k + 1] - d_[k];
  const double t = (d - d_[k]) / h;
  const double t2 = t * t;
  return (6 * t2 - 6 * t) / h * g_[k] + (3 * t2 - 4 * t + 1) * m_[k] +
         (-6 * t2 + 6 * t) / h * g_[k + 1] + (3 * t2 - 2 * t) * m_[k + 1];
}

double Curve::inverse(double load) const {
  if (load <= 0.0) return 0.0;
  const size_t n = g_.size();
  if (load >= g_[n - 1]) return d_[n - 1] + (load - g_[n - 1]) / m_[n - 1];
  const size_t k = segment(g_, load);
  double lo = d_[k], hi = d_[k + 1];
  for (int it = 0; it < 200 && hi - lo > 0.0; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (value(mid) < load ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double Curve::energy(double d) const {
  if (d <= 0.0) return 0.0;
  const size_t n = d_.size();
  auto piece = [&](size_t k, double t) {  // integral over [d_k, d_k + t h_k]
    const double h = d_[k + 1] - d_[k];
    const double t2 = t * t, t3 = t2 * t, t4 = t3 * t;
    return h * (g_[k] * (t4 / 2 - t3 + t) + h * m_[k] * (t4 / 4 - 2 * t3 / 3 + t2 / 2) +
                g_[k + 1] * (-t4 / 2 + t3) + h * m_[k + 1] * (t4 / 4 - t3 / 3));
  };
  double e = 0.0;
  for (size_t k = 0; k + 1 < n; ++k) {
    if (d >= d_[k + 1]) {
      e += piece(k, 1.0);
    } else {
      return e + piece(k, (d - d_[k]) / (d_[k + 1] - d_[k]));
    }
  }
  const double s = d - d_[n - 1];
  return e + g_[n - 1] * s + 0.5 * m_[n - 1] * s * s;
}

// ---------------------------------------------------------------------------------------------
// Stop

double Stop::value(double d) const {
  if (stiffness <= 0.0 || d <= onset) return 0.0;
  const double u = (d - onset) / width;
  if (u <= kStopLinearFrom) return stiffness * width * (std::expm1(u) - u);
  const double e = std::exp(kStopLinearFrom);
  return stiffness * width * (e * (1.0 + (u - kStopLinearFrom)) - 1.0 - u);
}

double Stop::slope(double d) const {
  if (stiffness <= 0.0 || d <= onset) return 0.0;
  const double u = (d - onset) / width;
  return stiffness * std::expm1(std::min(u, kStopLinearFrom));
}

// ---------------------------------------------------------------------------------------------
// Characteristic

Characteristic::Characteristic(Side positive, Side negative, double damping,
                               const std::string& what)
    : pos_(std::move(positive)), neg_(std::move(negative)), c_(damping) {
  for (const auto* s : {&pos_, &neg_}) {
    const std::string side = what + (s == &pos_ ? " (positive side)" : " (negative side)");
    require(!s->loading.empty(), side, "no loading curve");
    require(
        std::isfinite(s->energy_fraction) && s->energy_fraction >= 0.0 && s->energy_fraction < 1.0,
        side, "hysteresis energy fraction must be in [0, 1)");
    require(std::isfinite(s->stop.onset) && s->stop.onset >= 0.0, side, "stop onset must be >= 0");
    require(std::isfinite(s->stop.stiffness) && s->stop.stiffness >= 0.0, side,
            "stop stiffness must be >= 0");
    require(std::isfinite(s->stop.width) && s->stop.width > 0.0, side, "stop width must be > 0");
  }
  require(std::isfinite(c_) && c_ >= 0.0, what, "damping must be >= 0");
}

Characteristic Characteristic::linear(double stiffness, double damping) {
  Side s;
  s.loading = Curve({0.0, 1.0}, {0.0, stiffness}, "linear");
  return Characteristic(s, s, damping, "linear");
}

double Characteristic::elastic(double x, const HysteresisState& h) const {
  if (x == 0.0) return 0.0;
  const bool positive = x > 0.0;
  const Side& s = positive ? pos_ : neg_;
  const double d = std::abs(x);
  const double dm = positive ? h.max_pos : h.max_neg;
  const double eta = s.energy_fraction;
  // The loading curve and the stop together, L(d) = g(d) + S(d), unloaded along L compressed
  // towards the turning point (see the header).
  const double dc = (d >= dm || eta == 0.0) ? d : std::max(0.0, d - eta * dm) / (1.0 - eta);
  const double e = s.loading.value(dc) + s.stop.value(dc);
  return positive ? e : -e;
}

double Characteristic::resistance(double x, double xdot, const HysteresisState& h) const {
  return elastic(x, h) + c_ * xdot;
}

double Characteristic::loading(double x) const {
  if (x == 0.0) return 0.0;
  const Side& s = x > 0.0 ? pos_ : neg_;
  const double d = std::abs(x);
  const double e = s.loading.value(d) + s.stop.value(d);
  return x > 0.0 ? e : -e;
}

double Characteristic::loading_stiffness(double x) const {
  const Side& s = x >= 0.0 ? pos_ : neg_;
  const double d = std::abs(x);
  return s.loading.slope(d) + s.stop.slope(d);
}

double Characteristic::loading_inverse(double load) const {
  if (load >= 0.0) return pos_.loading.inverse(load);
  return -neg_.loading.inverse(-load);
}

void Characteristic::update_history(double x, HysteresisState& h) const {
  if (x > 0.0) {
    h.max_pos = std::max(h.max_pos, x);
    h.max_neg = 0.0;
  } else if (x < 0.0) {
    h.max_neg = std::max(h.max_neg, -x);
    h.max_pos = 0.0;
  } else {
    h.max_pos = 0.0;
    h.max_neg = 0.0;
  }
}

double damping_from_ratio(double zeta, double stiffness, double inertia) {
  if (!(zeta >= 0.0) || !(stiffness >= 0.0) || !(inertia >= 0.0))
    throw std::invalid_argument("damping_from_ratio: arguments must be >= 0");
  return 2.0 * zeta * std::sqrt(stiffness * inertia);
}

}  // namespace hbm::forces
