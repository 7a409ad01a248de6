// The occupant simulation core; see hbm/sim/occupant.hpp for the contract.
#include "hbm/sim/occupant.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <limits>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "hbm/body/costovertebral.hpp"
#include "hbm/body/model_data.hpp"
#include "hbm/body/shoulder.hpp"
#include "hbm/body/topology.hpp"
#include "hbm/multibody/algorithms.hpp"
#include "hbm/sim/implicit.hpp"

namespace hbm::sim {

namespace {

constexpr std::array<std::string_view, kPortCount> kPortNames = {
    "sternum", "shoulder_left", "shoulder_right", "pelvis_left", "pelvis_right",
    "head",    "knee_left",     "knee_right",     "chest_left",  "chest_right"};
constexpr std::array<std::string_view, kPortCount> kPortLandmarks = {
    "mid_sternum",     "belt_shoulder_left", "belt_shoulder_right",
    "belt_lap_left",   "belt_lap_right",     "head_cg",
    "left_knee",       "right_knee",         "belt_chest_left",
    "belt_chest_right"};

template <class T>
std::string str(const T& v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string vec_str(const Vec3& v) {
  return "(" + str(v.x()) + ", " + str(v.y()) + ", " + str(v.z()) + ")";
}

[[noreturn]] void bad(const std::string& field, const std::string& value, const std::string& why) {
  throw std::invalid_argument("OccupantConfig." + field + " = " + value + ": " + why);
}

// FNV-1a, 64 bit (Fowler, Noll, Vo; offset basis 14695981039346656037, prime 1099511628211).
struct Fnv1a {
  std::uint64_t h = 14695981039346656037ull;
  void bytes(const std::uint8_t* p, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      const auto b = static_cast<std::uint8_t>(v >> (8 * i));
      bytes(&b, 1);
    }
  }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void text(const std::string& s) {
    u64(s.size());
    bytes(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  }
};

std::uint64_t config_key(const OccupantConfig& c) {
  Fnv1a f;
  f.u64(c.body_size.sex == anthropometry::Sex::Male ? 0 : 1);
  f.f64(c.body_size.stature);
  f.f64(c.body_size.mass);
  f.f64(c.body_size.sitting_height_ratio);
  f.f64(c.gravity);
  for (int i = 0; i < 3; ++i) f.f64(c.h_point[i]);
  const auto& o = c.integrator;
  f.u64(static_cast<std::uint64_t>(o.method));
  for (double x : {o.rtol, o.atol, o.max_step, o.initial_step, o.rk4_step}) f.f64(x);
  f.u64(static_cast<std::uint64_t>(o.max_num_steps));
  f.u64(c.posture.size());
  for (const auto& p : c.posture) {
    f.text(p.joint);
    for (int i = 0; i < 3; ++i) f.f64(p.rotation[i]);
  }
  f.f64(c.torso_angle);
  const auto& pm = c.posture_maintenance;
  f.u64((pm.enabled ? 1u : 0u) | (pm.all_joints ? 2u : 0u));
  for (double x : {pm.settle_time, pm.omega_max, pm.lock_stiffness, pm.lock_damping}) f.f64(x);
  f.u64(static_cast<std::uint64_t>(pm.settle_method));
  f.u64(pm.follow_gravity ? 1u : 0u);
  const EnvironmentConfig& e = c.environment;
  const SeatConfig& s = e.seat;
  f.u64((s.enabled ? 1u : 0u) | (s.back ? 2u : 0u) | (s.fit ? 4u : 0u) | (s.floor ? 8u : 0u) |
        (s.head_restraint ? 16u : 0u) | (e.impactor.enabled ? 32u : 0u) |
        (e.internal_contact ? 64u : 0u) | (e.belts.slip ? 128u : 0u) |
        (e.limbs.hands_on_thighs ? 256u : 0u) | (e.limbs.feet_held ? 512u : 0u) |
        (e.belts.snug ? 0u : 1024u));
  for (int i = 0; i < 3; ++i) f.f64(s.point[i]);
  for (double x : {s.cushion_angle, s.back_angle, s.cushion_length, s.back_height, s.width,
                   s.floor_z, s.head_restraint_x, s.head_restraint_gap})
    f.f64(x);
  for (double x : c.resistance_scale.stiffness) f.f64(x);
  for (double x : c.resistance_scale.damping) f.f64(x);
  for (double x : c.resistance_scale.hysteresis) f.f64(x);
  f.u64(c.in_vivo_laws ? 1u : 0u);
  f.u64(static_cast<std::uint64_t>(e.belts.system));
  for (double x :
       {e.belts.slack, e.belts.pretension, e.belts.friction, e.impactor.mass, e.impactor.velocity,
        e.impactor.height, e.impactor.gap, e.impactor.radius, e.impactor.edge_radius})
    f.f64(x);
  return f.h;
}

Vec3 to_vec(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}
std::array<double, 3> to_array(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// u(t) = value + rate (t - t_set).
Vec3 input_at(const InputChannel& c, double t) {
  return to_vec(c.value) + to_vec(c.rate) * (t - c.t_set);
}

// The body whose joint owns velocity index i (or configuration index i when `config`).
int body_of_index(const Model& m, Eigen::Index i, bool config) {
  for (int b = 0; b < m.nbodies; ++b) {
    const auto k = static_cast<size_t>(b);
    const int first = config ? m.q_index[k] : m.v_index[k];
    const int n = config ? joint_nq(m.joint_type[k]) : joint_nv(m.joint_type[k]);
    if (i >= first && i < first + n) return b;
  }
  return -1;
}

std::string body_label(const Model& m, int b) {
  if (b < 0) return "the base";
  const auto k = static_cast<size_t>(b);
  return "body '" + m.body_name[k] + "' (joint '" + m.joint_name[k] + "')";
}

// What entry i of y = [q; v; u] is, for messages: "non-finite q of body 'T6' (joint 'T6T7')".
std::string state_label(const Model& m, Eigen::Index i) {
  if (i >= m.nq + m.nv) return "non-finite thorax Maxwell state " + std::to_string(i - m.nq - m.nv);
  const bool config = i < m.nq;
  return "non-finite " + std::string(config ? "q" : "v") + " of " +
         body_label(m, body_of_index(m, config ? i : i - m.nq, config));
}

Quat quat_of_rotation_vector(const Vec3& phi) {
  const double th = phi.norm();
  if (th == 0.0) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(th, phi / th));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Config

IntegratorOptions OccupantConfig::default_integrator() {
  IntegratorOptions o;
  o.method = Method::Ros2;
  o.rtol = 3e-4;
  o.atol = 3e-4;
  o.max_step = 1e-3;
  // A bound on the work of one advance_to (one fmi2DoStep): ros2 takes about 22 steps per ms in
  // the NBDL crash (6650 in 0.3 s) and about 1 per ms at rest, so 20000 allow a communication
  // step of the whole crash and end a runaway sooner (fmi2DoStep with h = 1e3 s: 100000 steps
  // took 19 s; FmuHardeningLong.TheWorkOfAStepIsBounded, this step among others, takes 4.0 s)
  // (issue 24).
  o.max_num_steps = 20000;
  // rk4 (explicit, fixed step) is stable while h |lambda| stays inside its interval on the
  // negative real axis, about 2.785: the stiffest mode at the seated start, |lambda| = 2.06e6 1/s
  // (the C1-C2 joint law's damping, `hbm model --modes`), needs h < 1.35e-6 s. (The integrator's
  // generic default, 1e-4 s, failed in the first step, issue 24.)
  o.rk4_step = 1e-6;
  return o;
}

void validate(const OccupantConfig& c) {
  validate(c, *body::default_model_data());
}

std::string resistance_region_id(ResistanceRegion r) {
  std::string s(resistance_region_name(r));
  std::replace(s.begin(), s.end(), ' ', '_');
  return s;
}

ResistanceScale effective_resistance_scale(const OccupantConfig& c, const body::ModelData& data) {
  ResistanceScale s = c.resistance_scale;
  if (!c.in_vivo_laws) return s;
  for (const body::InVivoFactors& f : data.in_vivo) {
    int region = -1;
    for (int r = 0; r < kResistanceRegionCount; ++r)
      if (resistance_region_id(static_cast<ResistanceRegion>(r)) == f.region) region = r;
    if (region < 0) {
      std::string ids;
      for (int r = 0; r < kResistanceRegionCount; ++r)
        ids += (r ? ", " : "") + resistance_region_id(static_cast<ResistanceRegion>(r));
      throw std::invalid_argument(data.root.string() + "/joint_resistance/in_vivo.json: region '" +
                                  f.region + "' is not one of " + ids);
    }
    const auto k = static_cast<size_t>(region);
    s.stiffness[k] *= f.stiffness;
    s.damping[k] *= f.damping;
    if (s.hysteresis[k] < 0.0) s.hysteresis[k] = f.hysteresis;
  }
  return s;
}

void validate(const OccupantConfig& c, const body::ModelData& data) {
  (void)effective_resistance_scale(c, data);  // the in-vivo factors' regions
  try {
    anthropometry::validate(c.body_size, anthropometry::limits(c.body_size.sex, data.regressions));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("OccupantConfig.body_size: ") + e.what());
  }
  if (!std::isfinite(c.gravity) || c.gravity < 0.0 || c.gravity > 100.0)
    bad("gravity", str(c.gravity), "must be finite, in [0, 100] m/s^2");
  if (!c.h_point.allFinite() || c.h_point.norm() > 10.0)
    bad("h_point", vec_str(c.h_point), "must be finite, within 10 m of the sled origin");
  const auto& o = c.integrator;
  // The ranges (issue 24): a relative tolerance looser than 10 % or an absolute one looser than
  // 0.1 (m, rad, m/s) is no accuracy at all; steps below 1e-8 s (1e-9 s for rk4) would take
  // more than 3e7 steps for the NBDL case's 0.3 s.
  if (!std::isfinite(o.rtol) || o.rtol < 1e-14 || o.rtol > 0.1)
    bad("integrator.rtol", str(o.rtol), "must be in [1e-14, 0.1]");
  if (!std::isfinite(o.atol) || o.atol < 0.0 || o.atol > 0.1)
    bad("integrator.atol", str(o.atol), "must be in [0, 0.1] (m, rad, m/s)");
  if (!std::isfinite(o.max_step) || (o.max_step != 0.0 && (o.max_step < 1e-8 || o.max_step > 1.0)))
    bad("integrator.max_step", str(o.max_step), "must be 0 (no limit) or in [1e-8, 1] s");
  if (!std::isfinite(o.initial_step) ||
      (o.initial_step != 0.0 && (o.initial_step < 1e-12 || o.initial_step > 1.0)))
    bad("integrator.initial_step", str(o.initial_step),
        "must be 0 (the integrator's choice) or in [1e-12, 1] s");
  if (!std::isfinite(o.rk4_step) || o.rk4_step < 1e-9 || o.rk4_step > 1e-3)
    bad("integrator.rk4_step", str(o.rk4_step), "must be in [1e-9, 1e-3] s");
  if (o.max_num_steps <= 0) bad("integrator.max_num_steps", str(o.max_num_steps), "must be > 0");
  for (size_t i = 0; i < c.posture.size(); ++i) {
    const auto& p = c.posture[i];
    const std::string f = "posture[" + std::to_string(i) + "]";
    if (p.joint.empty()) bad(f + ".joint", "''", "empty joint name");
    if (!p.rotation.allFinite() || p.rotation.norm() >= std::numbers::pi)
      bad(f + ".rotation", vec_str(p.rotation), "must be finite with |rotation| < pi rad");
    for (size_t j = 0; j < i; ++j)
      if (c.posture[j].joint == p.joint) bad(f + ".joint", "'" + p.joint + "'", "named twice");
  }
  for (int r = 0; r < kResistanceRegionCount; ++r) {
    const std::string region(resistance_region_name(static_cast<ResistanceRegion>(r)));
    for (const auto& [what, v] :
         {std::pair{"stiffness", c.resistance_scale.stiffness[static_cast<size_t>(r)]},
          std::pair{"damping", c.resistance_scale.damping[static_cast<size_t>(r)]}})
      if (!std::isfinite(v) || v <= 0.0 || v > 100.0)
        bad(std::string("resistance_scale.") + what + " (" + region + ")", str(v),
            "must be in (0, 100]");
    const double eta = c.resistance_scale.hysteresis[static_cast<size_t>(r)];
    if (!std::isfinite(eta) || (eta != -1.0 && (eta < 0.0 || eta > 0.95)))
      bad("resistance_scale.hysteresis (" + region + ")", str(eta),
          "must be in [0, 0.95], or -1 (the law's own)");
  }
  if (!std::isfinite(c.torso_angle) || std::abs(c.torso_angle) >= 0.8)
    bad("torso_angle", str(c.torso_angle), "must be finite with |angle| < 0.8 rad");
  const auto& pm = c.posture_maintenance;
  if (!std::isfinite(pm.settle_time) || pm.settle_time <= 0.0 || pm.settle_time > 10.0)
    bad("posture_maintenance.settle_time", str(pm.settle_time), "must be in (0, 10] s");
  if (!std::isfinite(pm.omega_max) || pm.omega_max <= 0.0)
    bad("posture_maintenance.omega_max", str(pm.omega_max), "must be > 0 rad/s");
  if (!std::isfinite(pm.lock_stiffness) || pm.lock_stiffness <= 0.0)
    bad("posture_maintenance.lock_stiffness", str(pm.lock_stiffness), "must be > 0 N m/rad");
  if (!std::isfinite(pm.lock_damping) || pm.lock_damping < 0.0)
    bad("posture_maintenance.lock_damping", str(pm.lock_damping), "must be >= 0 N m s/rad");
  validate(c.environment);
}

std::vector<JointAngle> parse_posture(std::string_view text) {
  std::vector<JointAngle> out;
  const auto trim = [](std::string_view v) {
    while (!v.empty() && std::isspace(static_cast<unsigned char>(v.front()))) v.remove_prefix(1);
    while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.remove_suffix(1);
    return v;
  };
  size_t index = 0;
  if (trim(text).empty()) return out;  // no offsets
  while (true) {
    const size_t semi = text.find(';');
    const std::string_view entry = trim(text.substr(0, semi));
    const std::string f = "posture[" + std::to_string(index++) + "]";
    if (entry.empty())
      bad(f, "''", "an empty entry (entries are joint=rx,ry,rz separated by single ';')");
    const std::string quoted = "'" + std::string(entry) + "'";
    const size_t eq = entry.find('=');
    if (eq == std::string_view::npos) bad(f, quoted, "needs the form joint=rx,ry,rz (rad)");
    JointAngle a;
    a.joint = std::string(trim(entry.substr(0, eq)));
    std::string_view rest = entry.substr(eq + 1);
    int k = 0;
    while (true) {
      const size_t comma = rest.find(',');
      const std::string_view item = trim(rest.substr(0, comma));
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
      if (k >= 3 || item.empty() || ec != std::errc() || ptr != item.data() + item.size() ||
          !std::isfinite(v))
        bad(f, quoted, "needs three finite numbers rx,ry,rz (rad) after '='");
      a.rotation[k++] = v;
      if (comma == std::string_view::npos) break;
      rest = rest.substr(comma + 1);
    }
    if (k != 3) bad(f, quoted, "needs three finite numbers rx,ry,rz (rad) after '='");
    out.push_back(std::move(a));
    if (semi == std::string_view::npos) break;
    text = text.substr(semi + 1);
  }
  return out;
}

std::string posture_text(const std::vector<JointAngle>& posture) {
  std::string out;
  for (const auto& p : posture) {
    if (!out.empty()) out += "; ";
    out += p.joint + "=";
    for (int k = 0; k < 3; ++k) {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, p.rotation[k]);
      if (k) out += ',';
      out.append(buf, r.ptr);
    }
  }
  return out;
}

std::string_view load_group_name(LoadGroup g) {
  constexpr std::array<std::string_view, kLoadGroupCount> names = {
      "gravity",          "joint resistance", "thorax", "posture maintenance",
      "point restraints", "port forces",      "seat",   "belts",
      "body-part contact"};
  return names[static_cast<size_t>(g)];
}

std::string_view resistance_region_name(ResistanceRegion r) {
  constexpr std::array<std::string_view, kResistanceRegionCount> names = {"lumbar rotation",
                                                                          "lumbar translation",
                                                                          "thoracic rotation",
                                                                          "thoracic translation",
                                                                          "cervical rotation",
                                                                          "cervical translation",
                                                                          "shoulder girdle",
                                                                          "arms",
                                                                          "hips",
                                                                          "knees and ankles",
                                                                          "other"};
  return names[static_cast<size_t>(r)];
}

std::string_view body_region_name(BodyRegion r) {
  constexpr std::array<std::string_view, kBodyRegionCount> names = {"head", "neck", "torso",
                                                                    "arms", "legs", "other"};
  return names[static_cast<size_t>(r)];
}

SettleMethod parse_settle_method(std::string_view name) {
  if (name == "implicit") return SettleMethod::Implicit;
  if (name == "integrator") return SettleMethod::Integrator;
  throw std::invalid_argument("posture_maintenance.settle_method = '" + std::string(name) +
                              "': must be 'implicit' or 'integrator'");
}

std::string_view settle_method_name(SettleMethod m) {
  return m == SettleMethod::Implicit ? "implicit" : "integrator";
}

std::string_view port_name(int port) {
  if (port < 0 || port >= kPortCount)
    throw std::invalid_argument("port index " + std::to_string(port) + " out of range [0, 8)");
  return kPortNames[static_cast<size_t>(port)];
}

int port_index(std::string_view name) {
  std::string list;
  for (int i = 0; i < kPortCount; ++i) {
    if (kPortNames[static_cast<size_t>(i)] == name) return i;
    list += (i ? ", " : "") + std::string(kPortNames[static_cast<size_t>(i)]);
  }
  throw std::invalid_argument("unknown port '" + std::string(name) + "' (ports: " + list + ")");
}

// ---------------------------------------------------------------------------------------------
// Model

namespace {
// The region of the joint coordinate i (ResistanceRegion): by the name of the body the joint
// moves (the spine's bodies L5 .. head, the limbs' left_/right_ segments) and, for the spine's
// six-DoF joints, translation (local 0-2) or rotation (3-5).
ResistanceRegion resistance_region(const Model& m, int i) {
  const int b = body_of_index(m, i, false);
  const auto k = static_cast<size_t>(b);
  const std::string& n = m.body_name[k];
  const bool translation = m.joint_type[k] == JointType::Free && i - m.v_index[k] < 3;
  auto has = [&](const char* part) { return n.find(part) != std::string::npos; };
  auto spine = [&](ResistanceRegion rot, ResistanceRegion trans) {
    return translation ? trans : rot;
  };
  if (n.size() >= 2 && n.size() <= 3 && (n[0] == 'L' || n[0] == 'T' || n[0] == 'C') &&
      std::isdigit(static_cast<unsigned char>(n[1]))) {
    if (n[0] == 'L')
      return spine(ResistanceRegion::LumbarRotation, ResistanceRegion::LumbarTranslation);
    if (n[0] == 'T')
      return spine(ResistanceRegion::ThoracicRotation, ResistanceRegion::ThoracicTranslation);
    return spine(ResistanceRegion::CervicalRotation, ResistanceRegion::CervicalTranslation);
  }
  if (n == "head")
    return spine(ResistanceRegion::CervicalRotation, ResistanceRegion::CervicalTranslation);
  if (has("clavicle") || has("scapula")) return ResistanceRegion::ShoulderGirdle;
  if (has("arm") || has("hand")) return ResistanceRegion::Arms;
  if (has("thigh")) return ResistanceRegion::Hips;
  if (has("shank") || has("foot")) return ResistanceRegion::KneesAnkles;
  return ResistanceRegion::Other;
}

// The human's joint laws with the config's region scales applied (ResistanceScale): each axis
// law by the region of its coordinate (resistance_region, on the human's own model).
std::vector<forces::JointResistance> scaled_laws(const body::HumanBody& h,
                                                 const ResistanceScale& scale) {
  std::vector<forces::JointResistance> out = h.resistance;
  if (scale == ResistanceScale()) return out;
  const Model& m = h.model;
  for (auto& r : out) {
    int body = -1;
    for (int b = 0; b < m.nbodies; ++b)
      if (m.joint_name[static_cast<size_t>(b)] == r.joint) body = b;
    if (body < 0) continue;  // ResistanceSet refuses it with its name
    for (int a = 0; a < r.size(); ++a) {
      const auto region =
          static_cast<size_t>(resistance_region(m, m.v_index[static_cast<size_t>(body)] + a));
      forces::scale_axis_law(r, a, scale.stiffness[region], scale.damping[region],
                             scale.hysteresis[region]);
    }
  }
  return out;
}

body::HumanBody build_validated(const OccupantConfig& c, const body::ModelData& data) {
  validate(c, data);
  return body::build_human(c.body_size, data);
}

// The set-up's limb holds (LimbHoldConfig): the hands at the wrist (the hand body's origin) on
// their thighs, the feet at the ankle (the foot body's origin) on the sled; each a point
// restraint with the frame of its body A (the thigh; the base), linear spring-dampers
// (kLimbHoldStiffness, kLimbHoldDamping) on the three axes, unloaded in the reference posture.
std::vector<forces::PointRestraint> limb_holds(const Model& m, const LimbHoldConfig& c) {
  std::vector<forces::PointRestraint> out;
  if (!c.hands_on_thighs && !c.feet_held) return out;
  Data d(m);
  forward_kinematics(m, d, m.neutral_configuration());
  const forces::Characteristic law =
      forces::Characteristic::linear(kLimbHoldStiffness, kLimbHoldDamping);
  auto hold = [&](const std::string& name, const std::string& a, const std::string& b,
                  const char* source) {
    forces::PointRestraint r;
    r.name = name;
    r.body_a = a;
    r.body_b = b;
    const int ia = a.empty() ? -1 : m.body_index(a);
    const Vec3 pb = d.p_base[static_cast<size_t>(m.body_index(b))];  // B's origin, base
    r.point_a = ia < 0 ? pb
                       : Vec3(d.R_base[static_cast<size_t>(ia)].transpose() *
                              (pb - d.p_base[static_cast<size_t>(ia)]));
    r.law = {law, law, law};
    r.source = source;
    r.rest = forces::RestraintSet::offset(m, d, r);  // unloaded in the reference posture
    out.push_back(std::move(r));
  };
  for (const std::string side : {"left", "right"}) {
    if (c.hands_on_thighs)
      hold(side + "_hand_on_thigh", side + "_thigh", side + "_hand",
           "set-up: the hand held on the thigh (environment.limbs.hands_on_thighs)");
    if (c.feet_held)
      hold(side + "_foot_held", "", side + "_foot",
           "set-up: the foot held on the footrest (environment.limbs.feet_held)");
  }
  return out;
}

// The point restraints of the body: the scapulae on the spine, the ribcage on T1..T12, and the
// set-up's limb holds.
std::vector<forces::PointRestraint> restraints_of(const body::HumanBody& h,
                                                  const body::ModelData& data,
                                                  const LimbHoldConfig& limbs) {
  std::vector<forces::PointRestraint> r = body::scapula_restraints(h, data.scapula);
  for (auto& c : body::costovertebral_restraints(h, data.thorax.costovertebral))
    r.push_back(std::move(c));
  for (auto& c : limb_holds(h.model, limbs)) r.push_back(std::move(c));
  return r;
}
}  // namespace

OccupantModel::OccupantModel(const OccupantConfig& config,
                             std::shared_ptr<const body::ModelData> data)
    : config_(config),
      data_(data ? std::move(data) : body::default_model_data()),
      human_(build_validated(config, *data_)),
      resistance_(human_.model, scaled_laws(human_, effective_resistance_scale(config_, *data_))),
      restraints_(human_.model, restraints_of(human_, *data_, config_.environment.limbs)) {
  const Model& m = human_.model;
  for (int i = 0; i < kPortCount; ++i) {
    const auto k = static_cast<size_t>(i);
    const Landmark& l =
        m.landmarks[static_cast<size_t>(m.landmark_index(std::string(kPortLandmarks[k])))];
    ports_[k] = {std::string(kPortNames[k]), l.name, l.body, l.point, {}, {}, {}};
    if (const auto it = human_.blended_points.find(l.name); it != human_.blended_points.end()) {
      for (size_t j = 0; j < it->second.body.size(); ++j) {
        if (it->second.weight[j] <= 0.0) continue;
        ports_[k].blend_body.push_back(it->second.body[j]);
        ports_[k].blend_point.push_back(it->second.local[j]);
        ports_[k].blend_weight.push_back(it->second.weight[j]);
      }
    }
  }
  head_ = m.body_index("head");
  t1_ = m.body_index("T1");
  t8_ = m.body_index("T8");
  pelvis_ = m.body_index("pelvis");
  c7_ = m.body_index("C7");
  l5_ = m.body_index("L5");
  auto lm = [&](const char* name, int body) {
    const Landmark& l = m.landmarks[static_cast<size_t>(m.landmark_index(name))];
    if (l.body != body)
      throw std::logic_error(std::string("OccupantModel: landmark ") + name +
                             " is not on the expected body");
    return l.point;
  };
  head_cg_ = lm("head_cg", head_);
  t1_pt_ = lm("T1", t1_);
  t8_pt_ = lm("T8", t8_);
  h_pt_ = lm("h_point", pelvis_);

  // Posture offsets.
  q0_ = m.neutral_configuration();
  for (size_t i = 0; i < config_.posture.size(); ++i) {
    const auto& p = config_.posture[i];
    const std::string f = "posture[" + std::to_string(i) + "].joint";
    int b = -1;
    for (int j = 0; j < m.nbodies; ++j)
      if (m.joint_name[static_cast<size_t>(j)] == p.joint) b = j;
    if (b < 0) bad(f, "'" + p.joint + "'", "no joint of that name in the model");
    const auto k = static_cast<size_t>(b);
    int qi = m.q_index[k];
    if (m.joint_type[k] == JointType::Free)
      qi += 3;
    else if (m.joint_type[k] != JointType::Spherical)
      bad(f, "'" + p.joint + "'", "not a spherical or 6-DoF joint");
    const Quat qq = quat_of_rotation_vector(p.rotation);
    q0_.segment<4>(qi) << qq.w(), qq.x(), qq.y(), qq.z();
  }
  // Each posture offset inside its joint's range of motion: no rotational deflection beyond the
  // joint law's stop (onset plus one e-folding width, forces/characteristic.hpp), where the body
  // would start against a stop of some kN m/rad and fail in its first step (issue 24).
  for (size_t i = 0; i < config_.posture.size(); ++i) {
    const auto& p = config_.posture[i];
    for (int r = 0; r < resistance_.size(); ++r) {
      const forces::JointResistance& res = resistance_.resistance(r);
      if (res.joint != p.joint) continue;
      const auto k = static_cast<size_t>(resistance_.body(r));
      const int nq = m.joint_type[k] == JointType::Free ? 7 : 4;
      const Eigen::VectorXd d = res.deflections(q0_.segment(m.q_index[k], nq));
      const int first = res.kind == forces::ResistanceKind::SixDof ? 3 : 0;
      for (int a = first; a < res.size(); ++a) {
        const double x = d[a];
        const auto& law = res.axes[static_cast<size_t>(a)].law;
        const forces::Stop& stop = (x >= 0.0 ? law.positive() : law.negative()).stop;
        const double limit = stop.onset + stop.width;
        if (stop.stiffness > 0.0 && std::abs(x) > limit) {
          static constexpr const char* kAxis[3] = {"x", "y", "z"};
          std::ostringstream why;
          why << "puts " << p.joint << " at " << x << " rad about its " << kAxis[a - first]
              << " axis, beyond its range of motion (" << (x >= 0.0 ? "+" : "-") << limit
              << " rad: the joint law's stop onset " << stop.onset << " plus its width "
              << stop.width << ")";
          bad("posture[" + std::to_string(i) + "]", "'" + posture_text({p}) + "'", why.str());
        }
      }
    }
  }

  // The torso angle: the whole body pitched about the H-point (the pelvis origin), top rearward
  // for a positive angle, i.e. a rotation about the model's -y.
  if (config_.torso_angle != 0.0) {
    const int qp = m.q_index[static_cast<size_t>(pelvis_)] + 3;
    const Quat q(q0_[qp], q0_[qp + 1], q0_[qp + 2], q0_[qp + 3]);
    const Quat r = Quat(Eigen::AngleAxisd(-config_.torso_angle, Vec3::UnitY())) * q;
    q0_.segment<4>(qp) << r.w(), r.x(), r.y(), r.z();
  }

  // The impactor, appended to the human's model as its last body (environment.hpp).
  const EnvironmentConfig& env = config_.environment;
  if (env.impactor.enabled) {
    ModelBuilder mb(m);
    BodySpec spec;
    spec.name = "impactor";
    spec.joint = JointType::Prismatic;
    spec.placement = Transform::translation(impactor_start(env.impactor, human_, q0_));
    spec.axis = Vec3::UnitX();
    // A solid cylinder of the face's radius, 0.2 m long, along x (only its mass matters on a
    // prismatic joint).
    const double mi = env.impactor.mass, r = env.impactor.radius, len = 0.2;
    const double ia = 0.5 * mi * r * r, it = mi * (3.0 * r * r + len * len) / 12.0;
    spec.inertia = Inertia::from_com(mi, Vec3::Zero(), Vec3(ia, it, it).asDiagonal());
    impactor_ = mb.add_body(spec);
    model_ = mb.build();
    // The joint laws and restraints bound to the model that is integrated (same joints).
    resistance_ = forces::ResistanceSet(
        model_, scaled_laws(human_, effective_resistance_scale(config_, *data_)));
    restraints_ =
        forces::RestraintSet(model_, restraints_of(human_, *data_, config_.environment.limbs));
    Eigen::VectorXd q(model_.nq);
    q << q0_, 0.0;
    q0_ = q;
  } else {
    model_ = m;
  }

  // Reference-posture frames and the H-point.
  Data d(model_);
  forward_kinematics(model_, d, model_.neutral_configuration());
  local_.resize(static_cast<size_t>(model_.nbodies));
  Mat3 C = Vec3(1.0, -1.0, -1.0).asDiagonal();
  for (int b = 0; b < model_.nbodies; ++b)
    local_[static_cast<size_t>(b)] = C * d.R_base[static_cast<size_t>(b)];
  h0_ = point_position(d, pelvis_, h_pt_);
  env_ =
      std::make_shared<const Environment>(env, human_, model_, q0_, impactor_, config_.h_point, h0_,
                                          data_->skin_law, data_->webbing, data_->chin_chest_law);
  thorax_ = forces::ThoraxSet(model_, data_->thorax);
  if (config_.posture_maintenance.enabled) {
    // The paper's actuated joints: every spine joint and both hips; optionally all the others.
    std::vector<std::string> joints;
    for (int b = 0; b < model_.nbodies; ++b) {
      const auto k = static_cast<size_t>(b);
      const std::string& j = model_.joint_name[k];
      const bool spine = model_.joint_type[k] == JointType::Free && b != pelvis_ &&
                         model_.body_name[k] != "impactor";
      const bool hip = j == "hip_l" || j == "hip_r";
      const bool limb = model_.joint_type[k] == JointType::Spherical;
      if (spine || hip || (config_.posture_maintenance.all_joints && limb)) joints.push_back(j);
    }
    const auto& pm = config_.posture_maintenance;
    posture_ = forces::PostureActuators(model_, joints, {pm.omega_max, 0.25, 2.3},
                                        pm.lock_stiffness, pm.lock_damping);
    // The settling's relaxation damping on the pelvis: about critical for the 75 kg body on the
    // seat's skin contact (order 1e5 N/m) in translation, and for its ~5 kg m^2 in rotation.
    posture_.set_settle_damping(2000.0 * config_.body_size.mass / 75.7,
                                50.0 * config_.body_size.mass / 75.7);
    // The locks no softer than the actuators' postural stiffness (forces/posture.hpp).
    auto k = posture_.postural_stiffness(model_, q0_, config_.gravity);
    for (double& x : k) x = std::max(x, pm.lock_stiffness);
    posture_.set_lock_stiffness(k);
  }
  // Chest deflection gauges: the mid-sternum and the four THOR points, against T10.
  t10_ = model_.body_index("T10");
  {
    const Landmark& sp = model_.landmarks[static_cast<size_t>(model_.landmark_index("T10"))];
    if (sp.body != t10_) throw std::logic_error("OccupantModel: landmark T10 is not on T10");
    Data d0(model_);
    forward_kinematics(model_, d0, q0_);
    const Mat3& R = d0.R_base[static_cast<size_t>(t10_)];
    const Vec3 ps = point_position(d0, t10_, sp.point);
    const char* names[5] = {"mid", "upper_left", "upper_right", "lower_left", "lower_right"};
    for (size_t i = 0; i < 5; ++i) {
      const std::string lname =
          i == 0 ? std::string("mid_sternum") : "chest_" + std::string(names[i]);
      const Landmark& l = model_.landmarks[static_cast<size_t>(model_.landmark_index(lname))];
      ChestGauge& g = gauges_[i];
      g.name = names[i];
      g.body = l.body;
      g.point = l.point;
      g.spine_point = sp.point;
      g.r0 = R.transpose() * (point_position(d0, l.body, l.point) - ps);
      // The thorax's AP axis: the elements' prismatic axis, carried by T10. The element frames
      // are the model's axes at q = neutral (topology: prismatic along x), so in T10's
      // coordinates the axis is R_T10(neutral)^T e_x. (T10's own x axis, tilted with the
      // vertebra's inclination along the spine's curve, is not it.)
      Data dn(model_);
      forward_kinematics(model_, dn, model_.neutral_configuration());
      g.axis = (dn.R_base[static_cast<size_t>(t10_)].transpose() * Vec3::UnitX()).normalized();
    }
  }
  key_ = config_key(config_);
}

Vec3 ForcePort::position(const Data& d) const {
  if (blend_body.empty()) return point_position(d, body, point);
  Vec3 x = Vec3::Zero();
  for (size_t k = 0; k < blend_body.size(); ++k)
    x += blend_weight[k] * point_position(d, blend_body[k], blend_point[k]);
  return x;
}

Vec3 ForcePort::velocity(const Data& d) const {
  if (blend_body.empty()) return point_velocity(d, body, point);
  Vec3 x = Vec3::Zero();
  for (size_t k = 0; k < blend_body.size(); ++k)
    x += blend_weight[k] * point_velocity(d, blend_body[k], blend_point[k]);
  return x;
}

void ForcePort::add_force(Data& d, const Vec3& F) const {
  if (blend_body.empty()) {
    add_point_force(d, body, point, F);
    return;
  }
  for (size_t k = 0; k < blend_body.size(); ++k)
    add_point_force(d, blend_body[k], blend_point[k], blend_weight[k] * F);
}

Vec3 OccupantModel::base_acceleration(const Vec3& sled_acc_j211) const {
  return hbm::base_acceleration(Vec3(0.0, 0.0, -config_.gravity), sled_to_model(sled_acc_j211));
}

OccupantState OccupantModel::initial_state() const {
  const Model& m = model();
  OccupantState s;
  s.model_key = key_;
  s.time = 0.0;
  s.y.assign(static_cast<size_t>(state_size()), 0.0);
  for (int i = 0; i < m.nq; ++i) s.y[static_cast<size_t>(i)] = q0_[i];
  s.h_next = config_.integrator.initial_step;
  s.resistance = resistance_.initial_state();
  s.restraints = restraints_.initial_state();
  s.thorax = thorax_.initial_state();
  if (config_.posture_maintenance.enabled) s.posture = posture_.locked_state(q0_);
  if (impactor_ >= 0)
    s.y[static_cast<size_t>(m.nq + m.v_index[static_cast<size_t>(impactor_)])] =
        -config_.environment.impactor.velocity;  // rearward, towards the body
  Data d(m);
  forward_kinematics(m, d, q0_);
  s.environment = env_->initial_state(d);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Serialization

namespace {

constexpr char kMagic[8] = {'H', 'B', 'M', 'O', 'C', 'C', 'S', 'T'};
constexpr std::uint32_t kVersion = 6;  // 2: the environment's histories; 3: ten force ports;
                                       // 4: the flexible thorax (Maxwell states, hysteresis) and
                                       // posture maintenance; 5: the ros2 Jacobian's base state;
                                       // 6: the posture's gravity torques (follow_gravity)
constexpr size_t kHeader = 8 + 4 + 8;  // magic, version, payload size

struct Writer {
  std::vector<std::uint8_t> b;
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void channel(const InputChannel& c) {
    for (double x : c.value) f64(x);
    for (double x : c.rate) f64(x);
    f64(c.t_set);
  }
  void hyst(const forces::HysteresisState& h) {
    f64(h.max_pos);
    f64(h.max_neg);
  }
};

struct Reader {
  std::span<const std::uint8_t> b;
  size_t pos = 0;
  [[noreturn]] static void fail(const std::string& why) {
    throw std::invalid_argument("OccupantState::deserialize: malformed payload: " + why);
  }
  size_t left() const { return b.size() - pos; }
  std::uint64_t u64() {
    if (left() < 8) fail("truncated at byte " + std::to_string(pos));
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[pos++]) << (8 * i);
    return v;
  }
  double f64() { return std::bit_cast<double>(u64()); }
  std::uint8_t byte() {
    if (left() < 1) fail("truncated at byte " + std::to_string(pos));
    return b[pos++];
  }
  // A count of items of at least `item_bytes` bytes each, checked against the bytes left.
  size_t count(size_t item_bytes, const char* what) {
    const std::uint64_t n = u64();
    if (n > left() / item_bytes) fail(std::string(what) + " count " + str(n) + " exceeds the data");
    return static_cast<size_t>(n);
  }
  InputChannel channel() {
    InputChannel c;
    for (double& x : c.value) x = f64();
    for (double& x : c.rate) x = f64();
    c.t_set = f64();
    return c;
  }
  forces::HysteresisState hyst() {
    forces::HysteresisState h;
    h.max_pos = f64();
    h.max_neg = f64();
    return h;
  }
};

std::uint64_t checksum(std::span<const std::uint8_t> payload) {
  Fnv1a f;
  f.bytes(payload.data(), payload.size());
  return f.h;
}

}  // namespace

std::vector<std::uint8_t> OccupantState::serialize() const {
  Writer p;
  p.u64(model_key);
  p.f64(time);
  p.u64(y.size());
  for (double x : y) p.f64(x);
  p.f64(h_next);
  p.u64(resistance.joints.size());
  for (const auto& j : resistance.joints) {
    p.u64(j.size());
    for (const auto& h : j) p.hyst(h);
  }
  p.u64(restraints.restraints.size());
  for (const auto& r : restraints.restraints)
    for (const auto& h : r) p.hyst(h);
  p.channel(sled_acc);
  p.u64(port_force.size());
  for (const auto& c : port_force) p.channel(c);
  auto doubles = [&](const std::vector<double>& v) {
    p.u64(v.size());
    for (double x : v) p.f64(x);
  };
  p.u64(environment.surfaces.size());
  for (const auto& h : environment.surfaces) doubles(h.max_depth);
  p.u64(environment.belts.size());
  for (const auto& b : environment.belts) {
    doubles(b.material);
    doubles(b.max_strain);
  }
  p.u64(environment.internal.pairs.size());
  for (const auto& h : environment.internal.pairs) doubles(h.max_depth);
  p.u64(thorax.elements.size());
  for (const auto& h : thorax.elements) p.hyst(h);
  p.u64(static_cast<std::uint64_t>(posture.phase));
  p.u64(posture.torque.size());
  for (const auto& t : posture.torque)
    for (int i = 0; i < 3; ++i) p.f64(t[i]);
  p.u64(posture.lock.size());
  for (const auto& l : posture.lock)
    for (int i = 0; i < 4; ++i) p.f64(l[i]);
  doubles(posture.stiffness);
  p.u64(posture.gravity.size());
  for (const auto& t : posture.gravity)
    for (int i = 0; i < 3; ++i) p.f64(t[i]);
  p.f64(posture.g);
  p.u64(jacobian_base.size());
  p.b.insert(p.b.end(), jacobian_base.begin(), jacobian_base.end());

  Writer out;
  out.b.insert(out.b.end(), kMagic, kMagic + 8);
  out.u32(kVersion);
  out.u64(p.b.size());
  out.b.insert(out.b.end(), p.b.begin(), p.b.end());
  out.u64(checksum(p.b));
  return out.b;
}

OccupantState OccupantState::deserialize(std::span<const std::uint8_t> bytes) {
  const std::string pre = "OccupantState::deserialize: ";
  if (bytes.size() < kHeader + 8)
    throw std::invalid_argument(pre + "buffer too short (" + std::to_string(bytes.size()) +
                                " bytes) for an occupant state");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw std::invalid_argument(pre + "wrong magic: not an occupant state (expected 'HBMOCCST')");
  std::uint32_t version = 0;
  for (int i = 0; i < 4; ++i) version |= static_cast<std::uint32_t>(bytes[8 + i]) << (8 * i);
  if (version != kVersion)
    throw std::invalid_argument(pre + "unsupported format version " + std::to_string(version) +
                                " (this build reads version " + std::to_string(kVersion) + ")");
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(bytes[12 + i]) << (8 * i);
  if (n != bytes.size() - kHeader - 8)
    throw std::invalid_argument(pre + "size mismatch: the header announces " + str(n) +
                                " payload bytes, the buffer holds " +
                                std::to_string(bytes.size() - kHeader - 8));
  const auto payload = bytes.subspan(kHeader, static_cast<size_t>(n));
  std::uint64_t sum = 0;
  for (int i = 0; i < 8; ++i)
    sum |= static_cast<std::uint64_t>(bytes[kHeader + static_cast<size_t>(n) + i]) << (8 * i);
  if (sum != checksum(payload))
    throw std::invalid_argument(pre + "checksum mismatch: the state is corrupted");

  Reader r{payload};
  OccupantState s;
  s.model_key = r.u64();
  s.time = r.f64();
  s.y.resize(r.count(8, "y"));
  for (double& x : s.y) x = r.f64();
  s.h_next = r.f64();
  s.resistance.joints.resize(r.count(8, "joint history"));
  for (auto& j : s.resistance.joints) {
    j.resize(r.count(16, "hysteresis"));
    for (auto& h : j) h = r.hyst();
  }
  s.restraints.restraints.resize(r.count(48, "restraint history"));
  for (auto& rr : s.restraints.restraints)
    for (auto& h : rr) h = r.hyst();
  s.sled_acc = r.channel();
  const size_t np = r.count(56, "port");
  if (np != static_cast<size_t>(kPortCount)) Reader::fail("port count " + std::to_string(np));
  for (auto& c : s.port_force) c = r.channel();
  auto doubles = [&](std::vector<double>& v, const char* what) {
    v.resize(r.count(8, what));
    for (double& x : v) x = r.f64();
  };
  s.environment.surfaces.resize(r.count(8, "contact surface"));
  for (auto& h : s.environment.surfaces) doubles(h.max_depth, "contact history");
  s.environment.belts.resize(r.count(16, "belt"));
  for (auto& b : s.environment.belts) {
    doubles(b.material, "belt material");
    doubles(b.max_strain, "belt strain history");
  }
  s.environment.internal.pairs.resize(r.count(8, "internal contact pair"));
  for (auto& h : s.environment.internal.pairs) doubles(h.max_depth, "internal contact history");
  s.thorax.elements.resize(r.count(16, "thorax history"));
  for (auto& h : s.thorax.elements) h = r.hyst();
  const std::uint64_t phase = r.u64();
  if (phase > 2) Reader::fail("posture phase " + str(phase));
  s.posture.phase = static_cast<forces::PosturePhase>(phase);
  s.posture.torque.resize(r.count(24, "posture torque"));
  for (auto& t : s.posture.torque)
    for (int i = 0; i < 3; ++i) t[i] = r.f64();
  s.posture.lock.resize(r.count(32, "posture lock"));
  for (auto& l : s.posture.lock)
    for (int i = 0; i < 4; ++i) l[i] = r.f64();
  doubles(s.posture.stiffness, "posture stiffness");
  s.posture.gravity.resize(r.count(24, "posture gravity torque"));
  for (auto& t : s.posture.gravity)
    for (int i = 0; i < 3; ++i) t[i] = r.f64();
  s.posture.g = r.f64();
  s.jacobian_base.resize(r.count(1, "jacobian base"));
  for (auto& b : s.jacobian_base) b = r.byte();
  if (r.left() != 0) Reader::fail(std::to_string(r.left()) + " trailing bytes");
  return s;
}

// ---------------------------------------------------------------------------------------------
// The ODE: y = [q; v], dy/dt = [dq/dt; aba(q, v, tau, a0)] with the occupant's loads.

namespace {

class OccupantOde : public OdeSystem {
 public:
  OccupantOde(const OccupantModel& m, const OccupantState& s) : m_(m), s_(s), data_(m.model()) {}

