#include "hbm/injury/running.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>

#include "hbm/injury/criteria.hpp"

namespace hbm::injury {

namespace {

constexpr double kHic15Window = 0.015;  // s (criteria.hpp hic15)
constexpr double kHic36Window = 0.036;  // s (criteria.hpp hic36)
constexpr double kWindowTol = 1e-9;     // relative, as hic() counts a window of exactly `window`
constexpr double k3msDuration = 0.003;  // s (criteria.hpp head_a3ms_g)
constexpr double kNicWindow = 0.150;    // s (criteria.hpp nic)

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

// Total time (s) in which the segments, linearly interpolated, are >= level (the same sum as
// criteria.cpp's time_at_or_above, per segment with its own duration).
double time_at_or_above(const std::vector<ExceedanceSegment>& segs, double level) {
  double total = 0.0;
  for (const ExceedanceSegment& s : segs) {
    if (s.a >= level && s.b >= level) {
      total += s.dt;
    } else if (s.a >= level || s.b >= level) {
      const double hi = std::max(s.a, s.b), lo = std::min(s.a, s.b);
      total += s.dt * (hi - level) / (hi - lo);
    }
  }
  return total;
}

// One forward step of the J211 2-pole filter (filter.hpp) from its state.
double filter_step(CausalFilterState& f, const CfcCoefficients& k, double x) {
  const double y = k.a0 * x + k.a1 * f.x1 + k.a2 * f.x2 + k.b1 * f.y1 + k.b2 * f.y2;
  f.x2 = f.x1;
  f.x1 = x;
  f.y2 = f.y1;
  f.y1 = y;
  return y;
}

// The steady state of a constant x (DC gain 1): the filter's start, and its state while a class
// is not applied.
void hold(CausalFilterState& f, double x) {
  f = {x, x, x, x};
}

constexpr char kMagic[8] = {'H', 'B', 'M', 'R', 'U', 'N', 'C', 'R'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint64_t kMaxCount = 1u << 26;  // a sanity bound on the vectors' lengths

std::uint64_t fnv1a64(std::span<const std::uint8_t> b) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::uint8_t x : b) {
    h ^= x;
    h *= 1099511628211ull;
  }
  return h;
}

struct Writer {
  std::vector<std::uint8_t> b;
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f64(double v) {
    std::uint64_t u = 0;
    std::memcpy(&u, &v, 8);
    u64(u);
  }
  void vec(const std::vector<double>& v) {
    u64(v.size());
    for (double x : v) f64(x);
  }
};

struct Reader {
  std::span<const std::uint8_t> b;
  size_t pos = 0;
  [[noreturn]] static void bad(const std::string& why) {
    throw std::invalid_argument("RunningCriteriaState: malformed payload: " + why);
  }
  std::uint64_t u64() {
    if (b.size() - pos < 8) bad("truncated at byte " + std::to_string(pos));
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[pos++]) << (8 * i);
    return v;
  }
  double f64() {
    const std::uint64_t u = u64();
    double v = 0.0;
    std::memcpy(&v, &u, 8);
    return v;
  }
  std::uint64_t count() {
    const std::uint64_t n = u64();
    if (n > kMaxCount || n * 8 > b.size() - pos) bad("a count of " + std::to_string(n));
    return n;
  }
  std::vector<double> vec() {
    std::vector<double> v(static_cast<size_t>(count()));
    for (double& x : v) x = f64();
    return v;
  }
};

}  // namespace

Cfc running_channel_cfc(RunningChannel c) {
  switch (c) {
    case RunningChannel::kHeadAccX:
    case RunningChannel::kHeadAccY:
    case RunningChannel::kHeadAccZ:
      return kHeadAccelerationCfc;
    case RunningChannel::kNeckFz:
    case RunningChannel::kNeckMy:
      return kNeckLoadCfc;
    case RunningChannel::kChestDeflection:
      return kChestDeflectionCfc;
    case RunningChannel::kNicHeadAccX:
    case RunningChannel::kNicT1AccX:
      return kNicCfc;
  }
  return Cfc::k60;
}

bool RunningCriteria::filtered(RunningChannel c) const {
  return s_.samples > 1 && s_.h_last < cfc_max_sample_period(running_channel_cfc(c));
}

