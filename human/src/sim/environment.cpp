// The occupant's surroundings; see hbm/sim/environment.hpp for the contract.
#include "hbm/sim/environment.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "hbm/multibody/algorithms.hpp"

namespace hbm::sim {

namespace {

constexpr std::array<std::string_view, 3> kBeltSystemNames = {"none", "nbdl_harness",
                                                              "three_point"};

// Shortest round-trip decimal text.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

[[noreturn]] void bad(const std::string& field, const std::string& value, const std::string& why) {
  throw std::invalid_argument("OccupantConfig.environment." + field + " = " + value + ": " + why);
}

void check_range(const std::string& field, double v, double lo, double hi, bool lo_open,
                 bool hi_open) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok)
    bad(field, num(v),
        std::string("must be in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
            (hi_open ? ")" : "]"));
}

// Model frame <-> J211 sled frame, C = diag(1, -1, -1).
Vec3 flip(const Vec3& v) {
  return {v.x(), -v.y(), -v.z()};
}

// The body a node is carried by most.
int main_body(const contact::NodeSet::Node& n) {
  size_t best = 0;
  for (size_t i = 1; i < n.weight.size(); ++i)
    if (n.weight[i] > n.weight[best]) best = i;
  return n.body[best];
}

bool in_group(const std::string& name, std::initializer_list<std::string_view> names) {
  for (std::string_view g : names) {
    if (g.ends_with('*')) {
      if (name.starts_with(g.substr(0, g.size() - 1))) return true;
    } else if (name == g) {
      return true;
    }
  }
  return false;
}

// The nodes whose main body's name is in the group ("left_*": a prefix).
std::vector<int> group_nodes(const Model& m, const contact::NodeSet& ns,
                             std::initializer_list<std::string_view> names) {
  std::vector<int> out;
  for (int k = 0; k < ns.size(); ++k) {
    const int b = main_body(ns.nodes[static_cast<size_t>(k)]);
    if (in_group(m.body_name[static_cast<size_t>(b)], names)) out.push_back(k);
  }
  return out;
}

const std::initializer_list<std::string_view> kCushionGroup = {
    "pelvis", "left_thigh", "right_thigh", "L5", "L4", "L3"};
const std::initializer_list<std::string_view> kBackGroup = {"pelvis",
                                                            "L*",
                                                            "T*",
                                                            "thorax_*",
                                                            "ribcage",
                                                            "left_scapula",
                                                            "right_scapula",
                                                            "left_clavicle",
                                                            "right_clavicle",
                                                            "left_upper_arm",
                                                            "right_upper_arm"};
const std::initializer_list<std::string_view> kFloorGroup = {
    "left_shank", "right_shank", "left_foot", "right_foot", "left_toes", "right_toes"};
const std::initializer_list<std::string_view> kHeadGroup = {"head", "C1", "C2", "C3"};
const std::initializer_list<std::string_view> kImpactorGroup = {
    "ribcage",         "T*",           "thorax_*",      "left_clavicle",
    "right_clavicle",  "left_scapula", "right_scapula", "left_upper_arm",
    "right_upper_arm", "left_forearm", "right_forearm", "left_hand",
    "right_hand"};

// min over the nodes of n . p (m), nodes at the positions `pos`.
double lowest(const std::vector<Vec3>& pos, const std::vector<int>& ids, const Vec3& n) {
  double m = std::numeric_limits<double>::infinity();
  for (int k : ids) m = std::min(m, n.dot(pos[static_cast<size_t>(k)]));
  return m;
}

contact::NodeSet make_nodes(const body::HumanBody& h) {
  contact::NodeSet ns;
  ns.nodes.resize(h.attachment.size());
  for (size_t k = 0; k < h.attachment.size(); ++k) {
    auto& n = ns.nodes[k];
    n.body = h.attachment[k].body;
    n.weight = h.attachment[k].weight;
    n.local = h.attachment[k].local;
    n.area = h.skin.areas[k];
  }
  ns.pack();
  return ns;
}

}  // namespace

std::string_view belt_system_name(BeltSystem b) {
  return kBeltSystemNames[static_cast<size_t>(b)];
}

BeltSystem belt_system(std::string_view name) {
  for (size_t i = 0; i < kBeltSystemNames.size(); ++i)
    if (kBeltSystemNames[i] == name) return static_cast<BeltSystem>(i);
  throw std::invalid_argument("belt system '" + std::string(name) +
                              "' is not known (valid: none, nbdl_harness, three_point)");
}