  int size() const override { return m_.state_size(); }

  // The loads at time t for the normalised configuration qn and velocity v: tau (nv, zeroed
  // here), data.f_ext (set here, after forward_kinematics(qn, v)); returns a0. Records the first
  // non-finite stage in `diagnosis`; returns false then.
  bool loads(double t, const VectorXd& qn, const VectorXd& v, const VectorXd& u, VectorXd& tau,
             Data& d, Vec3& a0, EnvironmentLoads* env_loads = nullptr) {
    forward_kinematics(m_.model(), d, qn, v);
    return loads_after_kinematics(t, qn, v, u, tau, d, a0, env_loads);
  }
  // loads() with forward_kinematics(qn, v) already in d (the caller's promise).
  bool loads_after_kinematics(double t, const VectorXd& qn, const VectorXd& v, const VectorXd& u,
                              VectorXd& tau, Data& d, Vec3& a0,
                              EnvironmentLoads* env_loads = nullptr) {
    const Model& m = m_.model();
    const auto on = [this](LoadGroup g) { return (groups & (1u << static_cast<int>(g))) != 0; };
    tau.setZero(m.nv);
    clear_external_forces(d);
    if (on(LoadGroup::JointResistance))
      m_.resistance().add_generalized_forces(qn, v, s_.resistance, tau);
    for (Eigen::Index i = 0; i < tau.size(); ++i)
      if (!std::isfinite(tau[i]))
        return note("joint resistance: non-finite generalized force at " +
                    body_label(m, body_of_index(m, i, false)));
    if (on(LoadGroup::Thorax)) m_.thorax().add_generalized_forces(qn, v, u, s_.thorax, tau);
    if (on(LoadGroup::Posture)) m_.posture().add_generalized_forces(m, d, qn, v, s_.posture, tau);
    for (Eigen::Index i = 0; i < tau.size(); ++i)
      if (!std::isfinite(tau[i]))
        return note("thorax: non-finite generalized force at " +
                    body_label(m, body_of_index(m, i, false)));
    if (on(LoadGroup::Restraints)) m_.restraints().add_forces(d, s_.restraints);
    for (int b = 0; b < m.nbodies; ++b)
      if (!d.f_ext[static_cast<size_t>(b)].vec().allFinite())
        return note("scapula restraints: non-finite force on " + body_label(m, b));
    for (int p = 0; p < kPortCount && on(LoadGroup::Ports); ++p) {
      const ForcePort& port = m_.ports()[static_cast<size_t>(p)];
      const Vec3 F = sled_to_model(input_at(s_.port_force[static_cast<size_t>(p)], t));
      if (!F.allFinite())
        return note("port forces: non-finite force at port '" + port.name + "' on " +
                    body_label(m, port.body));
      port.add_force(d, F);
    }
    const unsigned parts = (on(LoadGroup::Seat) ? Environment::kSurfaces : 0u) |
                           (on(LoadGroup::Belts) ? Environment::kBelts : 0u) |
                           (on(LoadGroup::BodyContact) ? Environment::kInternal : 0u);
    std::string what;
    if (!m_.environment().apply(d, s_.environment, env_loads, &what, parts)) return note(what);
    a0 = on(LoadGroup::Gravity) ? m_.base_acceleration(input_at(s_.sled_acc, t)) : Vec3::Zero();
    if (!a0.allFinite()) return note("sled acceleration: non-finite");
    return true;
  }