void RunningCriteria::update(const RunningSample& in) {
  const std::array<double, kRunningChannelCount> raw = {
      in.head_acc[0], in.head_acc[1],      in.head_acc[2], in.neck_fz,
      in.neck_my,     in.chest_deflection, in.head_acc[0], in.t1_ax};
  static constexpr const char* kNames[kRunningChannelCount] = {
      "head_acc[0]", "head_acc[1]",      "head_acc[2]", "neck_fz",
      "neck_my",     "chest_deflection", "head_acc[0]", "t1_ax"};
  if (!std::isfinite(in.time))
    throw std::invalid_argument("RunningCriteria::update: time = " + num(in.time));
  for (int k = 0; k < kRunningChannelCount; ++k)
    if (!std::isfinite(raw[static_cast<size_t>(k)]))
      throw std::invalid_argument(std::string("RunningCriteria::update: ") + kNames[k] + " = " +
                                  num(raw[static_cast<size_t>(k)]) + " at t = " + num(in.time));
  if (s_.samples > 0 && !(in.time > s_.t_last))
    throw std::invalid_argument("RunningCriteria::update: time " + num(in.time) +
                                " s is not after the previous sample's " + num(s_.t_last) + " s");

  RunningCriteriaState& s = s_;
  const bool first = s.samples == 0;
  const double h = first ? 0.0 : in.time - s.t_last;
  std::array<double, kRunningChannelCount> y{};
  for (int k = 0; k < kRunningChannelCount; ++k) {
    const auto i = static_cast<size_t>(k);
    const Cfc c = running_channel_cfc(static_cast<RunningChannel>(k));
    if (!first && h < cfc_max_sample_period(c)) {
      y[i] = filter_step(s.filter[i], cfc_coefficients(c, h), raw[i]);
    } else {
      hold(s.filter[i], raw[i]);  // the first sample, or a class too high for the step
      y[i] = raw[i];
    }
  }
  if (first) s.t0 = in.time;
  s.h_last = h;
  s.t_last = in.time;
  ++s.samples;

  // HIC: every window ending at this sample (criteria.hpp hic, trapezoid rule).
  const double t = in.time;
  const double a_g = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]) / kStandardGravity;
  const double cum = first ? 0.0 : s.hic_cum.back() + 0.5 * (s.last_head_g + a_g) * h;
  for (size_t i = 0; i < s.hic_t.size(); ++i) {
    const double d = t - s.hic_t[i];
    if (d > kHic36Window * (1.0 + kWindowTol)) continue;
    const double mean = (cum - s.hic_cum[i]) / d;
    if (!(mean > 0.0)) continue;
    const double v = d * std::pow(mean, 2.5);
    s.hic36 = std::max(s.hic36, v);
    if (d <= kHic15Window * (1.0 + kWindowTol)) s.hic15 = std::max(s.hic15, v);
  }
  s.hic_t.push_back(t);
  s.hic_a.push_back(a_g);
  s.hic_cum.push_back(cum);
  size_t drop = 0;  // samples too old to start any later window
  while (drop < s.hic_t.size() && t - s.hic_t[drop] > kHic36Window * (1.0 + kWindowTol)) ++drop;
  if (drop > 0) {
    const auto n = static_cast<std::ptrdiff_t>(drop);
    s.hic_t.erase(s.hic_t.begin(), s.hic_t.begin() + n);
    s.hic_a.erase(s.hic_a.begin(), s.hic_a.begin() + n);
    s.hic_cum.erase(s.hic_cum.begin(), s.hic_cum.begin() + n);
  }

  // Head 3 ms (criteria.hpp cumulative_exceedance_level on the record so far).
  if (!first) {
    s.segments.push_back({s.last_head_g, a_g, h});
    s.span_3ms += h;
    if (s.span_3ms >= k3msDuration) {
      // The level never decreases: search above the last one (or from the record's minimum the
      // first time), up to the largest end of a kept segment.
      double lo = s.segments.front().a, hi = lo;
      for (const ExceedanceSegment& g : s.segments) {
        lo = std::min({lo, g.a, g.b});
        hi = std::max({hi, g.a, g.b});
      }
      if (s.a3ms_level > 0.0) lo = std::max(lo, s.a3ms_level);
      if (time_at_or_above(s.segments, hi) >= k3msDuration) {
        lo = hi;
      } else {
        const double tol = 1e-12 * std::max(hi - lo, std::fabs(hi));
        for (int it = 0; it < 200 && hi - lo > tol; ++it) {
          const double mid = 0.5 * (lo + hi);
          if (time_at_or_above(s.segments, mid) >= k3msDuration)
            lo = mid;
          else
            hi = mid;
        }
      }
      s.a3ms_level = lo;
      std::erase_if(s.segments,
                    [&](const ExceedanceSegment& g) { return std::max(g.a, g.b) < s.a3ms_level; });
    }
  }
  s.last_head_g = a_g;

  // Nij (criteria.hpp nij, the 50th male intercepts).
  {
    const NijIntercepts c;
    const double fz = y[3], my = y[4];
    const double v =
        fz / (fz >= 0.0 ? c.tension : c.compression) + my / (my >= 0.0 ? c.flexion : c.extension);
    s.nij = first ? v : std::max(s.nij, v);
  }

  // Chest deflection and VC (criteria.hpp viscous_criterion, two samples behind).
  const double d = y[5];
  s.deflection_max = first ? d : std::max(s.deflection_max, d);
  for (size_t i = 0; i + 1 < s.defl.size(); ++i) {
    s.defl[i] = s.defl[i + 1];
    s.defl_t[i] = s.defl_t[i + 1];
  }
  s.defl[4] = d;
  s.defl_t[4] = t;
  if (s.samples >= 5) {
    const VcParameters p;
    const double dt = (s.defl_t[4] - s.defl_t[0]) / 4.0;
    const double v = (8.0 * (s.defl[3] - s.defl[1]) - (s.defl[4] - s.defl[0])) / (12.0 * dt);
    s.vc_max = std::max(s.vc_max, p.scale * v * s.defl[2] / p.depth);
  }

  // NIC (criteria.hpp nic).
  const double a_rel = y[7] - y[6];
  s.v_rel = first ? 0.0 : s.v_rel + 0.5 * (s.a_rel_last + a_rel) * h;
  s.a_rel_last = a_rel;
  if (t - s.t0 <= kNicWindow + 1e-9) {
    const double v = 0.2 * a_rel + s.v_rel * s.v_rel;
    s.nic_max = first ? v : std::max(s.nic_max, v);
  }
}

