#include "hbm/master/load_case.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace hbm::master {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct UnitRow {
  std::string_view name;
  UnitInfo info;
};

// Factors to SI. g is standard gravity (9.80665 m/s2, CGPM 1901).
constexpr double kPi = 3.14159265358979323846;
const UnitRow kUnits[] = {
    {"s", {1.0, "s", "time"}},
    {"ms", {1e-3, "s", "time"}},
    {"m", {1.0, "m", "length"}},
    {"mm", {1e-3, "m", "length"}},
    {"cm", {1e-2, "m", "length"}},
    {"m/s", {1.0, "m/s", "velocity"}},
    {"mm/s", {1e-3, "m/s", "velocity"}},
    {"mm/ms", {1.0, "m/s", "velocity"}},
    {"km/h", {1.0 / 3.6, "m/s", "velocity"}},
    {"m/s2", {1.0, "m/s2", "acceleration"}},
    {"m/s^2", {1.0, "m/s2", "acceleration"}},
    {"g", {9.80665, "m/s2", "acceleration"}},
    {"N", {1.0, "N", "force"}},
    {"kN", {1e3, "N", "force"}},
    {"N/m", {1.0, "N/m", "stiffness"}},
    {"N/mm", {1e3, "N/m", "stiffness"}},
    {"kN/m", {1e3, "N/m", "stiffness"}},
    {"N.s/m", {1.0, "N.s/m", "damping"}},
    {"N.s/mm", {1e3, "N.s/m", "damping"}},
    {"N.m", {1.0, "N.m", "moment"}},
    {"Nm", {1.0, "N.m", "moment"}},
    {"rad", {1.0, "rad", "angle"}},
    {"deg", {kPi / 180.0, "rad", "angle"}},
    {"rad/s", {1.0, "rad/s", "angular velocity"}},
    {"deg/s", {kPi / 180.0, "rad/s", "angular velocity"}},
    {"rad/s2", {1.0, "rad/s2", "angular acceleration"}},
    {"1", {1.0, "1", "dimensionless"}},
};

std::string known_units() {
  std::string s;
  for (const UnitRow& r : kUnits) s += (s.empty() ? "" : ", ") + std::string(r.name);
  return s;
}