  void rhs(double t, const VectorXd& y, VectorXd& ydot) override {
    const Model& m = m_.model();
    q_ = y.head(m.nq);
    v_ = y.segment(m.nq, m.nv);
    u_ = y.tail(m_.thorax().aux_size());
    if (!y.allFinite()) {
      for (Eigen::Index i = 0; i < y.size(); ++i)
        if (!std::isfinite(y[i])) {
          note("state: " + state_label(m, i));
          break;
        }
      ydot.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    qn_ = q_;
    normalize_configuration(m, qn_);
    if (!accelerations(t, qn_, v_, u_, qdd_, udot_)) {
      ydot.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    configuration_rate(m, q_, v_, qdot_);
    ydot.head(m.nq) = qdot_;
    ydot.segment(m.nq, m.nv) = qdd_;
    ydot.tail(u_.size()) = udot_;
  }

  // The accelerations qdd (nv) and the thorax's Maxwell rates udot at the normalised
  // configuration qn, velocity v and Maxwell states u; false (and `diagnosis` set) when a load or
  // an acceleration is not finite.
  bool accelerations(double t, const VectorXd& qn, const VectorXd& v, const VectorXd& u,
                     VectorXd& qdd, VectorXd& udot) {
    const Model& m = m_.model();
    Vec3 a0 = Vec3::Zero();
    if (!loads(t, qn, v, u, tau_, data_, a0)) return false;
    // loads() ran forward_kinematics(qn, v) on data_ and changed only its external forces since.
    aba_after_kinematics(m, data_, tau_, a0);
    qdd = data_.qdd;
    for (Eigen::Index i = 0; i < qdd.size(); ++i)
      if (!std::isfinite(qdd[i])) {
        note("dynamics (aba): non-finite acceleration of " +
             body_label(m, body_of_index(m, i, false)));
        return false;
      }
    udot.resize(u.size());
    m_.thorax().aux_rates(qn, u, udot);
    return true;
  }

  void project(double, VectorXd& y) override {
    const Model& m = m_.model();
    q_ = y.head(m.nq);
    normalize_configuration(m, q_);
    y.head(m.nq) = q_;
  }

  std::string diagnosis;  // the first non-finite stage seen since the last clear
  unsigned groups = ~0u;  // the load groups applied (bit LoadGroup), all but for the audit

 private:
  bool note(const std::string& what) {
    if (diagnosis.empty()) diagnosis = what;
    return false;
  }
  const OccupantModel& m_;
  const OccupantState& s_;
  Data data_;
  VectorXd q_, qn_, v_, u_, udot_, tau_, qdot_, qdd_;
};

// The occupant's ODE as a mechanical system (hbm/sim/implicit.hpp): q (nq), v (nv) and the
// thorax's Maxwell states u, for the implicit relaxation and the linearisation.
class OccupantMechanics : public MechanicalSystem {
 public:
  OccupantMechanics(const OccupantModel& m, OccupantOde& ode) : m_(m), ode_(ode) {}
  int nq() const override { return m_.model().nq; }
  int nv() const override { return m_.model().nv; }
  int na() const override { return m_.thorax().aux_size(); }
  // A non-finite q or dq gives a non-finite out (rates() then refuses it), never a throw.
  void retract(const VectorXd& q, const VectorXd& dq, VectorXd& out) override {
    if (!q.allFinite() || !dq.allFinite()) {
      out.setConstant(m_.model().nq, std::numeric_limits<double>::quiet_NaN());
      return;
    }
    out = integrate_configuration(m_.model(), q, dq, 1.0);
    if (out.allFinite()) normalize_configuration(m_.model(), out);
  }
  bool rates(double t, const VectorXd& q, const VectorXd& v, const VectorXd& u, VectorXd& a,
             VectorXd& w) override {
    if (!q.allFinite() || !v.allFinite() || !u.allFinite()) {
      if (ode_.diagnosis.empty()) ode_.diagnosis = "state: a non-finite step (q, v or u)";
      return false;
    }
    return ode_.accelerations(t, q, v, u, a, w);
  }
  // Rotations are body-frame (q exp(dq), algorithms.cpp quat_integrate): d(dq)/dt = omega +
  // dq x omega / 2 to first order, for the spherical joints and the free joints' rotations.
  void tangent_rate(const VectorXd& dq, VectorXd& v) override {
    const Model& m = m_.model();
    for (int b = 0; b < m.nbodies; ++b) {
      const auto k = static_cast<size_t>(b);
      int iv = -1;
      if (m.joint_type[k] == JointType::Spherical) iv = m.v_index[k];
      if (m.joint_type[k] == JointType::Free) iv = m.v_index[k] + 3;
      if (iv < 0) continue;
      const Vec3 th = dq.segment<3>(iv), w = v.segment<3>(iv);
      v.segment<3>(iv) = w + 0.5 * th.cross(w);
    }
  }

 private:
  const OccupantModel& m_;
  OccupantOde& ode_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Simulation

namespace {
// The relaxation's Newton tolerances: rtol 3e-4, atol 3e-4 m/s (rad/s). The settled state moves
// by 0.03 mm at most from the one at 1e-5 (50M, NBDL set-up: head CG 0.06207 against
// 0.06209 m), in 8383 evaluations instead of 18290 (6 Jacobians instead of 21).
ImplicitEuler::Options relaxation_options() {
  ImplicitEuler::Options o;
  o.rtol = 3e-4;
  o.atol = 3e-4;
  return o;
}
}  // namespace

struct OccupantSimulation::Impl {
  Impl(const OccupantModel& m, const OccupantState& s)
      : ode(m, s),
        integ(ode, m.config().integrator),
        data(m.model()),
        mech(m, ode),
        euler(mech, relaxation_options()) {
    // Copies of ode for the Jacobians' columns on other threads (jacobian_threads()).
    for (int k = 1; k < jacobian_threads(); ++k) {
      helper_odes.push_back(std::make_unique<OccupantOde>(m, s));
      helper_mechs.push_back(std::make_unique<OccupantMechanics>(m, *helper_odes.back()));
      helpers.push_back(helper_mechs.back().get());
    }
    euler.set_helpers(helpers);
  }
  OccupantOde ode;
  Integrator integ;
  Data data;  // for the outputs and the history updates
  OccupantMechanics mech;
  std::vector<std::unique_ptr<OccupantOde>> helper_odes;         // as ode, for other threads
  std::vector<std::unique_ptr<OccupantMechanics>> helper_mechs;  // on helper_odes
  std::vector<MechanicalSystem*> helpers;                        // helper_mechs
  // The first non-finite stage seen by ode or a helper since clear_diagnosis().
  std::string diagnosis() const {
    if (!ode.diagnosis.empty()) return ode.diagnosis;
    for (const auto& h : helper_odes)
      if (!h->diagnosis.empty()) return h->diagnosis;
    return {};
  }
  void clear_diagnosis() {
    ode.diagnosis.clear();
    for (auto& h : helper_odes) h->diagnosis.clear();
  }
  // m, m/s: a body of the human this far from its start, or this fast, relative to the sled has
  // left the seat and the belts (in the 30-size NBDL sweep the head moves forward 0.21-0.25 m;
  // a held 100 g pulse, which the harness does not hold, passes 50 m/s at 51 ms).
  static constexpr double kEscapeDistance = 2.0;
  static constexpr double kEscapeSpeed = 50.0;
  std::vector<Vec3> p0;  // m, model frame: each body's origin at the initial configuration
  void check_bounds(const OccupantModel& om, double t_from, double t) {
    const Model& m = om.model();
    if (p0.empty()) {
      Data d0(m);
      forward_kinematics(m, d0, om.initial_configuration());
      p0 = d0.p_base;
    }
    for (int b = 0; b < om.human().model.nbodies; ++b) {
      const auto k = static_cast<size_t>(b);
      const double dist = (data.p_base[k] - p0[k]).norm();
      const double speed = point_velocity(data, b, Vec3::Zero()).norm();
      if (dist > kEscapeDistance || speed > kEscapeSpeed)
        throw OccupantError(
            "advance_to(" + str(t) + ") from t = " + str(t_from) + ": stage bounds: body " +
            m.body_name[k] + " is " + str(dist) + " m from where it started and moves at " +
            str(speed) + " m/s relative to the sled (limits " + str(kEscapeDistance) + " m, " +
            str(kEscapeSpeed) +
            " m/s): it has left the seat and the belts; the state stays at t = " + str(t_from));
    }
  }

  ImplicitEuler euler;                 // the seated start's relaxation
  Ros2 ros{mech};                      // integrator.method ros2
  std::vector<std::uint8_t> ros_base;  // the base state of ros's Jacobian (serialized)
  double ros_base_time = 0.0;          // s, that state's time
  Integrator::Stats ros_stats;         // ros2's work (steps, evaluations, rejected steps)

  // The state s moved to time t with y = [q; v; u] and the integrator's next step h_next, its
  // hysteresis histories updated at y (once per communication step, characteristic.hpp).
  // With `bounded`, throws OccupantError (s unchanged) if a body of the human has left the set-up:
  // more than kEscapeDistance from where it started or faster than kEscapeSpeed, both relative to
  // the sled (issue 24: a 100 g pulse threw the body 44 m through the harness, and the run went
  // on with fmi2OK).
  void commit(const OccupantModel& om, OccupantState& s, double t, const VectorXd& y, double h_next,
              bool bounded = false) {
    const Model& m = om.model();
    OccupantState next = s;
    next.time = t;
    next.y.assign(y.data(), y.data() + y.size());
    next.h_next = h_next;
    VectorXd q = y.head(m.nq);
    normalize_configuration(m, q);
    const VectorXd v = y.segment(m.nq, m.nv);
    forward_kinematics(m, data, q, v);
    if (bounded) check_bounds(om, s.time, t);
    om.thorax().update_history(q, next.thorax);
    om.restraints().update_history(data, next.restraints);
    om.resistance().update_history(q, next.resistance);
    om.environment().update(data, next.environment);
    s = std::move(next);
  }

  // The state s unpacked (q normalised) and the loads at it, in `data` (data.f_ext set). Throws
  // OccupantError "<stage>: <diagnosis>" if the loads are not finite.
  struct Evaluated {
    VectorXd q, v, u, tau;  // (nq), (nv) m/s rad/s, (thorax aux) m, (nv) N N m
    Vec3 a0;                // m/s^2, base acceleration, model frame
  };
  Evaluated evaluate(const Model& m, const OccupantState& s, const char* stage,
                     EnvironmentLoads* env_loads = nullptr) {
    Evaluated e;
    e.q = Eigen::Map<const VectorXd>(s.y.data(), m.nq);
    normalize_configuration(m, e.q);
    e.v = Eigen::Map<const VectorXd>(s.y.data() + m.nq, m.nv);
    e.u = Eigen::Map<const VectorXd>(s.y.data() + m.nq + m.nv,
                                     static_cast<Eigen::Index>(s.y.size()) - m.nq - m.nv);
    ode.diagnosis.clear();
    if (!ode.loads(s.time, e.q, e.v, e.u, e.tau, data, e.a0, env_loads))
      throw OccupantError(std::string(stage) + ": " + ode.diagnosis);
    return e;
  }
};

namespace {

// The cache of seated starts: the settled state at t = 0 and what the settling did, per seated
// start key (seated_start_key). Process-wide, guarded by a mutex, at most kEntries entries (the
// oldest dropped first). Its entries are deterministic functions of their key, so a hit gives
// what the settling would compute, bit for bit.
struct SeatedStart {
  OccupantState state;
  OccupantSimulation::SettleReport report;
};
class SeatedStartCache {
 public:
  static constexpr size_t kEntries = 32;
  std::optional<SeatedStart> find(std::uint64_t key) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& e : entries_)
      if (e.first == key) return e.second;
    return std::nullopt;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.clear();
  }
  void insert(std::uint64_t key, SeatedStart s) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& e : entries_)
      if (e.first == key) return;
    if (entries_.size() >= kEntries) entries_.pop_front();
    entries_.emplace_back(key, std::move(s));
  }

