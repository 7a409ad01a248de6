#include "hbm/body/shoulder.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <stdexcept>

#include "../core/json_read.hpp"

#include <nlohmann/json.hpp>

#include "hbm/data_dir.hpp"
#include "hbm/multibody/algorithms.hpp"

namespace hbm::body {

namespace {

using json = nlohmann::ordered_json;

const char* kFormat = "hbm.scapula_restraints";
constexpr int kVersion = 1;

const detail::JsonRead kRead("scapula restraint JSON");

constexpr double kRefSittingHeight = 0.92;  // m, the 50th male the data are written for

// {"value": x, "unit": u, "source": s}: checks the unit, stores the source.
double quantity(const json& g, const std::string& key, const std::string& unit,
                ScapulaRestraintData& d) {
  const std::string where = "geometry." + key;
  if (!g.contains(key)) kRead.fail("geometry", "missing key '" + key + "'");
  const json& q = g.at(key);
  kRead.only_keys(q, {"value", "unit", "source"}, where);
  if (kRead.text(q, "unit", where) != unit) kRead.fail(where, "unit must be '" + unit + "'");
  d.sources[key] = kRead.text(q, "source", where);
  return kRead.number(q, "value", where);
}

RestraintDirection direction(const json& j, const std::string& where, const std::string& expect) {
  kRead.only_keys(j, {"direction", "deflection", "load", "hysteresis_energy_fraction", "stop"},
                  where);
  RestraintDirection r;
  r.direction = kRead.text(j, "direction", where);
  if (r.direction != expect) kRead.fail(where, "direction must be '" + expect + "'");
  r.deflection = kRead.numbers(j, "deflection", where);
  r.load = kRead.numbers(j, "load", where);
  r.energy_fraction = kRead.number(j, "hysteresis_energy_fraction", where);
  const std::string ws = where + ".stop";
  kRead.only_keys(j.at("stop"), {"onset", "stiffness", "width"}, ws);
  r.stop.onset = kRead.number(j.at("stop"), "onset", ws);
  r.stop.stiffness = kRead.number(j.at("stop"), "stiffness", ws);
  r.stop.width = kRead.number(j.at("stop"), "width", ws);
  return r;
}

// The 1-D law of one axis, scaled by the length scale lambda (Mertz 1984 dimensional analysis at
// equal density and modulus, as for the joint resistance: deflection lambda, force lambda^2,
// stiffness lambda, damping lambda^2, energy fraction 1).
forces::Characteristic make_law(const RestraintAxis& a, bool swap, double lambda,
                                const std::string& what) {
  auto side = [&](const RestraintDirection& r) {
    std::vector<double> d = r.deflection, g = r.load;
    for (auto& x : d) x *= lambda;
    for (auto& x : g) x *= lambda * lambda;
    forces::Stop s{r.stop.onset * lambda, r.stop.stiffness * lambda, r.stop.width * lambda};
    return forces::Side{forces::Curve(d, g, what + " " + r.direction), r.energy_fraction, s};
  };
  forces::Side p = side(a.positive), n = side(a.negative);
  if (swap) std::swap(p, n);
  return forces::Characteristic(p, n, a.damping * lambda * lambda, what);
}

}  // namespace

ScapulaRestraintData load_scapula_restraint_data(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open scapula restraint data '" + path.string() + "'");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw std::invalid_argument("scapula restraint JSON '" + path.string() +
                                "': malformed: " + e.what());
  }
  kRead.only_keys(j, {"format", "version", "description", "geometry", "attachments", "law"},
                  "top level");
  if (kRead.text(j, "format", "top level") != kFormat)
    kRead.fail("top level", "format must be " + std::string(kFormat));
  if (kRead.number(j, "version", "top level") != kVersion)
    kRead.fail("top level", "unsupported version");
  ScapulaRestraintData d;
  d.description = kRead.text(j, "description", "top level");
  const json& g = j.at("geometry");
  kRead.only_keys(
      g, {"spinous_process_depth", "spinous_process_drop", "medial_border_lateral_fraction"},
      "geometry");
  d.spinous_depth = quantity(g, "spinous_process_depth", "m", d);
  d.spinous_drop = quantity(g, "spinous_process_drop", "m", d);
  d.medial_fraction = quantity(g, "medial_border_lateral_fraction", "1", d);
  if (d.spinous_depth <= 0.0 || d.spinous_drop < 0.0 || d.medial_fraction <= 0.0 ||
      d.medial_fraction >= 1.0)
    kRead.fail("geometry", "depth must be > 0, drop >= 0, fraction in (0, 1)");
  const json& at = j.at("attachments");
  if (!at.is_array() || at.empty()) kRead.fail("attachments", "expected a non-empty array");
  std::set<std::string> points, levels;
  for (size_t i = 0; i < at.size(); ++i) {
    const std::string w = "attachments[" + std::to_string(i) + "]";
    kRead.only_keys(at[i], {"point", "vertebra", "source"}, w);
    ScapulaAttachment a{kRead.text(at[i], "point", w), kRead.text(at[i], "vertebra", w),
                        kRead.text(at[i], "source", w)};
    if (!points.insert(a.point).second) kRead.fail(w, "point '" + a.point + "' given twice");
    if (!levels.insert(a.vertebra).second)
      kRead.fail(w, "vertebra '" + a.vertebra + "' given twice");
    d.attachments.push_back(a);
  }
  const json& law = j.at("law");
  kRead.only_keys(law, {"units", "axes"}, "law");
  kRead.only_keys(law.at("units"), {"deflection", "load", "damping"}, "law.units");
  if (kRead.text(law.at("units"), "deflection", "law.units") != "m" ||
      kRead.text(law.at("units"), "load", "law.units") != "N" ||
      kRead.text(law.at("units"), "damping", "law.units") != "N s/m")
    kRead.fail("law.units", "units must be m, N, N s/m");
  const json& axes = law.at("axes");
  static const char* kAxes[3][3] = {{"anterior_posterior", "anterior", "posterior"},
                                    {"lateral_medial", "lateral", "medial"},
                                    {"superior_inferior", "superior", "inferior"}};
  if (!axes.is_array() || axes.size() != 3) kRead.fail("law.axes", "expected 3 axes (x, y, z)");
  for (size_t i = 0; i < 3; ++i) {
    const std::string w = "law.axes[" + std::to_string(i) + "]";
    kRead.only_keys(axes[i], {"axis", "damping", "positive", "negative", "source"}, w);
    RestraintAxis a;
    a.axis = kRead.text(axes[i], "axis", w);
    if (a.axis != kAxes[i][0]) kRead.fail(w, "axis must be '" + std::string(kAxes[i][0]) + "'");
    a.damping = kRead.number(axes[i], "damping", w);
    a.positive = direction(axes[i].at("positive"), w + ".positive", kAxes[i][1]);
    a.negative = direction(axes[i].at("negative"), w + ".negative", kAxes[i][2]);
    a.source = kRead.text(axes[i], "source", w);
    // Validate through the law itself (tables, stops, damping, energy fraction).
    try {
      make_law(a, false, 1.0, a.axis);
    } catch (const std::invalid_argument& e) {
      kRead.fail(w, e.what());
    }
    d.axes.push_back(a);
  }
  return d;
}