void validate(const EnvironmentConfig& c) {
  const SeatConfig& s = c.seat;
  if (!s.point.allFinite() || s.point.norm() > 10.0) {
    std::ostringstream os;
    os.precision(17);
    os << '(' << s.point.x() << ", " << s.point.y() << ", " << s.point.z() << ')';
    bad("seat.point", os.str(), "must be finite, within 10 m of the sled origin");
  }
  check_range("seat.cushion_angle", s.cushion_angle, -0.5, 0.5, true, true);
  check_range("seat.back_angle", s.back_angle, -0.3, 0.8, true, true);
  check_range("seat.cushion_length", s.cushion_length, 0.0, 3.0, true, false);
  check_range("seat.back_height", s.back_height, 0.0, 3.0, true, false);
  check_range("seat.width", s.width, 0.0, 3.0, true, false);
  check_range("seat.floor_z", s.floor_z, -10.0, 10.0, false, false);
  check_range("seat.head_restraint_x", s.head_restraint_x, -10.0, 10.0, false, false);
  check_range("seat.head_restraint_gap", s.head_restraint_gap, 0.0, 1.0, false, false);
  const BeltConfig& b = c.belts;
  if (static_cast<size_t>(b.system) >= kBeltSystemNames.size())
    bad("belts.system", num(static_cast<int>(b.system)), "not a belt system");
  check_range("belts.slack", b.slack, 0.0, 1.0, false, false);
  check_range("belts.pretension", b.pretension, 0.0, 1e4, false, false);
  check_range("belts.friction", b.friction, 0.0, 2.0, false, false);
  const ImpactorConfig& i = c.impactor;
  check_range("impactor.mass", i.mass, 0.0, 1e4, true, false);
  check_range("impactor.velocity", i.velocity, 0.0, 100.0, false, false);
  check_range("impactor.height", i.height, -0.5, 0.5, false, false);
  check_range("impactor.gap", i.gap, 0.0, 1.0, false, false);
  check_range("impactor.radius", i.radius, 0.0, 0.5, true, false);
  if (!std::isfinite(i.edge_radius) || i.edge_radius < 0.0 || i.edge_radius >= i.radius)
    bad("impactor.edge_radius", num(i.edge_radius), "must be in [0, impactor.radius)");
}

Vec3 impactor_start(const ImpactorConfig& c, const body::HumanBody& human,
                    const Eigen::VectorXd& q0) {
  const Model& m = human.model;
  Data d(m);
  forward_kinematics(m, d, q0);
  const Vec3 sternum = landmark_position(m, d, m.landmark_index("mid_sternum"));
  const contact::NodeSet ns = make_nodes(human);
  const std::vector<int> ids = group_nodes(m, ns, kImpactorGroup);
  const double z = sternum.z() + c.height;
  double front = -std::numeric_limits<double>::infinity();
  for (int k : ids) {
    const Vec3 p = ns.position(d, k);
    if (std::hypot(p.y(), p.z() - z) <= c.radius) front = std::max(front, p.x());
  }
  if (!std::isfinite(front))
    throw std::invalid_argument("OccupantConfig.environment.impactor.height = " + num(c.height) +
                                ": no chest skin within the face's radius of that height");
  return {front + c.gap, 0.0, z};
}