 private:
  std::mutex mutex_;
  std::deque<std::pair<std::uint64_t, SeatedStart>> entries_;
};
SeatedStartCache& seated_start_cache() {
  static SeatedStartCache cache;
  return cache;
}

// What the seated start depends on: the config (without the integrator's options when the
// implicit relaxation, which does not use them, computes it) and the model data's content.
std::uint64_t seated_start_key(const OccupantModel& om, std::uint64_t data_fingerprint) {
  OccupantConfig c = om.config();
  if (c.posture_maintenance.settle_method == SettleMethod::Implicit) c.integrator = {};
  Fnv1a f;
  f.u64(config_key(c));
  f.u64(data_fingerprint);
  return f.h;
}

}  // namespace

void clear_seated_start_cache() {
  seated_start_cache().clear();
}

std::string seated_start_file_name(std::uint64_t key) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, key >>= 4) s[static_cast<size_t>(i)] = kHex[key & 15u];
  return s + ".hbmseat";
}

namespace {

// Seated-start store files (see "SEATED-START STORES" in the header).
constexpr char kStoreMagic[8] = {'H', 'B', 'M', 'S', 'E', 'A', 'T', 'S'};
constexpr std::uint32_t kStoreVersion = 1;

std::vector<std::uint8_t> encode_seated_start(std::uint64_t key, const SeatedStart& s) {
  Writer p;
  const auto& r = s.report;
  p.f64(r.time);
  for (int i = 0; i < 3; ++i) p.f64(r.h_point_move[i]);
  p.f64(r.final_speed);
  p.u64(r.fastest.size());
  for (char ch : r.fastest) p.b.push_back(static_cast<std::uint8_t>(ch));
  p.u64(static_cast<std::uint64_t>(r.steps));
  p.u64(static_cast<std::uint64_t>(r.evaluations));
  p.u64(static_cast<std::uint64_t>(r.jacobians));
  const std::vector<std::uint8_t> state = s.state.serialize();
  p.u64(state.size());
  p.b.insert(p.b.end(), state.begin(), state.end());
  Writer out;
  out.b.assign(kStoreMagic, kStoreMagic + 8);
  out.u32(kStoreVersion);
  out.u64(key);
  out.u64(p.b.size());
  out.b.insert(out.b.end(), p.b.begin(), p.b.end());
  out.u64(checksum(p.b));
  return out.b;
}

// The inverse of encode_seated_start for `key`; throws std::invalid_argument naming what is
// wrong.
SeatedStart decode_seated_start(std::span<const std::uint8_t> bytes, std::uint64_t key) {
  constexpr size_t kHead = 8 + 4 + 8 + 8;
  if (bytes.size() < kHead + 8) throw std::invalid_argument("too short for a seated start");
  if (std::memcmp(bytes.data(), kStoreMagic, 8) != 0)
    throw std::invalid_argument("wrong magic: not a seated start (expected 'HBMSEATS')");
  Reader h{bytes.subspan(8), 0};
  const auto version =
      static_cast<std::uint32_t>(h.byte()) | static_cast<std::uint32_t>(h.byte()) << 8 |
      static_cast<std::uint32_t>(h.byte()) << 16 | static_cast<std::uint32_t>(h.byte()) << 24;
  if (version != kStoreVersion)
    throw std::invalid_argument("unsupported format version " + std::to_string(version) +
                                " (this build reads version " + std::to_string(kStoreVersion) +
                                ")");
  if (const std::uint64_t k = h.u64(); k != key)
    throw std::invalid_argument("the file holds the start of key " + seated_start_file_name(k));
  const std::uint64_t n = h.u64();
  if (n != bytes.size() - kHead - 8)
    throw std::invalid_argument("payload size " + std::to_string(n) + " does not match the file");
  const auto payload = bytes.subspan(kHead, static_cast<size_t>(n));
  Reader c{bytes.subspan(kHead + static_cast<size_t>(n)), 0};
  if (c.u64() != checksum(payload)) throw std::invalid_argument("checksum mismatch (corrupted)");
  Reader p{payload, 0};
  SeatedStart s;
  auto& r = s.report;
  r.time = p.f64();
  for (int i = 0; i < 3; ++i) r.h_point_move[i] = p.f64();
  r.final_speed = p.f64();
  const size_t name = p.count(1, "name");
  for (size_t i = 0; i < name; ++i) r.fastest.push_back(static_cast<char>(p.byte()));
  r.steps = static_cast<long>(p.u64());
  r.evaluations = static_cast<long>(p.u64());
  r.jacobians = static_cast<long>(p.u64());
  const size_t m = p.count(1, "state");
  s.state = OccupantState::deserialize(payload.subspan(p.pos, m));
  if (p.pos + m != payload.size()) throw std::invalid_argument("trailing bytes after the state");
  if (!std::isfinite(r.time) || !r.h_point_move.allFinite() || !std::isfinite(r.final_speed))
    throw std::invalid_argument("non-finite settling report");
  return s;
}

std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  if (!in) throw std::invalid_argument("cannot be read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

namespace {
struct ModelCache {
  std::mutex mutex;
  std::deque<std::pair<std::uint64_t, std::shared_ptr<const OccupantModel>>> entries;
};
ModelCache& model_cache() {
  static ModelCache cache;
  return cache;
}
}  // namespace

std::shared_ptr<const OccupantModel> shared_occupant_model(
    const OccupantConfig& config, std::shared_ptr<const body::ModelData> data) {
  if (!data) data = body::default_model_data();
  Fnv1a f;
  f.u64(config_key(config));
  f.u64(data->fingerprint);
  ModelCache& c = model_cache();
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    for (const auto& e : c.entries)
      if (e.first == f.h) return e.second;
  }
  auto model = std::make_shared<const OccupantModel>(config, std::move(data));  // may throw
  std::lock_guard<std::mutex> lock(c.mutex);
  for (const auto& e : c.entries)
    if (e.first == f.h) return e.second;
  if (c.entries.size() >= kModelCacheEntries) c.entries.pop_front();
  c.entries.emplace_back(f.h, model);
  return model;
}

void clear_model_cache() {
  ModelCache& c = model_cache();
  std::lock_guard<std::mutex> lock(c.mutex);
  c.entries.clear();
}

OccupantSimulation::OccupantSimulation(std::shared_ptr<const OccupantModel> model,
                                       const SeatedStartOptions& options)
    : model_(std::move(model)) {
  if (!model_) throw std::invalid_argument("OccupantSimulation: null model");
  state_ = model_->initial_state();
  impl_ = std::make_unique<Impl>(*model_, state_);
  if (state_.posture.phase != forces::PosturePhase::Locked) return;
  const std::uint64_t key = sim::seated_start_key(*model_, model_->data_fingerprint());
  seated_start_key_ = key;
  const auto take = [&](SeatedStart&& s, const std::string& file) {
    state_ = std::move(s.state);
    state_.model_key = model_->key();
    state_.h_next = model_->config().integrator.initial_step;
    settle_ = std::move(s.report);
    settle_.cached = true;
    settle_.file = file;
  };
  std::string notes;
  if (options.reuse) {
    if (auto hit = seated_start_cache().find(key)) {
      take(std::move(*hit), "");
      return;
    }
    std::vector<std::filesystem::path> stores = options.read;
    stores.push_back(model_->data().root / "seated_starts");
    for (const auto& dir : stores) {
      const std::filesystem::path f = dir / seated_start_file_name(key);
      std::error_code ec;
      if (dir.empty() || !std::filesystem::is_regular_file(f, ec)) continue;
      try {
        SeatedStart s = decode_seated_start(read_file_bytes(f), key);
        s.state.model_key = model_->key();
        s.state.h_next = model_->config().integrator.initial_step;
        check_state(s.state, "");
        if (s.state.posture.phase != forces::PosturePhase::Active || s.state.time != 0.0)
          throw std::invalid_argument("not a settled start at t = 0");
        seated_start_cache().insert(key, s);
        take(std::move(s), f.string());
        return;
      } catch (const std::exception& e) {
        notes += (notes.empty() ? "" : "; ") + f.string() + " passed over: " + e.what();
      }
    }
  }
  settle();
  settle_.store_note = notes;
  seated_start_cache().insert(key, {state_, settle_});
  if (!options.write.empty()) {
    const std::filesystem::path f = options.write / seated_start_file_name(key);
    std::error_code ec;
    std::filesystem::create_directories(options.write, ec);
    const std::vector<std::uint8_t> bytes = encode_seated_start(key, {state_, settle_});
    std::ofstream out(f, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    if (!out)
      settle_.store_note +=
          (settle_.store_note.empty() ? "" : "; ") + f.string() + " could not be written";
    else
      settle_.written = f.string();
  }
}

// The relaxation's largest backward Euler step (s). The settled state converges to the explicit
// integration's as the step shrinks (50M, NBDL set-up, head CG: 1.0 mm off at 5 ms, 0.6 mm at
// 2.5 ms, 0.25 mm at 1.25 ms, 0.22 mm at 1 ms, 0.17 mm at 0.625 ms; Newton tolerances 1e-5),
// and 1 ms took the fewest evaluations (18290 at those tolerances: Newton converges in fewer
// iterations and keeps its Jacobian longer than with larger steps).
constexpr double kRelaxationStep = 1e-3;

void OccupantSimulation::relax_to(double t_end) {
  // Backward Euler from time() to t_end: one step where Newton converges, halved steps where it
  // does not (a contact that closes within the step), growing back after each success.
  const Model& m = model_->model();
  const int na = model_->thorax().aux_size();
  MechanicalState x;
  x.q = Eigen::Map<const VectorXd>(state_.y.data(), m.nq);
  normalize_configuration(m, x.q);
  x.v = Eigen::Map<const VectorXd>(state_.y.data() + m.nq, m.nv);
  x.u = Eigen::Map<const VectorXd>(state_.y.data() + m.nq + m.nv, na);
  const double t0 = state_.time;
  const double hmax = std::min(t_end - t0, kRelaxationStep);
  double t = t0, h = hmax;
  constexpr double kMinStep = 1e-7;  // s
  impl_->clear_diagnosis();
  while (t < t_end) {
    const double hh = std::min(h, t_end - t);
    if (impl_->euler.step(t, hh, x)) {
      t = t_end - t <= hh * (1.0 + 1e-12) ? t_end : t + hh;
      h = std::min(2.0 * hh, hmax);
    } else {
      h = 0.5 * hh;
      if (h < kMinStep)
        throw OccupantError(
            "relaxation from t = " + str(t) +
            " s: backward Euler did not converge at steps down to " + str(kMinStep) + " s" +
            (impl_->diagnosis().empty() ? std::string()
                                        : "; first non-finite value: " + impl_->diagnosis()));
    }
  }
  VectorXd y(model_->state_size());
  y << x.q, x.v, x.u;
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      throw OccupantError("relaxation to t = " + str(t_end) + ": " + state_label(m, i));
  impl_->commit(*model_, state_, t_end, y, state_.h_next);
}

void OccupantSimulation::settle() {
  // The static simulation with the actuated joints locked (forces/posture.hpp), gravity on and
  // nothing else, until config().posture_maintenance.settle_time; then the locks' torques at
  // the final configuration (at rest) become the actuators' held torques, and the clock and the
  // velocities restart from zero.
  const OccupantModel& om = *model_;
  const Model& m = om.model();
  const auto pos = [&](const OccupantState& s) {
    Eigen::VectorXd q = Eigen::Map<const VectorXd>(s.y.data(), m.nq);
    normalize_configuration(m, q);
    forward_kinematics(m, impl_->data, q);
    return point_position(impl_->data, om.pelvis(), om.h_point());
  };
  const Vec3 h0 = pos(state_);
  const double T = om.config().posture_maintenance.settle_time;
  const bool implicit = om.config().posture_maintenance.settle_method == SettleMethod::Implicit;
  const double step = 0.005;  // s, the histories' update interval while settling
  try {
    // Kinetic damping (dynamic relaxation; Cundall 1976, Underwood 1983): whenever the kinetic
    // energy has passed a peak, every velocity is set to zero. The motion towards rest is kept,
    // the oscillation about it removed, so slow modes (the free arms swinging from the shoulders)
    // come to rest within the settling time without a damping that would slow their approach.
    double ke_prev = 0.0;
    for (int i = 1; i * step < T + 0.5 * step; ++i) {
      if (implicit)
        relax_to(std::min(T, i * step));
      else
        advance_to(std::min(T, i * step));
      Eigen::VectorXd q = Eigen::Map<const VectorXd>(state_.y.data(), m.nq);
      normalize_configuration(m, q);
      const Eigen::VectorXd v = Eigen::Map<const VectorXd>(state_.y.data() + m.nq, m.nv);
      forward_kinematics(m, impl_->data, q, v);
      double ke = kinetic_energy(m, impl_->data);
      if (ke < ke_prev) {
        std::fill_n(state_.y.begin() + m.nq, m.nv, 0.0);
        ke = 0.0;
      }
      ke_prev = ke;
    }
  } catch (const OccupantError& e) {
    throw OccupantError(std::string("posture maintenance: settling failed: ") + e.what());
  }
  Eigen::VectorXd q = Eigen::Map<const VectorXd>(state_.y.data(), m.nq);
  normalize_configuration(m, q);
  const Eigen::VectorXd v = Eigen::Map<const VectorXd>(state_.y.data() + m.nq, m.nv);
  forward_kinematics(m, impl_->data, q, v);
  double speed = 0.0;
  for (int b = 0; b < m.nbodies; ++b) {
    const double sp = point_velocity(impl_->data, b, Vec3::Zero()).norm();
    if (sp > speed) speed = sp, settle_.fastest = m.body_name[static_cast<size_t>(b)];
  }
  settle_.time = T;
  settle_.h_point_move = model_to_sled(pos(state_) - h0);
  settle_.final_speed = speed;
  const auto& es = impl_->euler.stats();
  settle_.steps = implicit ? es.steps : stats().steps;
  settle_.evaluations = implicit ? es.evaluations : stats().rhs_evals;
  settle_.jacobians = implicit ? es.jacobians : 0;
  om.posture().activate(m, q, om.config().gravity, state_.posture,
                        om.config().posture_maintenance.follow_gravity);
  if (om.config().environment.belts.snug) {
    // The belts taken in to the settled body (BeltConfig::snug): each segment at most as long as
    // the fit at the settled geometry makes it (forward_kinematics at q above).
    const auto& belts = om.environment().belts();
    for (size_t i = 0; i < belts.size(); ++i) {
      const contact::BeltState fit = belts[i].initial_state(impl_->data);
      contact::BeltState& s = state_.environment.belts[i];
      for (size_t k = 0; k < s.material.size(); ++k)
        if (fit.material[k] < s.material[k]) {
          s.material[k] = fit.material[k];
          s.max_strain[k] = fit.max_strain[k];
        }
    }
  }
  for (int i = 0; i < m.nv; ++i) state_.y[static_cast<size_t>(m.nq + i)] = 0.0;
  for (int i = 0; i < m.nq; ++i) state_.y[static_cast<size_t>(i)] = q[i];
  state_.time = 0.0;
  state_.h_next = om.config().integrator.initial_step;
  state_.jacobian_base.clear();  // a ros2 settling's Jacobian is of the locked body, not this one
  state_.sled_acc.t_set = 0.0;
  for (auto& c : state_.port_force) c.t_set = 0.0;
}

std::vector<LinearMode> OccupantSimulation::modes(int count, bool undamped) {
  const Model& m = model_->model();
  const int nv = m.nv, na = model_->thorax().aux_size(), n = 2 * nv + na;
  MechanicalState x;
  x.q = Eigen::Map<const VectorXd>(state_.y.data(), m.nq);
  normalize_configuration(m, x.q);
  x.v = Eigen::Map<const VectorXd>(state_.y.data() + m.nq, nv);
  x.u = Eigen::Map<const VectorXd>(state_.y.data() + m.nq + nv, na);
  OccupantOde& ode = impl_->ode;
  impl_->clear_diagnosis();
  const auto linearise = [&](unsigned groups, Eigen::MatrixXd& J) {
    ode.groups = groups;
    for (auto& h : impl_->helper_odes) h->groups = groups;
    const bool ok = jacobian(impl_->mech, impl_->helpers, state_.time, x, J);
    ode.groups = ~0u;
    for (auto& h : impl_->helper_odes) h->groups = ~0u;
    if (!ok) throw OccupantError("modes: the loads are not finite: " + impl_->diagnosis());
  };
  Eigen::MatrixXd J;
  linearise(~0u, J);
  // The first-order system z = (dq, v, u): dz/dt = A z.
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  A.block(0, nv, nv, nv).setIdentity();
  A.bottomRows(nv + na) = J;
  std::vector<Eigen::MatrixXd> Jg(kLoadGroupCount);
  for (int g = 0; g < kLoadGroupCount; ++g) linearise(1u << g, Jg[static_cast<size_t>(g)]);
  if (undamped) {
    A.bottomRightCorner(nv + na, nv + na).setZero();
    for (auto& j : Jg) j.rightCols(nv + na).setZero();
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A);
  if (es.info() != Eigen::Success) throw OccupantError("modes: the eigensolver failed");
  // The mass matrix's diagonal: a coordinate's share of a mode's kinetic energy.
  Data d(m);
  const Eigen::VectorXd Md = crba(m, d, x.q).diagonal();
  std::vector<int> order;
  for (int i = 0; i < n; ++i)
    if (es.eigenvalues()[i].imag() >= 0.0) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return std::abs(es.eigenvalues()[a]) > std::abs(es.eigenvalues()[b]);
  });
  const char* free_axes[6] = {"tx", "ty", "tz", "rx", "ry", "rz"};
  const char* rot_axes[3] = {"rx", "ry", "rz"};
  std::vector<LinearMode> out;
  for (int i : order) {
    if (static_cast<int>(out.size()) >= count) break;
    const std::complex<double> lambda = es.eigenvalues()[i];
    const Eigen::VectorXcd z = es.eigenvectors().col(i);
    LinearMode md;
    md.re = lambda.real();
    md.im = lambda.imag();
    md.magnitude = std::abs(lambda);
    md.frequency = md.magnitude / (2.0 * std::numbers::pi);
    md.damping_ratio = md.magnitude > 0.0 ? -md.re / md.magnitude : 0.0;
    // Kinetic energy by coordinate: M_jj |v_j|^2 (v the mode's velocity part); a mode that
    // lives in the auxiliary states has (almost) none.
    double ke = 0.0, best = -1.0, aux = 0.0;
    int jbest = 0;
    for (int j = 0; j < nv; ++j) {
      const double e = Md[j] * std::norm(z[nv + j]);
      ke += e;
      if (e > best) best = e, jbest = j;
    }
    for (int j = 0; j < na; ++j) aux += std::norm(z[2 * nv + j]);
    if (ke <= 1e-12 * aux) {
      int ab = 0;
      for (int j = 1; j < na; ++j)
        if (std::norm(z[2 * nv + j]) > std::norm(z[2 * nv + ab])) ab = j;
      md.coordinate = "thorax Maxwell " + std::to_string(ab);
      md.body = "thorax";
      md.coordinate_share = std::norm(z[2 * nv + ab]) / aux;
    } else {
      const int b = body_of_index(m, jbest, false);
      const auto k = static_cast<size_t>(b);
      const int local = jbest - m.v_index[k];
      const JointType jt = m.joint_type[k];
      md.coordinate = m.joint_name[k] + " " +
                      (jt == JointType::Free        ? free_axes[local]
                       : jt == JointType::Spherical ? rot_axes[local]
                                                    : "x");
      md.body = m.body_name[k];
      md.coordinate_share = best / ke;
    }
    double total = 0.0, top = -1.0;
    for (int g = 0; g < kLoadGroupCount; ++g) {
      const double c =
          (Jg[static_cast<size_t>(g)].topRows(nv).cast<std::complex<double>>() * z).norm();
      total += c;
      if (c > top) top = c, md.group = static_cast<LoadGroup>(g);
    }
    md.group_share = total > 0.0 ? top / total : 0.0;
    out.push_back(std::move(md));
  }
  return out;
}

