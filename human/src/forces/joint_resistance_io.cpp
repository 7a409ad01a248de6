#include "hbm/forces/joint_resistance_io.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "../core/json_read.hpp"
#include "side_json.hpp"

namespace hbm::forces {

using json = nlohmann::ordered_json;

namespace {

const char* kFormat = "hbm.joint_resistance";
constexpr int kVersion = 1;

const detail::JsonRead kRead("joint resistance JSON");

bool is_identity(const Quat& q) {
  return q.coeffs() == Quat::Identity().coeffs();
}

json quat_to_json(const Quat& q) {
  return json::array({q.w(), q.x(), q.y(), q.z()});
}

// [w, x, y, z], stored as read (validate() checks that it is a unit quaternion).
Quat quat_from_json(const json& j, const std::string& key, const std::string& where) {
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 4)
    kRead.fail(where, "'" + key + "' must be an array of 4 numbers [w, x, y, z]");
  for (const auto& e : v)
    if (!e.is_number())
      kRead.fail(where, "'" + key + "' must be an array of 4 numbers [w, x, y, z]");
  return Quat(v[0].get<double>(), v[1].get<double>(), v[2].get<double>(), v[3].get<double>());
}

const char* type_name(ResistanceKind k) {
  switch (k) {
    case ResistanceKind::Revolute:
      return "revolute";
    case ResistanceKind::Spherical:
      return "spherical";
    case ResistanceKind::SixDof:
      return "six_dof";
  }
  return "";
}

std::vector<std::string> axis_names(ResistanceKind k) {
  switch (k) {
    case ResistanceKind::Revolute:
      return {"angle"};
    case ResistanceKind::Spherical:
      return {"rx", "ry", "rz"};
    case ResistanceKind::SixDof:
      return {"tx", "ty", "tz", "rx", "ry", "rz"};
  }
  return {};
}

bool translational(const std::string& axis) {
  return axis[0] == 't';
}

json units_of(const std::string& axis) {
  json u;
  if (translational(axis)) {
    u["deflection"] = "m";
    u["load"] = "N";
    u["damping"] = "N s/m";
  } else {
    u["deflection"] = "rad";
    u["load"] = "N m";
    u["damping"] = "N m s/rad";
  }
  return u;
}

json side_to_json(const Side& s) {
  json j;
  j["deflection"] = s.loading.deflection();
  j["load"] = s.loading.load();
  j["hysteresis_energy_fraction"] = s.energy_fraction;
  json st;
  st["onset"] = s.stop.onset;
  st["stiffness"] = s.stop.stiffness;
  st["width"] = s.stop.width;
  j["stop"] = st;
  return j;
}

Side side_from_json(const json& j, const std::string& where) {
  return detail::side_from_json(kRead, j, where);
}

}  // namespace

json to_json(const JointResistanceFile& f) {
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["description"] = f.description;
  json joints = json::array();
  for (const auto& r : f.joints) {
    json jr;
    jr["joint"] = r.joint;
    jr["type"] = type_name(r.kind);
    jr["source"] = r.source;
    if (!is_identity(r.frame)) jr["frame"] = quat_to_json(r.frame);
    if (!is_identity(r.reference)) jr["reference"] = quat_to_json(r.reference);
    json axes = json::array();
    const auto names = axis_names(r.kind);
    for (size_t i = 0; i < r.axes.size(); ++i) {
      const AxisLaw& a = r.axes[i];
      json ja;
      ja["axis"] = i < names.size() ? names[i] : std::string("?");
      ja["units"] = units_of(ja["axis"].get<std::string>());
      ja["offset"] = a.offset;
      ja["damping"] = a.law.damping();
      ja["positive"] = side_to_json(a.law.positive());
      ja["negative"] = side_to_json(a.law.negative());
      ja["source"] = a.source;
      axes.push_back(ja);
    }
    jr["axes"] = axes;
    joints.push_back(jr);
  }
  j["joints"] = joints;
  return j;
}