RunningValues RunningCriteria::values() const {
  return {s_.hic15, s_.hic36, s_.a3ms_level, s_.nij, s_.deflection_max, s_.vc_max, s_.nic_max};
}

std::vector<std::uint8_t> RunningCriteriaState::serialize() const {
  Writer w;
  w.u64(samples);
  for (double x : {t0, t_last, h_last}) w.f64(x);
  for (const CausalFilterState& f : filter)
    for (double x : {f.x1, f.x2, f.y1, f.y2}) w.f64(x);
  w.vec(hic_t);
  w.vec(hic_a);
  w.vec(hic_cum);
  for (double x : {hic15, hic36, last_head_g, span_3ms}) w.f64(x);
  w.u64(segments.size());
  for (const ExceedanceSegment& g : segments)
    for (double x : {g.a, g.b, g.dt}) w.f64(x);
  for (double x : {a3ms_level, nij, deflection_max}) w.f64(x);
  for (double x : defl) w.f64(x);
  for (double x : defl_t) w.f64(x);
  for (double x : {vc_max, a_rel_last, v_rel, nic_max}) w.f64(x);
  Writer out;
  out.b.assign(kMagic, kMagic + 8);
  for (int i = 0; i < 4; ++i) out.b.push_back(static_cast<std::uint8_t>(kVersion >> (8 * i)));
  out.u64(w.b.size());
  out.b.insert(out.b.end(), w.b.begin(), w.b.end());
  out.u64(fnv1a64(w.b));
  return out.b;
}