OccupantSimulation::~OccupantSimulation() = default;

void OccupantSimulation::set_sled_acceleration(const Vec3& acc, const Vec3& rate) {
  if (!acc.allFinite() || !rate.allFinite())
    throw std::invalid_argument("sled.acc: not finite (value " + vec_str(acc) + ", derivative " +
                                vec_str(rate) + ")");
  state_.sled_acc = {to_array(acc), to_array(rate), state_.time};
}

void OccupantSimulation::set_port_force(int port, const Vec3& force, const Vec3& rate) {
  const std::string name(port_name(port));
  if (!force.allFinite() || !rate.allFinite())
    throw std::invalid_argument("port." + name + ".force: not finite (value " + vec_str(force) +
                                ", derivative " + vec_str(rate) + ")");
  state_.port_force[static_cast<size_t>(port)] = {to_array(force), to_array(rate), state_.time};
}

void OccupantSimulation::set_port_force(std::string_view port, const Vec3& force,
                                        const Vec3& rate) {
  set_port_force(port_index(port), force, rate);
}

void OccupantSimulation::advance_to(double t_end) {
  if (!std::isfinite(t_end) || t_end < state_.time)
    throw std::invalid_argument("advance_to: t_end = " + str(t_end) +
                                " must be finite and >= time() = " + str(state_.time));
  if (t_end == state_.time) return;
  if (model_->config().integrator.method == Method::Ros2) {
    advance_ros2(t_end);
    return;
  }
  const Model& m = model_->model();
  IntegratorState is;
  is.t = state_.time;
  is.y = Eigen::Map<const VectorXd>(state_.y.data(), static_cast<Eigen::Index>(state_.y.size()));
  is.h_next = state_.h_next;
  impl_->integ.restore(is);
  impl_->ode.diagnosis.clear();
  const std::string at = "advance_to(" + str(t_end) + ") from t = " + str(state_.time) + ": ";
  try {
    impl_->integ.advance_to(t_end);
  } catch (const IntegratorError& e) {
    std::string msg = at + "stage integrator: " + e.what();
    if (!impl_->ode.diagnosis.empty()) msg += "; first non-finite value: " + impl_->ode.diagnosis;
    throw OccupantError(msg + "; the state stays at t = " + str(state_.time));
  }
  const VectorXd& y = impl_->integ.state();
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      throw OccupantError(at + "stage state check: " + state_label(m, i) +
                          "; the state stays at t = " + str(state_.time));
  impl_->commit(*model_, state_, impl_->integ.time(), y, impl_->integ.next_step(), true);
}