JointResistanceFile joint_resistance_from_json(const json& j) {
  kRead.only_keys(j, {"format", "version", "description", "joints"}, "top level");
  if (kRead.text(j, "format", "top level") != kFormat)
    kRead.fail("top level", std::string("'format' must be \"") + kFormat + "\"");
  if (!j.at("version").is_number_integer() || j.at("version").get<int>() != kVersion)
    kRead.fail("top level", "'version' must be " + std::to_string(kVersion));
  JointResistanceFile f;
  f.description = kRead.text(j, "description", "top level");
  if (!j.at("joints").is_array()) kRead.fail("top level", "'joints' must be an array");
  std::set<std::string> seen;
  for (const auto& jr : j.at("joints")) {
    const std::string w0 = "joint #" + std::to_string(f.joints.size());
    kRead.only_keys(jr, {"joint", "type", "source", "axes"}, w0, {"frame", "reference"});
    JointResistance r;
    r.joint = kRead.text(jr, "joint", w0);
    const std::string w = "joint '" + r.joint + "'";
    if (!seen.insert(r.joint).second) kRead.fail(w, "given twice");
    const std::string type = kRead.text(jr, "type", w);
    if (type == "revolute") {
      r.kind = ResistanceKind::Revolute;
    } else if (type == "spherical") {
      r.kind = ResistanceKind::Spherical;
    } else if (type == "six_dof") {
      r.kind = ResistanceKind::SixDof;
    } else {
      kRead.fail(w, "unknown type '" + type + "' (revolute, spherical, six_dof)");
    }
    r.source = kRead.text(jr, "source", w);
    if (jr.contains("frame")) r.frame = quat_from_json(jr, "frame", w);
    if (jr.contains("reference")) r.reference = quat_from_json(jr, "reference", w);
    const auto names = axis_names(r.kind);
    const json& axes = jr.at("axes");
    if (!axes.is_array() || axes.size() != names.size())
      kRead.fail(w, "'axes' must be an array of " + std::to_string(names.size()) + " laws");
    for (size_t i = 0; i < names.size(); ++i) {
      const json& ja = axes[i];
      const std::string wa = w + " axis #" + std::to_string(i);
      kRead.only_keys(ja, {"axis", "units", "offset", "damping", "positive", "negative", "source"},
                      wa);
      const std::string axis = kRead.text(ja, "axis", wa);
      if (axis != names[i])
        kRead.fail(wa, "axis '" + axis + "' out of order, expected '" + names[i] + "'");
      const std::string wn = w + " axis '" + axis + "'";
      const json units = units_of(axis);
      kRead.only_keys(ja.at("units"), {"deflection", "load", "damping"}, wn + ".units");
      for (const auto& [k, v] : units.items())
        if (ja.at("units").at(k) != v)
          kRead.fail(wn + ".units", "'" + k + "' must be \"" + v.get<std::string>() + "\"");
      AxisLaw a;
      a.offset = kRead.number(ja, "offset", wn);
      a.source = kRead.text(ja, "source", wn);
      const double c = kRead.number(ja, "damping", wn);
      Side pos = side_from_json(ja.at("positive"), wn + ".positive");
      Side neg = side_from_json(ja.at("negative"), wn + ".negative");
      try {
        a.law = Characteristic(std::move(pos), std::move(neg), c, wn);
      } catch (const std::invalid_argument& e) {
        kRead.fail(wn, e.what());
      }
      r.axes.push_back(std::move(a));
    }
    try {
      r.validate();
    } catch (const std::invalid_argument& e) {
      kRead.fail(w, e.what());
    }
    f.joints.push_back(std::move(r));
  }
  return f;
}

std::string write_joint_resistances(const JointResistanceFile& f) {
  return to_json(f).dump(2) + "\n";
}

JointResistanceFile read_joint_resistances(const std::string& s) {
  json j;
  try {
    j = json::parse(s);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("joint resistance JSON: ") + e.what());
  }
  return joint_resistance_from_json(j);
}

JointResistanceFile load_joint_resistances(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return read_joint_resistances(ss.str());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
}

}  // namespace hbm::forces
