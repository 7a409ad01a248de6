// Belts: chains of straight segments with a strain-based tension, hysteresis, damping and slip at
// routing points (see hbm/contact/belt.hpp for the law).
#include "hbm/contact/belt.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "hbm/multibody/algorithms.hpp"

namespace hbm::contact {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxSlipSweeps = 50;            // Gauss-Seidel sweeps over the slip points, at most
constexpr int kMaxBisection = 200;            // root-finding steps per transfer, at most
constexpr double kSweepTolerance = 1e-12;     // stop sweeping when |transfer| < this x total (1)
constexpr double kTransferTolerance = 1e-13;  // a transfer's bracket, x the two sides' material

// The shortest text that reads back to x (e.g. "-5", "0.1").
std::string num(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

[[noreturn]] void fail(const std::string& msg) {
  throw std::invalid_argument(msg);
}

// E(e; e_m): the rate-independent tension (N) of the material at strain e (1) with largest strain
// e_m (1) reached (see the header: the loading curve above e_m, the unloading curve below).
double elastic(const BeltMaterial& m, double e, double em) {
  if (e <= 0.0) return 0.0;
  if (e >= em || m.unloading == 0.0) return m.loading.value(e);
  return m.loading.value(std::max(0.0, e - m.unloading * em) / (1.0 - m.unloading));
}

// T = max(0, E + c ramp de/dt) (N) for strain e (1), strain rate edot (1/s), history em (1).
double tension(const BeltMaterial& m, double e, double edot, double em) {
  if (e <= 0.0) return 0.0;
  const double ramp = std::min(1.0, e / m.damping_strain);
  return std::max(0.0, elastic(m, e, em) + m.damping * ramp * edot);
}

// Strain (1) of a segment of length L (m) holding material l (m).
double strain(double L, double l) {
  return (L - l) / l;
}

// The material y >= 0 (m) to move from the low-tension side (length L_lo, material l_lo,
// history em_lo) to the high-tension side (L_hi, l_hi, em_hi) so that
// E_hi(l_hi + y) = ratio E_lo(l_lo - y), lengths fixed. Called when E_hi(l_hi) > ratio E_lo(l_lo);
// h(y) = E_hi(l_hi + y) - ratio E_lo(l_lo - y) then falls monotonically from > 0. The root is
// bracketed, [lo, hi] with h(lo) > 0 >= h(hi), and the bracket closed to adjacent doubles by the
// Illinois variant of regula falsi (Dowell & Jarratt 1971, BIT 11:168: the retained end's value
// halved when the same end moves twice, superlinear), with a bisection whenever the secant
// point falls outside the bracket, until it is kTransferTolerance of the two sides' material
// wide (bisection to adjacent doubles took about 55 evaluations of h per transfer, and the
// sweeps to 1e-15 about 12 per update: the belts' slip was 2.5 % of an NBDL run, issue 23).
// hi is returned: h(hi) <= 0, the high side never overtakes.
double slip_transfer(const BeltMaterial& m, double L_hi, double l_hi, double em_hi, double L_lo,
                     double l_lo, double em_lo, double ratio) {
  auto h = [&](double y) {
    return elastic(m, strain(L_hi, l_hi + y), em_hi) -
           ratio * elastic(m, strain(L_lo, l_lo - y), em_lo);
  };
  double lo = 0.0;
  // At y = L_hi - l_hi the high side is just taut (E_hi = 0 <= ratio E_lo); the low side must
  // keep some material (its tension grows without bound as its material goes to 0).
  double hi = std::min(L_hi - l_hi, 0.999999 * l_lo);
  if (!(hi > 0.0)) return 0.0;
  double h_hi = h(hi);
  if (h_hi > 0.0) return hi;  // degenerate (only with absurd strains): move what we may
  double h_lo = h(lo);
  if (!(h_lo > 0.0)) return 0.0;  // no transfer within rounding
  int moved = 0;                  // the end moved last: -1 lo, +1 hi
  const double tol = kTransferTolerance * (l_hi + l_lo);
  for (int it = 0; it < kMaxBisection && hi - lo > tol; ++it) {
    double mid = hi - h_hi * (hi - lo) / (h_hi - h_lo);
    if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const double h_mid = h(mid);
    if (h_mid > 0.0) {
      lo = mid;
      h_lo = h_mid;
      if (moved == -1) h_hi *= 0.5;
      moved = -1;
    } else {
      hi = mid;
      h_hi = h_mid;
      if (moved == +1) h_lo *= 0.5;
      moved = +1;
    }
  }
  return hi;  // h(hi) <= 0 < h(lo), hi - lo <= tol: the bound holds
}

// Checked number reading for belt_material_from_json.
double json_number(const nlohmann::json& j, const std::string& key, const std::string& where) {
  const auto& v = j.at(key);
  if (!v.is_number()) fail(where + "." + key + ": must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(where + "." + key + ": must be finite");
  return x;
}

std::vector<double> json_numbers(const nlohmann::json& j, const std::string& key,
                                 const std::string& where) {
  if (!j.contains(key)) fail(where + ": missing key '" + key + "'");
  const auto& v = j.at(key);
  if (!v.is_array()) fail(where + "." + key + ": must be an array of numbers");
  std::vector<double> out;
  out.reserve(v.size());
  for (const auto& e : v) {
    if (!e.is_number() || !std::isfinite(e.get<double>()))
      fail(where + "." + key + ": must be an array of finite numbers");
    out.push_back(e.get<double>());
  }
  return out;
}

void json_only_keys(const nlohmann::json& j, const std::set<std::string>& keys,
                    const std::string& where) {
  if (!j.is_object()) fail(where + ": expected an object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!keys.count(it.key())) fail(where + ": unknown key '" + it.key() + "'");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// BeltMaterial

void BeltMaterial::validate(const std::string& what) const {
  if (loading.empty()) fail(what + ".loading: no force-strain curve");
  if (!(std::isfinite(unloading) && unloading >= 0.0 && unloading < 1.0))
    fail(what + ".unloading = " + num(unloading) + ": must be in [0, 1)");
  if (!(std::isfinite(damping) && damping >= 0.0))
    fail(what + ".damping = " + num(damping) + ": must be >= 0");
  if (!(std::isfinite(damping_strain) && damping_strain > 0.0))
    fail(what + ".damping_strain = " + num(damping_strain) + ": must be > 0");
}

BeltMaterial belt_material_from_json(const nlohmann::json& j, const std::string& what) {
  json_only_keys(j, {"force_strain", "unloading", "damping_n_s", "damping_strain", "source"}, what);
  if (!j.contains("force_strain")) fail(what + ": missing key 'force_strain'");
  const auto& fs = j.at("force_strain");
  const std::string wfs = what + ".force_strain";
  json_only_keys(fs, {"strain", "force_n"}, wfs);
  BeltMaterial m;
  m.loading = forces::Curve(json_numbers(fs, "strain", wfs), json_numbers(fs, "force_n", wfs), wfs);
  if (j.contains("unloading")) m.unloading = json_number(j, "unloading", what);
  if (j.contains("damping_n_s")) m.damping = json_number(j, "damping_n_s", what);
  if (j.contains("damping_strain")) m.damping_strain = json_number(j, "damping_strain", what);
  if (j.contains("source")) {
    if (!j.at("source").is_string()) fail(what + ".source: must be a string");
    m.source = j.at("source").get<std::string>();
  }
  m.validate(what);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Belt

Belt::Belt(std::string name, std::vector<BeltPoint> points, BeltMaterial material, int nbodies,
           double pretension, double slack)
    : name_(std::move(name)),
      points_(std::move(points)),
      material_(std::move(material)),
      pretension_(pretension),
      slack_(slack) {
  const std::string what = "belt '" + name_ + "'";
  if (points_.size() < 2)
    fail(what + ".points: " + std::to_string(points_.size()) + " point(s), need at least 2");
  if (nbodies < 0) fail(what + ": nbodies = " + std::to_string(nbodies) + ": must be >= 0");
  for (size_t i = 0; i < points_.size(); ++i) {
    const BeltPoint& p = points_[i];
    const std::string wp = what + ".points[" + std::to_string(i) + "]";
    if (p.body < -1 || p.body >= nbodies)
      fail(wp + ".body = " + std::to_string(p.body) + ": no such body (model has " +
           std::to_string(nbodies) + ")");
    if (!p.point.allFinite()) fail(wp + ".point: must be finite");
    if (p.blend_body.size() != p.blend_point.size() || p.blend_body.size() != p.blend_weight.size())
      fail(wp + ".blend: body, point and weight lists differ in length");
    double wsum = 0.0;
    for (size_t k = 0; k < p.blend_body.size(); ++k) {
      if (p.blend_body[k] < 0 || p.blend_body[k] >= nbodies)
        fail(wp + ".blend_body[" + std::to_string(k) + "] = " + std::to_string(p.blend_body[k]) +
             ": no such body (model has " + std::to_string(nbodies) + ")");
      if (!(p.blend_weight[k] > 0.0) || !p.blend_point[k].allFinite())
        fail(wp + ".blend_weight[" + std::to_string(k) + "] = " + num(p.blend_weight[k]) +
             ": must be > 0 (and its point finite)");
      wsum += p.blend_weight[k];
    }
    if (!p.blend_body.empty() && std::abs(wsum - 1.0) > 1e-9)
      fail(wp + ".blend_weight: sum " + num(wsum) + ", must be 1");
    if (!(std::isfinite(p.friction) && p.friction >= 0.0))
      fail(wp + ".friction = " + num(p.friction) + ": must be >= 0");
    if (p.slip && (i == 0 || i + 1 == points_.size()))
      fail(wp + ".slip: an end point cannot slip (only routing points)");
    if (i > 0 && p.body == points_[i - 1].body && p.point == points_[i - 1].point)
      fail(wp + ": coincides with points[" + std::to_string(i - 1) +
           "] (same body, same point): a segment of zero length");
  }
  material_.validate(what + ".material");
  if (!(std::isfinite(pretension_) && pretension_ >= 0.0))
    fail(what + ".pretension = " + num(pretension_) + ": must be >= 0");
  if (!(std::isfinite(slack_) && slack_ >= 0.0))
    fail(what + ".slack = " + num(slack_) + ": must be >= 0");
}

Vec3 Belt::position(const Data& data, int i) const {
  const BeltPoint& p = points_.at(static_cast<size_t>(i));
  if (!p.blend_body.empty()) {
    Vec3 x = Vec3::Zero();
    for (size_t k = 0; k < p.blend_body.size(); ++k)
      x += p.blend_weight[k] * point_position(data, p.blend_body[k], p.blend_point[k]);
    return x;
  }
  return p.body < 0 ? p.point : point_position(data, p.body, p.point);
}

Vec3 Belt::velocity(const Data& data, int i) const {
  const BeltPoint& p = points_.at(static_cast<size_t>(i));
  if (!p.blend_body.empty()) {
    Vec3 x = Vec3::Zero();
    for (size_t k = 0; k < p.blend_body.size(); ++k)
      x += p.blend_weight[k] * point_velocity(data, p.blend_body[k], p.blend_point[k]);
    return x;
  }
  return p.body < 0 ? Vec3::Zero() : point_velocity(data, p.body, p.point);
}

namespace {

// A force F (N, base) on belt point p: on its body point, or shared by its carriers.
void add_belt_point_force(Data& data, const BeltPoint& p, const Vec3& F) {
  if (!p.blend_body.empty()) {
    for (size_t k = 0; k < p.blend_body.size(); ++k)
      add_point_force(data, p.blend_body[k], p.blend_point[k], p.blend_weight[k] * F);
  } else if (p.body >= 0) {
    add_point_force(data, p.body, p.point, F);
  }
}

}  // namespace

BeltState Belt::initial_state(const Data& data) const {
  const int n = segments();
  const auto ns = static_cast<size_t>(n);
  BeltState s;
  s.material.resize(ns);
  s.max_strain.assign(ns, 0.0);
  std::vector<double> L(ns);
  double total = 0.0;
  for (int i = 0; i < n; ++i) {
    const double len = (position(data, i + 1) - position(data, i)).norm();
    if (!(len > 0.0) || !std::isfinite(len))
      fail("belt '" + name_ + "': segment " + std::to_string(i) + " (points[" + std::to_string(i) +
           "] to points[" + std::to_string(i + 1) + "]) has length " + num(len) + " at t = 0");
    L[static_cast<size_t>(i)] = len;
    total += len;
  }
  const double e0 = material_.loading.inverse(pretension_);  // 0 for no pretension
  for (size_t i = 0; i < ns; ++i) {
    s.material[i] = L[i] / (1.0 + e0) + slack_ * L[i] / total;
    s.max_strain[i] = std::max(0.0, strain(L[i], s.material[i]));
  }
  return s;
}

BeltResult Belt::apply(Data& data, const BeltState& state) const {
  const int n = segments();
  const auto ns = static_cast<size_t>(n);
  if (state.material.size() != ns || state.max_strain.size() != ns)
    fail("belt '" + name_ + "': state has " + std::to_string(state.material.size()) + " / " +
         std::to_string(state.max_strain.size()) + " entries, belt has " + std::to_string(n) +
         " segments");
  BeltResult r;
  r.tension.resize(ns);
  r.strain.resize(ns);
  r.length.resize(ns);
  Vec3 p0 = position(data, 0), v0 = velocity(data, 0);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const Vec3 p1 = position(data, i + 1), v1 = velocity(data, i + 1);
    const Vec3 d = p1 - p0;
    const double len = d.norm();
    const double l = state.material[k];
    const double e = strain(len, l);
    double T = 0.0;
    if (e > 0.0 && len > 0.0) {
      const Vec3 u = d / len;  // unit vector from P_i to P_{i+1}
      const double edot = (v1 - v0).dot(u) / l;
      T = tension(material_, e, edot, state.max_strain[k]);
      if (T > 0.0) {
        const BeltPoint& a = points_[k];
        const BeltPoint& b = points_[k + 1];
        add_belt_point_force(data, a, T * u);
        add_belt_point_force(data, b, -T * u);
      }
    }
    r.tension[k] = T;
    r.strain[k] = e;
    r.length[k] = len;
    p0 = p1;
    v0 = v1;
  }
  return r;
}

void Belt::update_state(const Data& data, BeltState& state) const {
  const int n = segments();
  const auto ns = static_cast<size_t>(n);
  if (state.material.size() != ns || state.max_strain.size() != ns)
    fail("belt '" + name_ + "': state has " + std::to_string(state.material.size()) + " / " +
         std::to_string(state.max_strain.size()) + " entries, belt has " + std::to_string(n) +
         " segments");
  std::vector<Vec3> d(ns);  // m, segment vectors P_{i+1} - P_i, base coordinates
  std::vector<double> L(ns);
  Vec3 p0 = position(data, 0);
  for (size_t i = 0; i < ns; ++i) {
    const Vec3 p1 = position(data, static_cast<int>(i) + 1);
    d[i] = p1 - p0;
    L[i] = d[i].norm();
    p0 = p1;
  }
  auto record_history = [&] {
    for (size_t i = 0; i < ns; ++i) {
      const double e = strain(L[i], state.material[i]);
      state.max_strain[i] = e <= 0.0 ? 0.0 : std::max(state.max_strain[i], e);
    }
  };
  record_history();

  // Slip: Gauss-Seidel sweeps over the routing points that let the belt slide.
  double total = 0.0;
  for (double l : state.material) total += l;
  bool any_slip = false;
  for (const auto& p : points_) any_slip = any_slip || p.slip;
  if (!any_slip) return;
  for (int sweep = 0; sweep < kMaxSlipSweeps; ++sweep) {
    double moved = 0.0;
    for (size_t k = 1; k < ns; ++k) {  // point k lies between segments a = k-1 and b = k
      const BeltPoint& p = points_[k];
      if (!p.slip) continue;
      const size_t a = k - 1, b = k;
      // The belt's change of direction at the point: the angle between d_a and d_b (pi minus
      // the angle theta between -d_a and d_b).
      const double wrap = std::atan2(d[a].cross(d[b]).norm(), d[a].dot(d[b]));
      const double ratio = std::exp(p.friction * std::clamp(wrap, 0.0, kPi));
      double& la = state.material[a];
      double& lb = state.material[b];
      const double Ta = elastic(material_, strain(L[a], la), state.max_strain[a]);
      const double Tb = elastic(material_, strain(L[b], lb), state.max_strain[b]);
      double x = 0.0;  // m, material moved from b into a
      if (Ta > ratio * Tb) {
        x = slip_transfer(material_, L[a], la, state.max_strain[a], L[b], lb, state.max_strain[b],
                          ratio);
      } else if (Tb > ratio * Ta) {
        x = -slip_transfer(material_, L[b], lb, state.max_strain[b], L[a], la, state.max_strain[a],
                           ratio);
      }
      if (x != 0.0) {
        const double sum = la + lb;
        la += x;
        lb = sum - la;
        moved = std::max(moved, std::abs(x));
      }
    }
    if (moved <= kSweepTolerance * total) break;
  }
  // The slip moved strains: record again (leaves E at the current strains unchanged).
  record_history();
}

}  // namespace hbm::contact