void OccupantSimulation::restore(const OccupantState& s) {
  check_state(s, "OccupantSimulation::restore: ");
  if (!s.jacobian_base.empty()) {
    OccupantState base;
    try {
      base = OccupantState::deserialize(s.jacobian_base);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("OccupantSimulation::restore: jacobian base: ") +
                                  e.what());
    }
    if (!base.jacobian_base.empty())
      throw std::invalid_argument(
          "OccupantSimulation::restore: jacobian base: a base state has no base of its own");
    check_state(base, "OccupantSimulation::restore: jacobian base: ");
  }
  state_ = s;
}

void OccupantSimulation::check_state(const OccupantState& s, const std::string& pre) const {
  const Model& m = model_->model();
  if (s.model_key != model_->key())
    throw std::invalid_argument(pre + "the state belongs to another model (key " +
                                str(s.model_key) + ", this model " + str(model_->key()) + ")");
  if (s.y.size() != static_cast<size_t>(model_->state_size()))
    throw std::invalid_argument(pre + "y has " + std::to_string(s.y.size()) + " values, expected " +
                                std::to_string(model_->state_size()));
  if (s.thorax.elements.size() != static_cast<size_t>(model_->thorax().size()))
    throw std::invalid_argument(pre + "thorax history does not match");
  const auto np = static_cast<size_t>(model_->posture().size());
  if (s.posture.phase != forces::PosturePhase::Off &&
      (s.posture.torque.size() != np || s.posture.lock.size() != np ||
       (!s.posture.gravity.empty() && s.posture.gravity.size() != np)))
    throw std::invalid_argument(pre + "posture maintenance state does not match");
  if ((s.posture.phase == forces::PosturePhase::Off) != (np == 0))
    throw std::invalid_argument(pre + "posture maintenance phase does not match the model");
  const auto r0 = model_->resistance().initial_state();
  bool shape = s.resistance.joints.size() == r0.joints.size();
  for (size_t i = 0; shape && i < r0.joints.size(); ++i)
    shape = s.resistance.joints[i].size() == r0.joints[i].size();
  if (!shape) throw std::invalid_argument(pre + "joint-resistance history does not match");
  if (s.restraints.restraints.size() != static_cast<size_t>(model_->restraints().size()))
    throw std::invalid_argument(pre + "restraint history does not match");
  {
    Data d0(m);
    forward_kinematics(m, d0, model_->initial_configuration());
    const EnvironmentState e0 = model_->environment().initial_state(d0);
    bool same = s.environment.surfaces.size() == e0.surfaces.size() &&
                s.environment.belts.size() == e0.belts.size() &&
                s.environment.internal.pairs.size() == e0.internal.pairs.size();
    for (size_t i = 0; same && i < e0.surfaces.size(); ++i)
      same = s.environment.surfaces[i].max_depth.size() == e0.surfaces[i].max_depth.size();
    for (size_t i = 0; same && i < e0.belts.size(); ++i)
      same = s.environment.belts[i].material.size() == e0.belts[i].material.size() &&
             s.environment.belts[i].max_strain.size() == e0.belts[i].max_strain.size();
    for (size_t i = 0; same && i < e0.internal.pairs.size(); ++i)
      same =
          s.environment.internal.pairs[i].max_depth.size() == e0.internal.pairs[i].max_depth.size();
    if (!same) throw std::invalid_argument(pre + "environment history does not match");
    auto all_finite = [](const std::vector<double>& v) {
      return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    };
    bool fin = true;
    for (const auto& h : s.environment.surfaces) fin = fin && all_finite(h.max_depth);
    for (const auto& b : s.environment.belts)
      fin = fin && all_finite(b.material) && all_finite(b.max_strain);
    for (const auto& h : s.environment.internal.pairs) fin = fin && all_finite(h.max_depth);
    if (!fin) throw std::invalid_argument(pre + "non-finite environment history");
  }
  auto finite = [](double x) { return std::isfinite(x); };
  bool ok = std::isfinite(s.time) && std::isfinite(s.h_next) && s.h_next >= 0.0 &&
            std::all_of(s.y.begin(), s.y.end(), finite);
  auto ch = [&](const InputChannel& c) {
    ok = ok && std::all_of(c.value.begin(), c.value.end(), finite) &&
         std::all_of(c.rate.begin(), c.rate.end(), finite) && std::isfinite(c.t_set);
  };
  ch(s.sled_acc);
  for (const auto& c : s.port_force) ch(c);
  if (!ok) throw std::invalid_argument(pre + "non-finite value (time, y, h_next or an input)");
  // Inside physical ranges (issue 24: a state corrupted with valid checksums was accepted): no
  // coordinate, speed or Maxwell state beyond kStateBound (m, rad, m/s, rad/s), no time beyond
  // 1e9 s, a step of at most 1 s, histories (largest deflections, m or rad) finite and >= 0 and
  // within the same bound, posture torques and stiffnesses finite.
  constexpr double kStateBound = 1e4;
  for (size_t i = 0; i < s.y.size(); ++i)
    if (std::abs(s.y[i]) > kStateBound)
      throw std::invalid_argument(pre + "y[" + std::to_string(i) + "] = " + str(s.y[i]) +
                                  " is outside the physical range +-" + str(kStateBound));
  if (std::abs(s.time) > 1e9 || s.h_next > 1.0)
    throw std::invalid_argument(pre + "time " + str(s.time) + " s or next step " + str(s.h_next) +
                                " s out of range (|time| <= 1e9 s, step <= 1 s)");
  const auto history = [&](const forces::HysteresisState& h, const char* what) {
    for (double x : {h.max_pos, h.max_neg})
      if (!(x >= 0.0 && x <= kStateBound))
        throw std::invalid_argument(pre + what + " history value " + str(x) + " is not in [0, " +
                                    str(kStateBound) + "]");
  };
  for (const auto& j : s.resistance.joints)
    for (const auto& h : j) history(h, "joint-resistance");
  for (const auto& r : s.restraints.restraints)
    for (const auto& h : r) history(h, "restraint");
  for (const auto& h : s.thorax.elements) history(h, "thorax");
  const auto depths = [&](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!(std::abs(x) <= kStateBound))
        throw std::invalid_argument(pre + what + " history value " + str(x) + " out of range");
  };
  for (const auto& h : s.environment.surfaces) depths(h.max_depth, "contact");
  for (const auto& b : s.environment.belts) {
    depths(b.material, "belt material");
    depths(b.max_strain, "belt strain");
  }
  for (const auto& h : s.environment.internal.pairs) depths(h.max_depth, "internal contact");
  bool posture_ok = std::isfinite(s.posture.g);
  for (const auto& t : s.posture.torque) posture_ok = posture_ok && t.allFinite();
  for (const auto& l : s.posture.lock) posture_ok = posture_ok && l.allFinite();
  for (const auto& t : s.posture.gravity) posture_ok = posture_ok && t.allFinite();
  for (double k : s.posture.stiffness) posture_ok = posture_ok && std::isfinite(k);
  if (!posture_ok) throw std::invalid_argument(pre + "non-finite posture maintenance state");
  VectorXd q = Eigen::Map<const VectorXd>(s.y.data(), m.nq);
  check_configuration(m, q);
}