Environment::Environment(const EnvironmentConfig& config, const body::HumanBody& human,
                         const Model& model, const Eigen::VectorXd& q0, int impactor_body,
                         const Vec3& h_point, const Vec3& h0, const contact::ContactLaw& skin_law,
                         const contact::BeltMaterial& webbing,
                         const contact::ContactLaw& chin_chest_law)
    : config_(config), nodes_(make_nodes(human)), impactor_body_(impactor_body) {
  validate(config);
  Data d(model);
  forward_kinematics(model, d, q0);
  std::vector<Vec3> pos(static_cast<size_t>(nodes_.size()));
  for (int k = 0; k < nodes_.size(); ++k) pos[static_cast<size_t>(k)] = nodes_.position(d, k);
  auto to_model = [&](const Vec3& p_sled) { return Vec3(h0 + flip(p_sled - h_point)); };

  auto add_surface = [&](SurfaceKind kind, const std::string& name, std::vector<int> ids,
                         std::shared_ptr<const contact::Surface> s, int body) {
    surfaces_.emplace_back(name, nodes_, std::move(ids), std::move(s), body, skin_law);
    kind_.push_back(kind);
  };

  // The seat: cushion and back through the seat point P (model frame, x-z plane).
  const SeatConfig& sc = config.seat;
  const double a = sc.cushion_angle, b = sc.back_angle;
  const Vec3 fwd(std::cos(a), 0.0, std::sin(a));   // along the cushion, forward
  const Vec3 n_c(-std::sin(a), 0.0, std::cos(a));  // cushion normal, up
  const Vec3 up(-std::sin(b), 0.0, std::cos(b));   // along the back, up
  const Vec3 n_b(std::cos(b), 0.0, std::sin(b));   // back normal, forward
  const std::vector<int> cushion_ids = group_nodes(model, nodes_, kCushionGroup);
  const std::vector<int> back_ids = group_nodes(model, nodes_, kBackGroup);
  if (sc.enabled) {
    Vec3 P = Vec3::Zero();
    if (sc.fit) {
      // n_c . P = min n_c . p (cushion nodes), n_b . P = min n_b . p (back nodes; without a
      // back: 5 cm behind the rearmost cushion node).
      const double mc = lowest(pos, cushion_ids, n_c);
      const double mb = sc.back ? lowest(pos, back_ids, n_b) : lowest(pos, cushion_ids, n_b) - 0.05;
      Eigen::Matrix2d A;
      A << n_c.x(), n_c.z(), n_b.x(), n_b.z();
      const Eigen::Vector2d xz = A.inverse() * Eigen::Vector2d(mc, mb);
      P = Vec3(xz[0], 0.0, xz[1]);
    } else {
      P = to_model(sc.point);
      P.y() = 0.0;
    }
    const Vec3 side = Vec3::UnitY();
    cushion_ = {true, P, n_c};
    // Plane(origin, u, v, ...) has normal u x v: fwd x y = n_c for the cushion.
    add_surface(SurfaceKind::Cushion, "seat.cushion", cushion_ids,
                std::make_shared<contact::Plane>(P + 0.5 * sc.cushion_length * fwd, fwd, side,
                                                 0.5 * sc.cushion_length, 0.5 * sc.width),
                -1);
    if (sc.back) {
      back_ = {true, P, n_b};
      // up x (-y) = n_b for the back.
      add_surface(SurfaceKind::Back, "seat.back", back_ids,
                  std::make_shared<contact::Plane>(P + 0.5 * sc.back_height * up, up, -side,
                                                   0.5 * sc.back_height, 0.5 * sc.width),
                  -1);
    }
    if (sc.floor) {
      const std::vector<int> ids = group_nodes(model, nodes_, kFloorGroup);
      const double z =
          sc.fit ? lowest(pos, ids, Vec3::UnitZ()) : h0.z() - (sc.floor_z - h_point.z());
      Vec3 c = Vec3::Zero();
      for (int k : ids) c += pos[static_cast<size_t>(k)];
      c /= static_cast<double>(std::max<size_t>(1, ids.size()));
      const Vec3 o(c.x(), 0.0, z);
      floor_ = {true, o, Vec3::UnitZ()};
      add_surface(SurfaceKind::Floor, "floor", ids,
                  std::make_shared<contact::Plane>(o, Vec3::UnitX(), Vec3::UnitY(), 1.0, 1.0), -1);
    }
    if (sc.head_restraint) {
      const std::vector<int> ids = group_nodes(model, nodes_, kHeadGroup);
      const double x = sc.fit ? lowest(pos, ids, Vec3::UnitX()) - sc.head_restraint_gap
                              : h0.x() + (sc.head_restraint_x - h_point.x());
      double zc = 0.0;
      for (int k : ids) zc += pos[static_cast<size_t>(k)].z();
      zc /= static_cast<double>(std::max<size_t>(1, ids.size()));
      const Vec3 o(x, 0.0, zc);
      head_restraint_ = {true, o, Vec3::UnitX()};
      // z x y = -x: use y x z = +x.
      add_surface(SurfaceKind::HeadRestraint, "head_restraint", ids,
                  std::make_shared<contact::Plane>(o, Vec3::UnitY(), Vec3::UnitZ(), 0.15, 0.15),
                  -1);
    }
  }

  // The impactor face, on the impactor body (its frame: the base's axes at the face centre).
  if (config.impactor.enabled) {
    if (impactor_body < 0)
      throw std::invalid_argument("Environment: the impactor is enabled but the model has none");
    add_surface(
        SurfaceKind::Impactor, "impactor", group_nodes(model, nodes_, kImpactorGroup),
        std::make_shared<contact::Disk>(Vec3::Zero(), -Vec3::UnitX(), config.impactor.radius,
                                        config.impactor.edge_radius),
        impactor_body);
  }

  // Belts.
  auto lm = [&](const std::string& name, bool slip = false) {
    const Landmark& l = model.landmarks[static_cast<size_t>(model.landmark_index(name))];
    contact::BeltPoint p;
    p.name = name;
    p.body = l.body;
    p.point = l.point;
    p.slip = slip;
    p.friction = config.belts.friction;
    // On the chest: carried like the skin over the flexible thorax.
    if (const auto it = human.blended_points.find(name); it != human.blended_points.end()) {
      for (size_t k = 0; k < it->second.body.size(); ++k) {
        if (it->second.weight[k] <= 0.0) continue;
        p.blend_body.push_back(it->second.body[k]);
        p.blend_point.push_back(it->second.local[k]);
        p.blend_weight.push_back(it->second.weight[k]);
      }
    }
    return p;
  };
  auto lm_pos = [&](const std::string& name) {
    return landmark_position(model, d, model.landmark_index(name));
  };
  auto anchor = [&](const std::string& name, const Vec3& p) {
    contact::BeltPoint a;
    a.name = name;
    a.body = -1;
    a.point = p;
    return a;
  };
  auto add_belt = [&](std::string_view slot, std::vector<contact::BeltPoint> pts) {
    belts_.emplace_back(std::string(slot), std::move(pts), webbing, model.nbodies,
                        config.belts.pretension, config.belts.slack);
    belt_slot_.push_back(static_cast<int>(std::find(kBeltNames.begin(), kBeltNames.end(), slot) -
                                          kBeltNames.begin()));
  };
  // Anchors at fixed offsets (m, model frame: x forward, y left, z up) from the initial
  // positions of the belt landmarks (kHarnessAnchors, kThreePointAnchors in the header), so that
  // a master can rebuild the same belts from the FMU's port positions.
  auto at = [&](const std::string& landmark, const Vec3& offset) {
    return Vec3(lm_pos(landmark) + offset);
  };
  const bool slip = config.belts.slip;
  if (config.belts.system == BeltSystem::NbdlHarness) {
    for (const std::string s : {"left", "right"}) {
      const double sy = s == "left" ? 1.0 : -1.0;
      const Vec3 flip_y(1.0, sy, 1.0);
      add_belt("shoulder_" + s,
               {anchor("anchor_shoulder_" + s,
                       at("belt_shoulder_" + s, kHarnessShoulderAnchor.cwiseProduct(flip_y))),
                lm("belt_shoulder_" + s, slip), lm("belt_chest_" + s, slip), lm("belt_lap_" + s)});
      add_belt("pelvic_" + s,
               {lm("belt_lap_" + s),
                anchor("anchor_pelvic_" + s,
                       at("belt_lap_" + s, kHarnessPelvicAnchor.cwiseProduct(flip_y)))});
    }
    add_belt("lap",
             {anchor("anchor_lap_left", at("belt_lap_left", kHarnessLapAnchor)),
              lm("belt_lap_left", slip), lm("belt_lap_right", slip),
              anchor("anchor_lap_right",
                     at("belt_lap_right", kHarnessLapAnchor.cwiseProduct(Vec3(1.0, -1.0, 1.0))))});
  } else if (config.belts.system == BeltSystem::ThreePoint) {
    const Vec3 buckle = at("belt_lap_right", kThreePointBuckle);
    add_belt("diagonal", {anchor("d_ring", at("belt_shoulder_left", kThreePointDRing)),
                          lm("belt_shoulder_left", slip), lm("belt_diagonal_upper", slip),
                          lm("belt_diagonal_lower", slip), anchor("buckle", buckle)});
    add_belt("lap",
             {anchor("buckle", buckle), lm("belt_lap_right", slip), lm("belt_lap_left", slip),
              anchor("anchor_lap_left", at("belt_lap_left", kHarnessLapAnchor))});
  }

  if (config.internal_contact) {
    const auto pairs = contact::default_internal_pairs(model);
    std::vector<std::pair<std::string, contact::ContactLaw>> own;
    for (const auto& [a, b] : pairs)
      if (a.substr(0, a.find('+')) == "head" && b.substr(0, b.find('+')) == "ribcage")
        own.emplace_back("head-ribcage", chin_chest_law);
    internal_ = std::make_unique<contact::InternalContact>(model, nodes_, pairs, skin_law, q0, own);
  }
}