RunningCriteriaState RunningCriteriaState::deserialize(std::span<const std::uint8_t> bytes) {
  const std::string pre = "RunningCriteriaState::deserialize: ";
  constexpr size_t kHead = 8 + 4 + 8;
  if (bytes.size() < kHead + 8)
    throw std::invalid_argument(pre + "too short (" + std::to_string(bytes.size()) + " bytes)");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw std::invalid_argument(pre + "wrong magic (not a running-criteria state)");
  std::uint32_t version = 0;
  for (int i = 0; i < 4; ++i) version |= static_cast<std::uint32_t>(bytes[8 + i]) << (8 * i);
  if (version != kVersion)
    throw std::invalid_argument(pre + "unsupported version " + std::to_string(version));
  Reader head{bytes.subspan(12, 8)};
  const std::uint64_t n = head.u64();
  if (n != bytes.size() - kHead - 8)
    throw std::invalid_argument(pre + "size mismatch (" + std::to_string(n) + " payload bytes " +
                                "announced, " + std::to_string(bytes.size() - kHead - 8) +
                                " held)");
  const auto payload = bytes.subspan(kHead, static_cast<size_t>(n));
  Reader tail{bytes.subspan(kHead + static_cast<size_t>(n), 8)};
  if (tail.u64() != fnv1a64(payload)) throw std::invalid_argument(pre + "checksum mismatch");
  Reader r{payload};
  RunningCriteriaState s;
  s.samples = r.u64();
  for (double* x : {&s.t0, &s.t_last, &s.h_last}) *x = r.f64();
  for (CausalFilterState& f : s.filter)
    for (double* x : {&f.x1, &f.x2, &f.y1, &f.y2}) *x = r.f64();
  s.hic_t = r.vec();
  s.hic_a = r.vec();
  s.hic_cum = r.vec();
  if (s.hic_a.size() != s.hic_t.size() || s.hic_cum.size() != s.hic_t.size())
    Reader::bad("HIC history lengths differ");
  for (double* x : {&s.hic15, &s.hic36, &s.last_head_g, &s.span_3ms}) *x = r.f64();
  s.segments.resize(static_cast<size_t>(r.count()));
  for (ExceedanceSegment& g : s.segments)
    for (double* x : {&g.a, &g.b, &g.dt}) *x = r.f64();
  for (double* x : {&s.a3ms_level, &s.nij, &s.deflection_max}) *x = r.f64();
  for (double& x : s.defl) x = r.f64();
  for (double& x : s.defl_t) x = r.f64();
  for (double* x : {&s.vc_max, &s.a_rel_last, &s.v_rel, &s.nic_max}) *x = r.f64();
  if (r.pos != payload.size())
    Reader::bad(std::to_string(payload.size() - r.pos) + " trailing bytes");
  s.validate();
  return s;
}

void RunningCriteriaState::validate() const {
  const std::string pre = "RunningCriteriaState: ";
  const auto value = [&](double x, const char* what, double lo) {
    if (!(x >= lo && x <= kValueBound))
      throw std::invalid_argument(pre + what + " = " + num(x) + " is outside [" + num(lo) + ", " +
                                  num(kValueBound) + "]");
  };
  constexpr double kAny = -kValueBound;
  value(t0, "t0", kAny);
  value(t_last, "t_last", kAny);
  value(h_last, "h_last", 0.0);
  if (samples > 0 && t_last < t0) throw std::invalid_argument(pre + "t_last is before t0");
  for (const CausalFilterState& f : filter)
    for (double x : {f.x1, f.x2, f.y1, f.y2}) value(x, "a filter state", kAny);
  if (hic_a.size() != hic_t.size() || hic_cum.size() != hic_t.size())
    throw std::invalid_argument(pre + "the HIC history's lengths differ");
  if (hic_t.size() > samples || segments.size() > samples)
    throw std::invalid_argument(pre + "more history than samples");
  for (size_t i = 0; i < hic_t.size(); ++i) {
    value(hic_t[i], "a HIC history time", kAny);
    if (hic_t[i] > t_last || (i > 0 && hic_t[i] <= hic_t[i - 1]))
      throw std::invalid_argument(pre + "the HIC history's times are not increasing to t_last");
    value(hic_a[i], "a HIC history resultant", 0.0);
    value(hic_cum[i], "a HIC history integral", 0.0);
  }
  for (double x :
       {hic15, hic36, last_head_g, span_3ms, a3ms_level, deflection_max, vc_max, nic_max})
    value(x, "a running value (HIC, 3 ms, deflection, VC or NIC)", kAny);
  for (double x : {hic15, hic36, last_head_g, span_3ms, a3ms_level})
    value(x, "HIC, the head resultant, the 3 ms span or level", 0.0);
  for (const ExceedanceSegment& g : segments) {
    value(g.a, "a 3 ms segment's start", 0.0);
    value(g.b, "a 3 ms segment's end", 0.0);
    value(g.dt, "a 3 ms segment's duration", 0.0);
  }
  value(nij, "nij", kAny);
  for (double x : defl) value(x, "a deflection sample", kAny);
  for (double x : defl_t) value(x, "a deflection sample's time", kAny);
  value(a_rel_last, "a_rel_last", kAny);
  value(v_rel, "v_rel", kAny);
}

}  // namespace hbm::injury