Integrator::Stats OccupantSimulation::stats() const {
  Integrator::Stats s = impl_->integ.stats();
  s.steps += impl_->ros_stats.steps;
  s.rhs_evals += impl_->ros_stats.rhs_evals + impl_->ros.evaluations();
  s.failed_steps += impl_->ros_stats.failed_steps;
  s.jacobians += impl_->ros_stats.jacobians;
  s.factorizations += impl_->ros.factorizations();
  return s;
}

// ros2's Jacobian: rebuilt when it is older than this (s of simulated time) at a step's start,
// and after a rejected step (a W-method is second order with any Jacobian, but its stability
// needs one close to the system's).
// ros2's Jacobian (the base state is saved with the state, so that a restore continues with the
// same one): rebuilt after a rejected step when it is older than kRosRejectAge (s of simulated
// time), and at a step's start when older than kRosJacobianAge. A W-method is second order with
// any Jacobian, but its stability needs one close to the system's: the Hill curve's slope, the
// friction and the contacts change within milliseconds of a crash. Measured on the NBDL case
// (rtol = atol = 1e-3, before the default became 3e-4): rebuilding after every rejection took 87790
// evaluations (5.3 s), after rejections with a Jacobian older than 5 ms 27916 (1.9 s), older than
// 10 ms 22714 (1.7 s) with 6779 steps instead of 5283; the age limit matters little beyond 0.03 s
// (rejections rebuild it sooner). Again with the filtered error estimate (Ros2) and the default
// tolerances (3e-4), evaluations (the smallest of the 11 channels' R against the reference):
// reject age 2 ms 38386 (0.937), 5 ms 25578 (0.967), 10 ms 21966 (0.926), 20 ms 19368 (0.976),
// 30 ms 23196 (0.946), 50 ms 21738 (0.914); with 20 ms, an age limit of 50 ms or 100 ms gave the
// same run. The step count is not monotonic in the age: a staler Jacobian trades its cost for
// steps that its weaker stability limits. The smallest R is T1's vertical acceleration, whose
// high-frequency part differs from run to run.
constexpr double kRosRejectAge = 0.02;
constexpr double kRosJacobianAge = 0.05;

void OccupantSimulation::advance_ros2(double t_end) {
  const Model& m = model_->model();
  const IntegratorOptions& opt = model_->config().integrator;
  const int nv = m.nv, na = model_->thorax().aux_size();
  Impl& p = *impl_;
  const std::string at = "advance_to(" + str(t_end) + ") from t = " + str(state_.time) + ": ";
  const auto unpack = [&](const OccupantState& s) {
    MechanicalState x;
    x.q = Eigen::Map<const VectorXd>(s.y.data(), m.nq);
    normalize_configuration(m, x.q);
    x.v = Eigen::Map<const VectorXd>(s.y.data() + m.nq, nv);
    x.u = Eigen::Map<const VectorXd>(s.y.data() + m.nq + nv, na);
    return x;
  };
  const auto pack = [&](const MechanicalState& x) {
    VectorXd y(model_->state_size());
    y << x.q, x.v, x.u;
    return y;
  };
  // The Jacobian at a base state: the loads of that state (its histories and inputs).
  const auto build = [&](const OccupantState& base) {
    OccupantOde ode(*model_, base);
    OccupantMechanics mech(*model_, ode);
    std::vector<std::unique_ptr<OccupantOde>> odes;  // copies for the other threads
    std::vector<std::unique_ptr<OccupantMechanics>> mechs;
    std::vector<MechanicalSystem*> helpers;
    for (int k = 1; k < jacobian_threads(); ++k) {
      odes.push_back(std::make_unique<OccupantOde>(*model_, base));
      mechs.push_back(std::make_unique<OccupantMechanics>(*model_, *odes.back()));
      helpers.push_back(mechs.back().get());
    }
    Eigen::MatrixXd J;
    if (!jacobian(mech, helpers, base.time, unpack(base), J))
      throw OccupantError(at + "stage integrator: ros2 Jacobian at t = " + str(base.time) + ": " +
                          [&] {
                            for (const auto& o : odes)
                              if (ode.diagnosis.empty()) ode.diagnosis = o->diagnosis;
                            return ode.diagnosis;
                          }() +
                          "; the state stays at t = " + str(state_.time));
    p.ros.set_jacobian(J);
    p.ros_base = base.serialize();
    p.ros_base_time = base.time;
    p.ros_stats.rhs_evals += 2 * nv + na + 1;
    ++p.ros_stats.jacobians;
  };
  OccupantState work = state_;  // the histories and inputs of this advance_to
  work.jacobian_base.clear();
  MechanicalState x = unpack(state_);
  double t = state_.time;
  double base_time = t;
  const auto rebuild_here = [&] {
    work.time = t;
    const VectorXd y = pack(x);
    work.y.assign(y.data(), y.data() + y.size());
    build(work);
    base_time = t;
  };
  if (state_.jacobian_base.empty()) {
    rebuild_here();
  } else {
    if (!p.ros.has_jacobian() || p.ros_base != state_.jacobian_base)
      build(OccupantState::deserialize(state_.jacobian_base));  // after a restore or a reset
    base_time = p.ros_base_time;
  }
  // Steps of span / 2^k (span = t_end - t at the start): the sizes repeat from one
  // communication step to the next, and so do their factorisations (Ros2 keeps them per size).
  // A rejected step halves (k + 1); a step that could be twice as large doubles it when the time
  // reached is a multiple of the larger step (k - 1, at most once per step).
  const double span = t_end - t;
  const double t0 = t;
  double h_want = state_.h_next > 0.0      ? state_.h_next
                  : opt.initial_step > 0.0 ? opt.initial_step
                                           : 1e-4;
  if (opt.max_step > 0.0) h_want = std::min(h_want, opt.max_step);
  int k = 0;
  while (k < 60 && span / std::ldexp(1.0, k) > h_want * (1.0 + 1e-12)) ++k;
  const int kmin = [&] {
    int kk = 0;
    while (opt.max_step > 0.0 && kk < 60 &&
           span / std::ldexp(1.0, kk) > opt.max_step * (1.0 + 1e-12))
      ++kk;
    return kk;
  }();
  std::uint64_t done = 0;       // steps of size span / 2^k taken at level k since t0
  bool fresh = base_time == t;  // the Jacobian was built at the current step's start
  long steps = 0;
  MechanicalState out;
  p.ode.diagnosis.clear();
  double hh = span;
  while (t < t_end) {
    if (++steps > opt.max_num_steps)
      throw OccupantError(at + "stage integrator: ros2 took " + std::to_string(opt.max_num_steps) +
                          " steps (integrator max_num_steps) and reached t = " + str(t) +
                          " s; the state stays at t = " + str(state_.time));
    if (!fresh && t - base_time > kRosJacobianAge) {
      rebuild_here();
      fresh = true;
    }
    hh = span / std::ldexp(1.0, k);
    const std::uint64_t total = std::uint64_t{1} << k;  // steps of this size in span
    double err = 0.0;
    const bool ok = p.ros.step(t, hh, x, out, opt.rtol, opt.atol, err);
    if (!ok || err > 1.0) {
      ++p.ros_stats.failed_steps;
      if (k >= 60 || hh < 1e-12)
        throw OccupantError(
            at + "stage integrator: ros2 step size " + str(hh) + " s at t = " + str(t) +
            (p.ode.diagnosis.empty() ? std::string()
                                     : "; first non-finite value: " + p.ode.diagnosis) +
            "; the state stays at t = " + str(state_.time));
      ++k;
      done *= 2;
      if (!fresh && t - base_time > kRosRejectAge) {
        rebuild_here();
        fresh = true;
      }
      continue;
    }
    ++done;
    t = done == total ? t_end
                      : t0 + span * (static_cast<double>(done) / static_cast<double>(total));
    x = out;
    fresh = false;
    ++p.ros_stats.steps;
    const double fac = 0.9 / std::sqrt(std::max(err, 1e-12));
    if (fac >= 2.0 && k > kmin && done % 2 == 0) {
      --k;
      done /= 2;
    }
  }
  const double h = span / std::ldexp(1.0, k);
  const VectorXd y = pack(x);
  for (Eigen::Index i = 0; i < y.size(); ++i)
    if (!std::isfinite(y[i]))
      throw OccupantError(at + "stage state check: " + state_label(m, i) +
                          "; the state stays at t = " + str(state_.time));
  p.commit(*model_, state_, t_end, y, h, true);
  state_.jacobian_base = p.ros_base;
}