ScapulaRestraintData load_scapula_restraint_data() {
  return load_scapula_restraint_data(data_file("shoulder/scapula_restraints.json"));
}

std::map<std::string, Vec3> shoulder_girdle_points(const Skeleton& sk, double kt,
                                                   const ScapulaRestraintData& data) {
  std::map<std::string, Vec3> pts;
  const double y_acromion = std::abs(sk.point.at("left_acromion").y());
  // The upper thoracic spine's sagittal frame: z along the chord from the T8/T9 to the T1/T2 joint
  // centre, x anterior (perpendicular to it in the sagittal plane), y left.
  const Vec3 chord = sk.joint.at("T1") - sk.joint.at("T8");
  const Mat3 R =
      Eigen::AngleAxisd(std::atan2(chord.x(), chord.z()), Vec3::UnitY()).toRotationMatrix();
  for (const auto& a : data.attachments) {
    const Vec3& c = sk.point.at(a.vertebra);  // vertebral body centre
    const Vec3 tip = c + R * Vec3(-data.spinous_depth * kt, 0.0, -data.spinous_drop * kt);
    pts[a.vertebra + "_spinous_tip"] = tip;
    for (int side : {+1, -1}) {
      const std::string p = side > 0 ? "left_" : "right_";
      pts[p + a.point] = Vec3(tip.x(), side * data.medial_fraction * y_acromion, tip.z());
    }
  }
  return pts;
}

std::vector<forces::PointRestraint> scapula_restraints(const HumanBody& h,
                                                       const ScapulaRestraintData& data) {
  const double kt = h.size.sitting_height() / kRefSittingHeight;
  const auto pts = shoulder_girdle_points(h.skeleton, kt, data);
  const Model& m = h.model;
  Data d(m);
  forward_kinematics(m, d, m.neutral_configuration());
  auto local = [&](int body, const Vec3& p) {
    const auto k = static_cast<size_t>(body);
    return Vec3(d.R_base[k].transpose() * (p - d.p_base[k]));
  };
  std::vector<forces::PointRestraint> out;
  for (const std::string side : {"left", "right"}) {
    const int scapula = m.body_index(side + "_scapula");
    for (const auto& a : data.attachments) {
      forces::PointRestraint r;
      r.name = side + "_scapula_" + a.vertebra;
      r.body_a = a.vertebra;
      r.point_a = local(m.body_index(a.vertebra), pts.at(a.vertebra + "_spinous_tip"));
      r.frame = Mat3::Identity();  // the vertebra's body axes: x anterior, y left, z cranial
      r.body_b = side + "_scapula";
      r.point_b = local(scapula, pts.at(side + "_" + a.point));
      // y: + = lateral on the left, + = medial on the right (the frame's y points left).
      const bool right = side == "right";
      for (size_t i = 0; i < 3; ++i)
        r.law[i] = make_law(data.axes[i], right && i == 1, kt, r.name + " " + data.axes[i].axis);
      r.source = "scapula " + a.point + " to the " + a.vertebra + " spinous process (" + a.source +
                 "); laws: human/data/shoulder/scapula_restraints.json";
      r.rest = forces::RestraintSet::offset(m, d, r);  // unloaded in the reference posture
      out.push_back(std::move(r));
    }
  }
  return out;
}

}  // namespace hbm::body