EnvironmentState Environment::initial_state(const Data& data) const {
  EnvironmentState s;
  for (const auto& c : surfaces_) s.surfaces.push_back(c.initial_history());
  for (const auto& b : belts_) s.belts.push_back(b.initial_state(data));
  if (internal_) s.internal = internal_->initial_state();
  return s;
}

namespace {

// True if every body's external force is finite.
bool all_finite(const std::vector<Force>& f) {
  for (const Force& x : f)
    if (!x.ang.allFinite() || !x.lin.allFinite()) return false;
  return true;
}

}  // namespace

bool Environment::add_forces(Data& data, const EnvironmentState& state, EnvironmentLoads* loads,
                             std::string* what, unsigned parts) const {
  // check: after each stage, its force and every body's (to name the stage that made a value
  // non-finite); otherwise no check here.
  const bool check = what != nullptr;
  for (size_t i = 0; i < surfaces_.size() && (parts & kSurfaces) != 0; ++i) {
    const contact::ContactResult r = surfaces_[i].apply(data, state.surfaces[i]);
    if (check && (!r.force.allFinite() || !all_finite(data.f_ext))) {
      *what = "contact '" + surfaces_[i].name() + "': non-finite force";
      return false;
    }
    if (loads) {
      const Vec3 f = flip(r.force);
      switch (kind_[i]) {
        case SurfaceKind::Cushion:
          loads->cushion = f;
          break;
        case SurfaceKind::Back:
          loads->back = f;
          break;
        case SurfaceKind::Floor:
          loads->floor = f;
          break;
        case SurfaceKind::HeadRestraint:
          loads->head_restraint = f;
          break;
        case SurfaceKind::Impactor:
          loads->impactor = f;
          break;
      }
      loads->max_penetration = std::max(loads->max_penetration, r.max_depth);
    }
  }
  for (size_t i = 0; i < belts_.size() && (parts & kBelts) != 0; ++i) {
    const contact::BeltResult r = belts_[i].apply(data, state.belts[i]);
    if (check && !all_finite(data.f_ext)) {
      *what = "belt '" + belts_[i].name() + "': non-finite force";
      return false;
    }
    if (loads && !r.tension.empty()) {
      const auto slot = static_cast<size_t>(belt_slot_[i]);
      loads->belt[slot] = r.tension.front();
      loads->belt_max[slot] = *std::max_element(r.tension.begin(), r.tension.end());
    }
  }
  if (internal_ && (parts & kInternal) != 0) {
    internal_->apply(data, state.internal);
    if (check && !all_finite(data.f_ext)) {
      *what = "internal contact 'body parts': non-finite force";
      return false;
    }
  }
  return true;
}

bool Environment::apply(Data& data, const EnvironmentState& state, EnvironmentLoads* loads,
                        std::string* what, unsigned parts) const {
  // All stages, then one check of the sum; only when that fails are the stages run again, one
  // check after each, on zeroed forces, to name the stage (the loads given in are then lost: the
  // evaluation fails anyway).
  add_forces(data, state, loads, nullptr, parts);
  if (all_finite(data.f_ext)) return true;
  std::string why;
  for (Force& f : data.f_ext) f = Force::Zero();
  if (add_forces(data, state, nullptr, &why, parts))
    why = "environment: non-finite force (the forces given in were not finite)";
  if (what) *what = why;
  return false;
}

void Environment::update(const Data& data, EnvironmentState& state) const {
  for (size_t i = 0; i < surfaces_.size(); ++i)
    surfaces_[i].update_history(data, state.surfaces[i]);
  for (size_t i = 0; i < belts_.size(); ++i) belts_[i].update_state(data, state.belts[i]);
  if (internal_) internal_->update_history(data, state.internal);
}

}  // namespace hbm::sim