namespace {

LoadCell load_cell(const OccupantModel& om, const Data& d, int body) {
  const Force& f = d.f[static_cast<size_t>(body)];
  const Mat3& L = om.local_frame(body);
  return {L * f.lin, L * f.ang};
}

void check(const Vec3& v, const char* what) {
  if (!v.allFinite()) throw OccupantError(std::string("outputs: non-finite ") + what);
}
void check(const LoadCell& c, const char* what) {
  check(c.force, what);
  check(c.moment, what);
}

}  // namespace

namespace {

// The region of body b (BodyRegion), by its name.
BodyRegion body_region(const Model& m, int b) {
  const std::string& n = m.body_name[static_cast<size_t>(b)];
  auto has = [&](const char* part) { return n.find(part) != std::string::npos; };
  if (n == "head") return BodyRegion::Head;
  if (n.size() == 2 && n[0] == 'C' && std::isdigit(static_cast<unsigned char>(n[1])))
    return BodyRegion::Neck;
  if (n == "pelvis" || n == "ribcage" || has("thorax_") ||
      (n.size() >= 2 && n.size() <= 3 && (n[0] == 'L' || n[0] == 'T') &&
       std::isdigit(static_cast<unsigned char>(n[1]))))
    return BodyRegion::Torso;
  if (has("clavicle") || has("scapula") || has("arm") || has("hand") || has("thumb") ||
      has("fingers"))
    return BodyRegion::Arms;
  if (has("thigh") || has("shank") || has("foot") || has("toes")) return BodyRegion::Legs;
  return BodyRegion::Other;
}

}  // namespace

OccupantEnergy OccupantSimulation::energy() const {
  const Model& m = model_->model();
  Data& d = impl_->data;
  OccupantOde& ode = impl_->ode;
  OccupantEnergy e;
  e.time = state_.time;
  VectorXd q = Eigen::Map<const VectorXd>(state_.y.data(), m.nq);
  normalize_configuration(m, q);
  const VectorXd v = Eigen::Map<const VectorXd>(state_.y.data() + m.nq, m.nv);
  const VectorXd u = Eigen::Map<const VectorXd>(
      state_.y.data() + m.nq + m.nv, static_cast<Eigen::Index>(state_.y.size()) - m.nq - m.nv);
  forward_kinematics(m, d, q, v);
  e.kinetic = kinetic_energy(m, d);
  std::vector<size_t> region(static_cast<size_t>(m.nbodies));  // each body's (by name, once)
  for (int b = 0; b < m.nbodies; ++b) {
    const auto k = static_cast<size_t>(b);
    region[k] = static_cast<size_t>(body_region(m, b));
    e.kinetic_region[region[k]] += 0.5 * dot(d.v[k], m.inertia[k] * d.v[k]);
  }
  const VectorXd zero = VectorXd::Zero(m.nv);
  VectorXd tau;
  Vec3 a0 = Vec3::Zero();
  struct Restore {  // every group on again, whatever happens
    OccupantOde& ode;
    ~Restore() { ode.groups = ~0u; }
  } restore{ode};
  // The loads of one group at a time on the kinematics of (q, v), which no group changes:
  // P_g = Q_g . v = tau_g . v + sum_k v_k . f_ext_k (body k's external wrench at its spatial
  // velocity: (J^T f) . v = f . (J v)), and for a group with a base acceleration (gravity, which
  // has no wrench) -g(q; a0) . v, g from rnea at rest with no acceleration. One rnea and one
  // forward kinematics (above), not one of each per group.
  const std::vector<Motion> vb = d.v;  // m/s, rad/s, body frames: rnea at rest overwrites d.v
  for (int g = 0; g < kLoadGroupCount; ++g) {
    ode.groups = 1u << g;
    ode.diagnosis.clear();
    if (!ode.loads_after_kinematics(state_.time, q, v, u, tau, d, a0))
      throw OccupantError("energy: " + std::string(load_group_name(static_cast<LoadGroup>(g))) +
                          ": " + ode.diagnosis);
    double P = tau.dot(v);
    for (int b = 0; b < m.nbodies; ++b)
      P += dot(vb[static_cast<size_t>(b)], d.f_ext[static_cast<size_t>(b)]);
    // The group's net force on each region (OccupantEnergy::force).
    for (int b = 0; b < m.nbodies; ++b) {
      const auto k = static_cast<size_t>(b);
      Vec3 F = d.R_base[k] * d.f_ext[k].lin;
      if (a0 != Vec3::Zero()) F -= m.inertia[k].m * a0;
      e.force[static_cast<size_t>(g)][region[k]] += model_to_sled(F);
    }
    if (a0 != Vec3::Zero()) {
      clear_external_forces(d);  // the group's own wrenches are in P already
      P -= rnea(m, d, q, zero, zero, a0).dot(v);
      forward_kinematics(m, d, q, v);  // for the groups after this one
    }
    e.power[static_cast<size_t>(g)] = P;
    if (static_cast<LoadGroup>(g) == LoadGroup::JointResistance)
      for (int i = 0; i < m.nv; ++i)
        e.resistance_power[static_cast<size_t>(resistance_region(m, i))] += tau[i] * v[i];
  }
  for (double p : e.power)
    if (!std::isfinite(p)) throw OccupantError("energy: non-finite power");
  for (const auto& group : e.force)
    for (const Vec3& f : group)
      if (!f.allFinite()) throw OccupantError("energy: non-finite force of a load group");
  return e;
}

OccupantOutputs OccupantSimulation::outputs(bool with_energy) const {
  const OccupantModel& om = *model_;
  const Model& m = om.model();
  Data& d = impl_->data;
  EnvironmentLoads env_loads;
  // (Named members, not a structured binding: clang before 16 cannot capture one in a lambda.)
  const Impl::Evaluated ev = impl_->evaluate(m, state_, "outputs", &env_loads);
  const VectorXd &q = ev.q, &v = ev.v, &tau = ev.tau;
  const Vec3& a0 = ev.a0;
  const VectorXd qdd = aba(m, d, q, v, tau, a0);
  if (!qdd.allFinite()) throw OccupantError("outputs: dynamics (aba): non-finite acceleration");
  rnea(m, d, q, v, qdd, a0);  // d.f: joint wrenches; d.v, d.a: velocities, accelerations

  OccupantOutputs o;
  o.time = state_.time;
  o.environment = env_loads;
  if (om.impactor() >= 0) {
    const auto k = static_cast<size_t>(om.impactor());
    const double mi = m.inertia[k].m;
    o.impactor_force = mi * (qdd[m.v_index[k]] + a0.x());  // axis e = +x
    o.impactor_position = -q[m.q_index[k]];                // travel rearward
  }
  const Vec3 hp = om.config().h_point;
  auto pos = [&](int b, const Vec3& p) {
    return Vec3(hp + model_to_sled(point_position(d, b, p) - om.h_point_model()));
  };
  auto specific_force = [&](int b, const Vec3& p) {
    const Vec3 w = point_acceleration(d, b, p, a0) + a0;  // a - g, model coordinates
    return Vec3(om.local_frame(b) * (d.R_base[static_cast<size_t>(b)].transpose() * w));
  };
  auto angle_y = [&](int b) {
    const Mat3 R0 = Vec3(1.0, -1.0, -1.0).asDiagonal() * om.local_frame(b);  // R_B0
    const Mat3 Rrel = d.R_base[static_cast<size_t>(b)] * R0.transpose();
    return forces::rotation_vector(Quat(Rrel)).y();  // about the model's +y: flexion
  };
  const int h = om.head(), t1 = om.t1(), pv = om.pelvis();
  o.head_cg_position = pos(h, om.head_cg());
  o.t1_position = pos(t1, om.t1_point());
  o.t8_position = pos(om.t8(), om.t8_point());
  o.pelvis_position = pos(pv, om.h_point());
  o.head_angle_y = angle_y(h);
  o.t1_angle_y = angle_y(t1);
  o.head_cg_acceleration = specific_force(h, om.head_cg());
  o.t1_acceleration = specific_force(t1, om.t1_point());
  o.pelvis_acceleration = specific_force(pv, om.h_point());
  o.head_angular_velocity = om.local_frame(h) * d.v[static_cast<size_t>(h)].ang;
  o.head_angular_acceleration = om.local_frame(h) * d.a[static_cast<size_t>(h)].ang;
  // The regions' momentum and its rate (OccupantOutputs::momentum).
  for (int b = 0; b < m.nbodies; ++b) {
    const auto k = static_cast<size_t>(b);
    const double mb = m.inertia[k].m;
    if (mb <= 0.0) continue;
    const Vec3 c = m.inertia[k].com();
    const auto r = static_cast<size_t>(body_region(m, b));
    o.momentum[r] += model_to_sled(mb * point_velocity(d, b, c));
    o.momentum_rate[r] += model_to_sled(mb * point_acceleration(d, b, c, a0));
  }
  for (size_t r = 0; r < o.momentum.size(); ++r) {
    check(o.momentum[r], "region momentum");
    check(o.momentum_rate[r], "region momentum rate");
  }
  o.upper_neck = load_cell(om, d, h);
  o.lower_neck = load_cell(om, d, om.c7());
  o.lumbar = load_cell(om, d, om.l5());
  // Femur section loads at the knee (see OccupantOutputs::femur_left).
  for (const char* side : {"left", "right"}) {
    const int th = m.body_index(std::string(side) + "_thigh");
    const int sh = m.body_index(std::string(side) + "_shank");
    const Mat3& Rt = d.R_base[static_cast<size_t>(th)];
    const Mat3 Rts = Rt.transpose() * d.R_base[static_cast<size_t>(sh)];  // shank -> thigh
    // Femur axis: hip (thigh origin) to knee (shank origin), thigh coordinates; constant for the
    // spherical knee.
    const Vec3 z =
        (Rt.transpose() * (d.p_base[static_cast<size_t>(sh)] - d.p_base[static_cast<size_t>(th)]))
            .normalized();
    Vec3 y = om.local_frame(th).row(1).transpose();  // J211 right, thigh coordinates
    y = (y - y.dot(z) * z).normalized();
    Mat3 A;  // thigh coordinates -> femur load cell frame (rows x, y, z)
    A.row(0) = y.cross(z).transpose();
    A.row(1) = y.transpose();
    A.row(2) = z.transpose();
    const Force& f = d.f[static_cast<size_t>(sh)];  // on the shank from the thigh, about the knee
    LoadCell& c = side[0] == 'l' ? o.femur_left : o.femur_right;
    c.force = -(A * (Rts * f.lin));
    c.moment = -(A * (Rts * f.ang));
    check(c, "femur load");
  }
  for (int p = 0; p < kPortCount; ++p) {
    const ForcePort& port = om.ports()[static_cast<size_t>(p)];
    auto& k = o.ports[static_cast<size_t>(p)];
    k.position = Vec3(hp + model_to_sled(port.position(d) - om.h_point_model()));
    k.velocity = model_to_sled(port.velocity(d));
    check(k.position, "port position");
    check(k.velocity, "port velocity");
  }
  check(o.head_cg_position, "head CG position");
  check(o.t1_position, "T1 position");
  check(o.t8_position, "T8 position");
  check(o.pelvis_position, "pelvis position");
  if (!std::isfinite(o.head_angle_y) || !std::isfinite(o.t1_angle_y))
    throw OccupantError("outputs: non-finite head or T1 angle");
  check(o.head_cg_acceleration, "head CG acceleration");
  check(o.t1_acceleration, "T1 acceleration");
  check(o.pelvis_acceleration, "pelvis acceleration");
  check(o.head_angular_velocity, "head angular velocity");
  check(o.head_angular_acceleration, "head angular acceleration");
  check(o.upper_neck, "upper neck load");
  check(o.lower_neck, "lower neck load");
  check(o.lumbar, "lumbar load");
  // Chest deflections (see OccupantOutputs).
  {
    const auto t = static_cast<size_t>(om.t10());
    const Mat3& R = d.R_base[t];
    const Vec3 w = R * d.v[t].ang;  // T10's angular velocity, base coordinates
    for (size_t i = 0; i < om.chest_gauges().size(); ++i) {
      const auto& g = om.chest_gauges()[i];
      const Vec3 ps = point_position(d, om.t10(), g.spine_point);
      const Vec3 pc = point_position(d, g.body, g.point);
      const double D = (g.r0 - R.transpose() * (pc - ps)).dot(g.axis);
      if (!std::isfinite(D)) throw OccupantError("outputs: non-finite chest deflection");
      if (i == 0) {
        const Vec3 rel = point_velocity(d, g.body, g.point) -
                         point_velocity(d, om.t10(), g.spine_point) - w.cross(pc - ps);
        o.chest_deflection = D;
        o.chest_deflection_rate = -(R.transpose() * rel).dot(g.axis);
        o.chest_vc = 1.3 * o.chest_deflection_rate * (D / 0.229);
        if (!std::isfinite(o.chest_deflection_rate))
          throw OccupantError("outputs: non-finite chest deflection rate");
      } else {
        o.chest_deflection_4[i - 1] = D;
      }
    }
  }
  // The spine joints' coordinates (free joints: position of the body origin in J, then the
  // quaternion (w, x, y, z) of the body frame in J).
  o.spine.resize(body::spine_bodies().size());
  for (size_t i = 0; i < o.spine.size(); ++i) {
    const auto k = static_cast<size_t>(m.body_index(body::spine_bodies()[i]));
    const Eigen::Index iq = m.q_index[k];
    o.spine[i].translation = q.segment<3>(iq);
    o.spine[i].rotation = forces::rotation_vector(Quat(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]));
  }
  if (with_energy) {
    o.energy = energy();  // last: it reuses the workspace `d`
    o.has_energy = true;
  }
  return o;
}

NeckLumbarLoads OccupantSimulation::held_loads() const {
  const OccupantModel& om = *model_;
  const Model& m = om.model();
  Data& d = impl_->data;
  const auto [q, v, u, tau, a0] = impl_->evaluate(m, state_, "held_loads");
  rnea(m, d, q, v, VectorXd::Zero(m.nv), a0);
  NeckLumbarLoads l{load_cell(om, d, om.head()), load_cell(om, d, om.c7()),
                    load_cell(om, d, om.l5())};
  check(l.upper_neck, "upper neck load");
  check(l.lower_neck, "lower neck load");
  check(l.lumbar, "lumbar load");
  return l;
}

}  // namespace hbm::sim