class Checker {
 public:
  explicit Checker(fs::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw LoadCaseError("load case " + file_.string() + ": " + (key.empty() ? "" : key + ": ") +
                        what);
  }
  // Every key of o must be in known.
  void keys(const json& o, const std::string& where,
            std::initializer_list<const char*> known) const {
    for (auto it = o.begin(); it != o.end(); ++it) {
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (!ok) {
        std::string list;
        for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
        fail(where.empty() ? it.key() : where + "." + it.key(),
             "unknown key '" + it.key() + "' (known keys: " + list + ")");
      }
    }
  }
  const json& required(const json& o, const std::string& where, const char* key) const {
    if (!o.contains(key))
      fail(where.empty() ? key : where + "." + key, std::string("missing key '") + key + "'");
    return o.at(key);
  }
  double number(const json& v, const std::string& key) const {
    if (!v.is_number()) fail(key, "needs a number, got " + v.dump());
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(key, "needs a finite number");
    return x;
  }
  std::string string(const json& v, const std::string& key) const {
    if (!v.is_string()) fail(key, "needs a string, got " + v.dump());
    return v.get<std::string>();
  }
  fs::path existing_file(const json& v, const std::string& key) const {
    const std::string s = string(v, key);
    fs::path p(s);
    if (p.is_relative()) p = file_.parent_path() / p;
    if (!fs::is_regular_file(p)) fail(key, "no file '" + s + "' (looked for " + p.string() + ")");
    return p;
  }
  void unit(const std::string& u, const std::string& key) const {
    if (!find_unit(u)) fail(key, "unknown unit '" + u + "' (known units: " + known_units() + ")");
  }
  // {"value": x, "unit": u} with u a unit of that quantity: x in SI.
  double quantity(const json& v, const std::string& key, std::string_view quantity) const {
    if (!v.is_object())
      fail(key, "needs {\"value\": number, \"unit\": \"...\"} (a " + std::string(quantity) +
                    "), got " + v.dump());
    keys(v, key, {"value", "unit"});
    const double x = number(required(v, key, "value"), key + ".value");
    return x * unit_of(required(v, key, "unit"), key + ".unit", quantity);
  }
  // The factor to SI of the unit v, which must measure quantity.
  double unit_of(const json& v, const std::string& key, std::string_view quantity) const {
    const std::string u = string(v, key);
    unit(u, key);
    const UnitInfo info = *find_unit(u);
    if (info.quantity != quantity)
      fail(key,
           "'" + u + "' measures " + std::string(info.quantity) + ", not " + std::string(quantity));
    return info.to_si;
  }
  std::vector<std::string> strings(const json& v, const std::string& key) const {
    if (!v.is_array() || v.empty()) fail(key, "needs a non-empty list of names, got " + v.dump());
    std::vector<std::string> out;
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(string(v[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }
  // A list of 3 coordinates, [x, y, z] in m or {"value": [...], "unit": u} (u a length).
  std::array<double, 3> point3(const json& v, const std::string& key) const {
    const json* a = &v;
    double factor = 1.0;  // a bare list is in m
    if (a->is_object()) {
      keys(*a, key, {"value", "unit"});
      factor = unit_of(required(*a, key, "unit"), key + ".unit", "length");
      a = &required(*a, key, "value");
    }
    if (!a->is_array() || a->size() != 3)
      fail(key, "needs a list of 3 coordinates (m) or {\"value\": [...], \"unit\": \"mm\"}, got " +
                    a->dump());
    std::array<double, 3> out{};
    for (size_t k = 0; k < 3; ++k)
      out[k] = factor * number((*a)[k], key + "[" + std::to_string(k) + "]");
    return out;
  }
  std::vector<double> numbers(const json& v, const std::string& key) const {
    if (!v.is_array() || v.empty()) fail(key, "needs a non-empty list of numbers, got " + v.dump());
    std::vector<double> out;
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(number(v[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }
  bool boolean(const json& v, const std::string& key) const {
    if (!v.is_boolean()) fail(key, "needs true or false, got " + v.dump());
    return v.get<bool>();
  }
  const fs::path& file() const { return file_; }

 private:
  fs::path file_;
};

// The webbing of a belts coupling (key: where it is, "couplings[i].webbing" or the file):
// {"force_strain": {"strain": [...], "force_n": [...]}, "unloading", "damping_n_s",
// "damping_strain", "source"}, the format of human/data/belts/webbing.json.
BeltWebbing webbing_from_json(const Checker& c, const json& o, const std::string& key) {
  if (!o.is_object()) c.fail(key, "needs an object {force_strain, ...} or a file name");
  c.keys(o, key, {"force_strain", "unloading", "damping_n_s", "damping_strain", "source"});
  BeltWebbing w;
  const std::string fk = key + ".force_strain";
  const json& fs = c.required(o, key, "force_strain");
  if (!fs.is_object()) c.fail(fk, "needs an object {strain, force_n}");
  c.keys(fs, fk, {"strain", "force_n"});
  w.strain = c.numbers(c.required(fs, fk, "strain"), fk + ".strain");
  w.force = c.numbers(c.required(fs, fk, "force_n"), fk + ".force_n");
  if (w.strain.size() != w.force.size())
    c.fail(fk, std::to_string(w.strain.size()) + " strains and " + std::to_string(w.force.size()) +
                   " forces: needs one force_n per strain");
  if (w.strain.size() < 2) c.fail(fk + ".strain", "needs at least 2 points");
  if (w.strain[0] != 0.0 || w.force[0] != 0.0)
    c.fail(fk, "the first point must be (strain 0, force_n 0)");
  for (size_t i = 1; i < w.strain.size(); ++i) {
    if (!(w.strain[i] > w.strain[i - 1]))
      c.fail(fk + ".strain[" + std::to_string(i) + "]", "not strictly increasing");
    if (!(w.force[i] > w.force[i - 1]))
      c.fail(fk + ".force_n[" + std::to_string(i) + "]", "not strictly increasing");
  }
  if (o.contains("unloading")) {
    w.unloading = c.number(o["unloading"], key + ".unloading");
    if (!(w.unloading >= 0.0 && w.unloading < 1.0)) c.fail(key + ".unloading", "must be in [0, 1)");
  }
  if (o.contains("damping_n_s")) {
    w.damping = c.number(o["damping_n_s"], key + ".damping_n_s");
    if (w.damping < 0.0) c.fail(key + ".damping_n_s", "must be >= 0");
  }
  if (o.contains("damping_strain")) {
    w.damping_strain = c.number(o["damping_strain"], key + ".damping_strain");
    if (!(w.damping_strain > 0.0)) c.fail(key + ".damping_strain", "must be > 0");
  }
  if (o.contains("source")) c.string(o["source"], key + ".source");
  return w;
}

// A coupling of type "belts" (load_case.hpp); key "couplings[i]".
BeltsCoupling belts_from_json(const Checker& c, const json& o, const std::string& key) {
  c.keys(o, key, {"type", "webbing", "friction", "belts"});
  BeltsCoupling b;
  const std::string wk = key + ".webbing";
  const json& w = c.required(o, key, "webbing");
  if (w.is_string()) {
    const fs::path f = c.existing_file(w, wk);
    std::ifstream in(f);
    json wj;
    try {
      wj = json::parse(in);
    } catch (const json::exception& e) {
      c.fail(wk, "'" + f.string() + "' is not valid JSON: " + e.what());
    }
    b.webbing = webbing_from_json(c, wj, wk + " (" + w.get<std::string>() + ")");
  } else {
    b.webbing = webbing_from_json(c, w, wk);
  }
  double friction = 0.0;
  if (o.contains("friction")) {
    friction = c.number(o["friction"], key + ".friction");
    if (friction < 0.0) c.fail(key + ".friction", "must be >= 0");
  }
  const std::string bk = key + ".belts";
  const json& list = c.required(o, key, "belts");
  if (!list.is_array() || list.empty())
    c.fail(bk, "needs a non-empty list of belts {name, points}, got " + list.dump());
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string k = bk + "[" + std::to_string(i) + "]";
    const json& bj = list[i];
    if (!bj.is_object()) c.fail(k, "needs an object {name, points}, got " + bj.dump());
    c.keys(bj, k, {"name", "points", "pretension", "slack"});
    BeltSpec s;
    s.name = c.string(c.required(bj, k, "name"), k + ".name");
    if (s.name.empty()) c.fail(k + ".name", "an empty name");
    for (const BeltSpec& t : b.belts)
      if (t.name == s.name) c.fail(k + ".name", "a second belt named '" + s.name + "'");
    if (bj.contains("pretension")) {
      s.pretension = c.quantity(bj["pretension"], k + ".pretension", "force");
      if (s.pretension < 0.0) c.fail(k + ".pretension", "must be >= 0");
    }
    if (bj.contains("slack")) {
      s.slack = c.quantity(bj["slack"], k + ".slack", "length");
      if (s.slack < 0.0) c.fail(k + ".slack", "must be >= 0");
    }
    const std::string pk = k + ".points";
    const json& pts = c.required(bj, k, "points");
    if (!pts.is_array() || pts.size() < 2)
      c.fail(pk, "needs a list of at least 2 points ({\"port\": ...} or {\"anchor\": ...}), got " +
                     pts.dump());
    for (size_t n = 0; n < pts.size(); ++n) {
      const std::string q = pk + "[" + std::to_string(n) + "]";
      const json& pj = pts[n];
      if (!pj.is_object())
        c.fail(q, "needs {\"port\": name} or {\"anchor\": ...}, got " + pj.dump());
      c.keys(pj, q, {"port", "anchor", "slip", "friction"});
      BeltPoint p;
      if (pj.contains("port") == pj.contains("anchor"))
        c.fail(q, "needs exactly one of 'port' (a routing point) and 'anchor' (fixed)");
      if (pj.contains("port")) {
        p.port = c.string(pj["port"], q + ".port");
        if (p.port.empty()) c.fail(q + ".port", "an empty port name");
        p.friction = friction;
        if (pj.contains("slip")) p.slip = c.boolean(pj["slip"], q + ".slip");
        if (pj.contains("friction")) {
          p.friction = c.number(pj["friction"], q + ".friction");
          if (p.friction < 0.0) c.fail(q + ".friction", "must be >= 0");
        }
        if (p.slip && (n == 0 || n + 1 == pts.size()))
          c.fail(q + ".slip", "an end point cannot slip (only routing points)");
      } else {
        for (const char* no : {"slip", "friction"})
          if (pj.contains(no))
            c.fail(q + "." + no, "an anchor is fixed: slip and friction belong to port points");
        const std::string ak = q + ".anchor";
        const json& a = pj["anchor"];
        if (a.is_object() && !a.contains("value") && !a.contains("unit")) {
          // {"port": p, "offset": [...]} (the other object form is {"value": [...], "unit": u})
          c.keys(a, ak, {"port", "offset"});
          p.anchor_port = c.string(c.required(a, ak, "port"), ak + ".port");
          if (p.anchor_port.empty()) c.fail(ak + ".port", "an empty port name");
          p.anchor = c.point3(c.required(a, ak, "offset"), ak + ".offset");
        } else {
          p.anchor = c.point3(a, ak);
        }
      }
      s.points.push_back(std::move(p));
    }
    b.belts.push_back(std::move(s));
  }
  try {
    (void)belts(b);  // everything else the coupling checks, before anything runs
  } catch (const std::invalid_argument& e) {
    c.fail("", key + "." + e.what());
  }
  return b;
}

}  // namespace

std::optional<UnitInfo> find_unit(std::string_view unit) {
  for (const UnitRow& r : kUnits)
    if (r.name == unit) return r.info;
  return std::nullopt;
}

LoadCase read_load_case(const fs::path& file, const fs::path& fmu) {
  const Checker c(file);
  std::ifstream in(file);
  if (!in) throw LoadCaseError("load case " + file.string() + ": cannot read the file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw LoadCaseError("load case " + file.string() + ": not valid JSON: " + e.what());
  }
  if (!j.is_object()) c.fail("", "the top level must be a JSON object");
  c.keys(
      j, "",
      {"fmu", "parameters", "inputs", "couplings", "step", "stop_time", "start_time", "outputs"});

  LoadCase lc;
  lc.file = file;
  if (fmu.empty()) {
    lc.fmu = c.existing_file(c.required(j, "", "fmu"), "fmu");
  } else {
    c.string(c.required(j, "", "fmu"), "fmu");
    if (!fs::is_regular_file(fmu))
      c.fail("fmu", "no file '" + fmu.string() + "' (given instead of the case's)");
    lc.fmu = fmu;
  }
  lc.step = c.number(c.required(j, "", "step"), "step");
  lc.stop_time = c.number(c.required(j, "", "stop_time"), "stop_time");
  if (j.contains("start_time")) lc.start_time = c.number(j["start_time"], "start_time");
  if (!(lc.step > 0.0))
    c.fail("step", "the communication step must be > 0 s, got " + j["step"].dump());
  if (!(lc.stop_time > lc.start_time))
    c.fail("stop_time", "stop_time (" + j["stop_time"].dump() + " s) must be after start_time (" +
                            std::to_string(lc.start_time) + " s)");

  if (j.contains("parameters")) {
    const json& p = j["parameters"];
    if (!p.is_object()) c.fail("parameters", "needs an object {name: value}");
    for (auto it = p.begin(); it != p.end(); ++it) {
      const std::string key = "parameters." + it.key();
      const json& v = it.value();
      if (v.is_boolean())
        lc.parameters.emplace_back(it.key(), v.get<bool>() ? 1.0 : 0.0);
      else if (v.is_number())
        lc.parameters.emplace_back(it.key(), c.number(v, key));
      else if (v.is_string())
        lc.parameters.emplace_back(it.key(), v.get<std::string>());
      else
        c.fail(key, "needs a number, a boolean or a string, got " + v.dump());
    }
  }

  if (j.contains("inputs")) {
    const json& p = j["inputs"];
    if (!p.is_object()) c.fail("inputs", "needs an object {variable: {file, column, unit}}");
    for (auto it = p.begin(); it != p.end(); ++it) {
      const std::string key = "inputs." + it.key();
      const json& o = it.value();
      if (!o.is_object()) c.fail(key, "needs an object {file, column, unit}");
      c.keys(o, key, {"file", "column", "unit", "time_column", "time_unit", "scale"});
      InputSpec s;
      s.variable = it.key();
      s.file = c.existing_file(c.required(o, key, "file"), key + ".file");
      s.column = c.string(c.required(o, key, "column"), key + ".column");
      s.unit = c.string(c.required(o, key, "unit"), key + ".unit");
      c.unit(s.unit, key + ".unit");
      if (o.contains("time_column"))
        s.time_column = c.string(o["time_column"], key + ".time_column");
      if (o.contains("time_unit")) s.time_unit = c.string(o["time_unit"], key + ".time_unit");
      c.unit(s.time_unit, key + ".time_unit");
      if (find_unit(s.time_unit)->quantity != "time")
        c.fail(key + ".time_unit", "'" + s.time_unit + "' is not a unit of time (s, ms)");
      if (o.contains("scale")) s.scale = c.number(o["scale"], key + ".scale");
      lc.inputs.push_back(std::move(s));
    }
  }

  if (j.contains("couplings")) {
    const json& p = j["couplings"];
    if (!p.is_array()) c.fail("couplings", "needs a list of objects {type, ...}");
    for (size_t i = 0; i < p.size(); ++i) {
      const std::string key = "couplings[" + std::to_string(i) + "]";
      const json& o = p[i];
      if (!o.is_object()) c.fail(key, "needs an object {type, ...}, got " + o.dump());
      CouplingSpec s;
      s.type = c.string(c.required(o, key, "type"), key + ".type");
      if (s.type != "spring_damper" && s.type != "belts")
        c.fail(key + ".type",
               "unknown coupling type '" + s.type + "' (known types: spring_damper, belts)");
      if (s.type == "belts") {
        s.belts = belts_from_json(c, o, key);
        lc.couplings.push_back(std::move(s));
        continue;
      }
      c.keys(o, key,
             {"type", "port", "position", "velocity", "force", "stiffness", "damping", "anchor"});
      const bool explicit_vars =
          o.contains("position") || o.contains("velocity") || o.contains("force");
      if (o.contains("port")) {
        if (explicit_vars)
          c.fail(key, "give either port or position, velocity and force, not both");
        s.port = c.string(o["port"], key + ".port");
        if (s.port.empty()) c.fail(key + ".port", "an empty port name");
      } else if (explicit_vars) {
        s.position = c.strings(c.required(o, key, "position"), key + ".position");
        s.velocity = c.strings(c.required(o, key, "velocity"), key + ".velocity");
        s.force = c.strings(c.required(o, key, "force"), key + ".force");
        if (s.velocity.size() != s.position.size() || s.force.size() != s.position.size())
          c.fail(key, "position, velocity and force need one name per axis each, got " +
                          std::to_string(s.position.size()) + ", " +
                          std::to_string(s.velocity.size()) + " and " +
                          std::to_string(s.force.size()));
      } else {
        c.fail(key, "missing key 'port' (or position, velocity and force)");
      }
      const size_t axes = s.port.empty() ? s.position.size() : 3;
      s.stiffness = c.quantity(c.required(o, key, "stiffness"), key + ".stiffness", "stiffness");
      if (s.stiffness < 0.0) c.fail(key + ".stiffness", "must be >= 0");
      if (o.contains("damping")) {
        s.damping = c.quantity(o["damping"], key + ".damping", "damping");
        if (s.damping < 0.0) c.fail(key + ".damping", "must be >= 0");
      }
      if (o.contains("anchor")) {
        const std::string ak = key + ".anchor";
        const json* a = &o["anchor"];
        double factor = 1.0;  // a bare list is in m
        if (a->is_object()) {
          c.keys(*a, ak, {"value", "unit"});
          factor = c.unit_of(c.required(*a, ak, "unit"), ak + ".unit", "length");
          a = &c.required(*a, ak, "value");
        }
        if (!a->is_array() || a->size() != axes)
          c.fail(ak, "needs a list of " + std::to_string(axes) +
                         " coordinates (m) or {\"value\": [...], \"unit\": \"mm\"}, got " +
                         a->dump());
        std::vector<double> anchor;
        for (size_t k = 0; k < axes; ++k)
          anchor.push_back(factor * c.number((*a)[k], ak + "[" + std::to_string(k) + "]"));
        s.anchor = std::move(anchor);
      }
      lc.couplings.push_back(std::move(s));
    }
  }

  if (j.contains("outputs")) {
    const json& o = j["outputs"];
    if (o.is_string()) {
      if (o.get<std::string>() != "all")
        c.fail("outputs", "needs \"all\" or a list of variable names, got " + o.dump());
    } else if (o.is_array()) {
      std::vector<std::string> names;
      for (size_t i = 0; i < o.size(); ++i)
        names.push_back(c.string(o[i], "outputs[" + std::to_string(i) + "]"));
      if (names.empty()) c.fail("outputs", "an empty list (use \"all\" for every output)");
      lc.outputs = std::move(names);
    } else {
      c.fail("outputs", "needs \"all\" or a list of variable names, got " + o.dump());
    }
  }
  return lc;
}

RunOptions prepare_run(const LoadCase& lc, const ModelDescription& md) {
  const Checker c(lc.file);
  RunOptions opt;
  opt.start_time = lc.start_time;
  opt.stop_time = lc.stop_time;
  opt.step = lc.step;
  opt.outputs = lc.outputs;
  opt.instance_name = md.model_name;

  for (const auto& [name, value] : lc.parameters) {
    const Variable* v = md.find(name);
    const std::string key = "parameters." + name;
    if (!v) c.fail(key, "the FMU " + md.model_name + " has no variable '" + name + "'");
    if (v->causality != Causality::Parameter)
      c.fail(key, "'" + name + "' is a" + (v->causality == Causality::Input ? "n " : " ") +
                      std::string(to_string(v->causality)) + ", not a parameter");
    opt.parameters.emplace_back(name, value);
  }

  for (const InputSpec& s : lc.inputs) {
    const std::string key = "inputs." + s.variable;
    const Variable* v = md.find(s.variable);
    if (!v) c.fail(key, "the FMU " + md.model_name + " has no variable '" + s.variable + "'");
    if (v->causality != Causality::Input || v->type != VariableType::Real)
      c.fail(key, "'" + s.variable + "' is a " + std::string(to_string(v->type)) + " " +
                      std::string(to_string(v->causality)) + ", not a Real input");
    const UnitInfo u = *find_unit(s.unit);
    if (!v->unit.empty()) {
      const auto declared = find_unit(v->unit);
      if (declared && (declared->quantity != u.quantity || declared->to_si != 1.0))
        c.fail(key + ".unit", "'" + s.unit + "' measures " + std::string(u.quantity) + ", but '" +
                                  s.variable + "' is declared in " + v->unit);
    }
    CsvTable table;
    try {
      table = read_csv(s.file);
    } catch (const std::exception& e) {
      c.fail(key + ".file", e.what());
    }
    std::vector<double> time, value;
    try {
      time = table.column(s.time_column);
    } catch (const std::exception& e) {
      c.fail(key + ".time_column", e.what());
    }
    try {
      value = table.column(s.column);
    } catch (const std::exception& e) {
      c.fail(key + ".column", e.what());
    }
    const double ft = find_unit(s.time_unit)->to_si;
    for (double& t : time) t *= ft;
    for (double& x : value) x *= u.to_si * s.scale;
    try {
      opt.inputs.push_back({s.variable, Signal(std::move(time), std::move(value))});
    } catch (const std::exception& e) {
      c.fail(key + ".file", s.file.string() + ": " + e.what());
    }
  }

  // The coupled variables: present, of the right causality, declared (if at all) in SI units of
  // the right quantity; every coupled input fed once.
  std::vector<std::pair<std::string, std::string>> fed;  // input, the key feeding it
  for (const InputSpec& s : lc.inputs) fed.emplace_back(s.variable, "inputs." + s.variable);
  auto coupled = [&](const std::string& key, const std::string& name, Causality causality,
                     std::string_view quantity, const char* si) {
    const Variable* v = md.find(name);
    if (!v) c.fail(key, "the FMU " + md.model_name + " has no variable '" + name + "'");
    if (v->causality != causality || v->type != VariableType::Real)
      c.fail(key, "'" + name + "' is a " + std::string(to_string(v->type)) + " " +
                      std::string(to_string(v->causality)) + ", not a Real " +
                      std::string(to_string(causality)));
    if (!v->unit.empty()) {
      const auto declared = find_unit(v->unit);
      if (declared && (declared->quantity != quantity || declared->to_si != 1.0))
        c.fail(key, "'" + name + "' is declared in " + v->unit + ", not in " + si + " (" +
                        std::string(quantity) + ")");
    }
    if (causality == Causality::Input) {
      for (const auto& [input, by] : fed)
        if (input == name)
          c.fail(key, "'" + name + "' is fed by " + by +
                          " already (an input is either tabulated or coupled, once)");
      fed.emplace_back(name, key);
    }
  };
  // A port of the FMU: the input port.<name>.force.x is there.
  auto check_port = [&](const std::string& pk, const std::string& port) {
    const std::string prefix = "port." + port + ".";
    if (md.find(prefix + "force.x")) return;
    // The ports there are: the names of the inputs port.<name>.force.x.
    std::string ports;
    for (const Variable& v : md.variables) {
      const std::string& n = v.name;
      const std::string_view tail = ".force.x";
      if (n.size() > 5 + tail.size() && n.rfind("port.", 0) == 0 &&
          n.compare(n.size() - tail.size(), tail.size(), tail) == 0)
        ports += (ports.empty() ? "" : ", ") + n.substr(5, n.size() - 5 - tail.size());
    }
    c.fail(pk, "the FMU " + md.model_name + " has no port '" + port + "' (no variable '" + prefix +
                   "force.x'; " +
                   (ports.empty() ? std::string("it has no ports") : "its ports: " + ports) + ")");
  };
  for (size_t i = 0; i < lc.couplings.size(); ++i) {
    const CouplingSpec& s = lc.couplings[i];
    const std::string key = "couplings[" + std::to_string(i) + "]";
    if (s.type == "belts") {
      // Every port named, its variables; each routing port's force fed by this coupling only.
      std::vector<std::string> done;
      for (size_t b = 0; b < s.belts.belts.size(); ++b) {
        const BeltSpec& belt = s.belts.belts[b];
        for (size_t k = 0; k < belt.points.size(); ++k) {
          const BeltPoint& p = belt.points[k];
          const std::string pk = key + ".belts[" + std::to_string(b) + "].points[" +
                                 std::to_string(k) + "]" +
                                 (p.port.empty() ? ".anchor.port" : ".port");
          const std::string& port = p.port.empty() ? p.anchor_port : p.port;
          if (port.empty()) continue;  // an absolute anchor
          check_port(pk, port);
          const std::string prefix = "port." + port + ".";
          for (const char* axis : {"x", "y", "z"}) {
            const std::string pos = prefix + "pos." + axis, vel = prefix + "vel." + axis;
            if (std::find(done.begin(), done.end(), pos) == done.end()) {
              coupled(pk, pos, Causality::Output, "length", "m");
              coupled(pk, vel, Causality::Output, "velocity", "m/s");
              done.push_back(pos);
            }
            const std::string force = prefix + "force." + axis;
            if (!p.port.empty() && std::find(done.begin(), done.end(), force) == done.end()) {
              coupled(pk, force, Causality::Input, "force", "N");
              done.push_back(force);
            }
          }
        }
      }
      try {
        opt.couplings.push_back(belts(s.belts));
      } catch (const std::invalid_argument& e) {
        c.fail("", key + "." + e.what());
      }
      continue;
    }
    SpringDamper sd;
    sd.stiffness = s.stiffness;
    sd.damping = s.damping;
    sd.anchor = s.anchor;
    if (!s.port.empty()) {
      const std::string pk = key + ".port";
      const std::string prefix = "port." + s.port + ".";
      check_port(pk, s.port);
      for (const char* axis : {"x", "y", "z"}) {
        sd.position.push_back(prefix + "pos." + axis);
        sd.velocity.push_back(prefix + "vel." + axis);
        sd.force.push_back(prefix + "force." + axis);
        coupled(pk, sd.position.back(), Causality::Output, "length", "m");
        coupled(pk, sd.velocity.back(), Causality::Output, "velocity", "m/s");
        coupled(pk, sd.force.back(), Causality::Input, "force", "N");
      }
    } else {
      sd.position = s.position;
      sd.velocity = s.velocity;
      sd.force = s.force;
      for (size_t k = 0; k < s.position.size(); ++k) {
        const std::string idx = "[" + std::to_string(k) + "]";
        coupled(key + ".position" + idx, s.position[k], Causality::Output, "length", "m");
        coupled(key + ".velocity" + idx, s.velocity[k], Causality::Output, "velocity", "m/s");
        coupled(key + ".force" + idx, s.force[k], Causality::Input, "force", "N");
      }
    }
    try {
      opt.couplings.push_back(spring_damper(sd));
    } catch (const std::invalid_argument& e) {
      c.fail(key, e.what());
    }
  }

  if (lc.outputs)
    for (size_t i = 0; i < lc.outputs->size(); ++i) {
      const std::string& name = (*lc.outputs)[i];
      const Variable* v = md.find(name);
      if (!v)
        c.fail("outputs[" + std::to_string(i) + "]",
               "the FMU " + md.model_name + " has no variable '" + name + "'");
      if (v->type == VariableType::String)
        c.fail("outputs[" + std::to_string(i) + "]", "'" + name + "' is a String");
    }

  try {
    check_run_options(md, opt);
  } catch (const std::invalid_argument& e) {
    c.fail("", e.what());
  }
  return opt;
}

}  // namespace hbm::master
