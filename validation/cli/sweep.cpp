// hbm sweep's file, expansion, load cases, metrics and summaries (sweep.hpp).
#include "sweep.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "commands.hpp"
#include "criteria.hpp"
#include "process_pool.hpp"

#include "hbm/anthropometry/population.hpp"

namespace hbm::cli::sweep {

namespace {

std::string shown(const Json& v) {
  if (v.is_string()) return "'" + v.get<std::string>() + "'";
  return v.dump();
}

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw UsageError(key + ": " + what);
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

void keys(const Json& o, const std::string& key, const std::vector<std::string>& known) {
  if (!o.is_object()) fail(key, "must be an object, got " + shown(o));
  for (const auto& [k, v] : o.items())
    if (std::find(known.begin(), known.end(), k) == known.end())
      fail(key.empty() ? k : key + "." + k,
           "unknown key '" + k + "' (known keys: " + join(known) + ")");
}

double number(const Json& v, const std::string& key) {
  if (!v.is_number()) fail(key, "must be a number, got " + shown(v));
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(key, "must be finite, got " + shown(v));
  return x;
}

double positive(const Json& v, const std::string& key) {
  const double x = number(v, key);
  if (!(x > 0.0)) fail(key, "must be > 0, got " + shown(v));
  return x;
}

std::string text(const Json& v, const std::string& key) {
  if (!v.is_string()) fail(key, "must be a string, got " + shown(v));
  return v.get<std::string>();
}

const Json& list(const Json& v, const std::string& key) {
  if (!v.is_array() || v.empty()) fail(key, "must be a non-empty list, got " + shown(v));
  return v;
}

anthropometry::Sex sex_of(const Json& v, const std::string& key) {
  const std::string s = text(v, key);
  if (s == "male") return anthropometry::Sex::Male;
  if (s == "female") return anthropometry::Sex::Female;
  fail(key, "unknown sex '" + s + "' (male or female)");
}

std::string custom_label(const anthropometry::BodySize& b) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s_%.3gm_%.3gkg_%.3g",
                std::string(anthropometry::to_string(b.sex)).c_str(), b.stature, b.mass,
                b.sitting_height_ratio);
  return buf;
}

Body body_entry(const Json& e, const std::string& key) {
  keys(e, key, {"preset", "sex", "stature", "mass", "sitting_height_ratio", "label"});
  Body b;
  if (e.contains("preset")) {
    for (const char* k : {"sex", "stature", "mass", "sitting_height_ratio"})
      if (e.contains(k))
        fail(key, std::string("both preset and ") + k + " given (a preset, or a custom size of " +
                      "sex, stature, mass and sitting_height_ratio)");
    b.preset = text(e["preset"], key + ".preset");
    try {
      b.size = anthropometry::preset(b.preset);
    } catch (const std::invalid_argument& x) {
      fail(key + ".preset", x.what());
    }
    b.label = b.preset;
  } else {
    for (const char* k : {"sex", "stature", "mass", "sitting_height_ratio"})
      if (!e.contains(k))
        fail(key, std::string("no ") + k +
                      " (a custom size needs sex, stature, mass and sitting_height_ratio; or "
                      "give a preset)");
    b.size.sex = sex_of(e["sex"], key + ".sex");
    b.size.stature = number(e["stature"], key + ".stature");
    b.size.mass = number(e["mass"], key + ".mass");
    b.size.sitting_height_ratio = number(e["sitting_height_ratio"], key + ".sitting_height_ratio");
    b.label = custom_label(b.size);
  }
  if (e.contains("label")) b.label = text(e["label"], key + ".label");
  return b;
}

std::vector<Body> bodies(const Json& v, const std::string& key) {
  std::vector<Body> out;
  if (v.is_array()) {
    list(v, key);
    for (size_t i = 0; i < v.size(); ++i)
      out.push_back(body_entry(v[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }
  if (!v.is_object() || v.size() != 1)
    fail(key, "must be a list of body sizes, {\"grid\": {...}} or {\"population\": {...}}, got " +
                  shown(v));
  keys(v, key, {"grid", "population"});
  if (v.contains("grid")) {
    const std::string k = key + ".grid";
    const Json& g = v["grid"];
    keys(g, k, {"sex", "stature", "mass", "sitting_height_ratio"});
    for (const char* n : {"sex", "stature", "mass", "sitting_height_ratio"})
      if (!g.contains(n)) fail(k, std::string("no ") + n + " (a grid needs all four lists)");
    const Json &sx = list(g["sex"], k + ".sex"), &st = list(g["stature"], k + ".stature"),
               &ms = list(g["mass"], k + ".mass"),
               &sh = list(g["sitting_height_ratio"], k + ".sitting_height_ratio");
    for (size_t a = 0; a < sx.size(); ++a)
      for (size_t b = 0; b < st.size(); ++b)
        for (size_t c = 0; c < ms.size(); ++c)
          for (size_t d = 0; d < sh.size(); ++d) {
            Body y;
            y.size.sex = sex_of(sx[a], k + ".sex[" + std::to_string(a) + "]");
            y.size.stature = number(st[b], k + ".stature[" + std::to_string(b) + "]");
            y.size.mass = number(ms[c], k + ".mass[" + std::to_string(c) + "]");
            y.size.sitting_height_ratio =
                number(sh[d], k + ".sitting_height_ratio[" + std::to_string(d) + "]");
            y.label = custom_label(y.size);
            out.push_back(y);
          }
    return out;
  }
  const std::string k = key + ".population";
  const Json& p = v["population"];
  keys(p, k, {"source", "n", "seed", "sex"});
  for (const char* n : {"source", "n", "seed"})
    if (!p.contains(n)) fail(k, std::string("no ") + n);
  const std::string source = text(p["source"], k + ".source");
  if (source != "ANSUR II") fail(k + ".source", "unknown source '" + source + "' (ANSUR II)");
  if (!p["n"].is_number_integer() || p["n"].get<long long>() < 1)
    fail(k + ".n", "must be a whole number >= 1, got " + shown(p["n"]));
  if (!p["seed"].is_number_integer() || p["seed"].get<long long>() < 0)
    fail(k + ".seed", "must be a whole number >= 0, got " + shown(p["seed"]));
  const std::string sex = p.contains("sex") ? text(p["sex"], k + ".sex") : "both";
  if (sex != "male" && sex != "female" && sex != "both")
    fail(k + ".sex", "unknown sex '" + sex + "' (male, female or both)");
  try {
    for (const auto& s : anthropometry::sample_ansur2(static_cast<int>(p["n"].get<long long>()),
                                                      p["seed"].get<std::uint64_t>(), sex)) {
      Body y;
      y.size = s.size;
      y.label = s.id;
      out.push_back(y);
    }
  } catch (const std::invalid_argument& x) {
    fail(k, x.what());
  }
  return out;
}

// The base load case's JSON with its file paths absolute.
Json read_base(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UsageError("base: cannot open " + file.string());
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception& e) {
    throw UsageError(file.string() + ": not JSON: " + e.what());
  }
  if (!j.is_object()) throw UsageError(file.string() + ": a load case must be a JSON object");
  const std::filesystem::path dir = std::filesystem::absolute(file).parent_path();
  auto absolute = [&](Json& v) {
    if (v.is_string()) v = (dir / v.get<std::string>()).lexically_normal().string();
  };
  if (j.contains("fmu")) absolute(j["fmu"]);
  if (j.contains("inputs") && j["inputs"].is_object())
    for (auto& [k, in_spec] : j["inputs"].items())
      if (in_spec.is_object() && in_spec.contains("file")) absolute(in_spec["file"]);
  if (j.contains("couplings") && j["couplings"].is_array())
    for (auto& c : j["couplings"])
      if (c.is_object() && c.contains("webbing")) absolute(c["webbing"]);
  return j;
}

const char* kBodyParameters[] = {"body.preset", "body.sex", "body.stature", "body.mass",
                                 "body.sitting_height_ratio"};

// s with its line breaks as " | " (carriage returns dropped).
std::string one_line(const std::string& s) {
  std::string o;
  for (char c : s)
    if (c == '\n')
      o += " | ";
    else if (c != '\r')
      o += c;
  return o;
}

std::string csv_cell(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v.get<double>());
    return buf;
  }
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  s = one_line(s);
  if (s.find_first_of(",\"") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string md_cell(const Json& v) {
  std::string s;
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
    s = buf;
  } else if (v.is_string()) {
    s = v.get<std::string>();
  } else {
    s = csv_cell(v);
  }
  std::string o;
  for (char c : s)
    o += c == '\n' ? std::string(" ") : c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

// The summary's table: header and cells per row.
std::vector<std::vector<Json>> table(const Sweep& s, const std::vector<Row>& rows) {
  std::set<std::string> present;
  for (const Row& r : rows)
    if (r.result.contains("metrics"))
      for (const auto& [k, v] : r.result["metrics"].items()) present.insert(k);
  std::vector<std::string> metrics;
  for (const auto& m : metric_columns())
    if (present.count(m) != 0) metrics.push_back(m);
  std::vector<std::vector<Json>> t;
  std::vector<Json> head = {"run"};
  for (const auto& c : s.columns) head.push_back(c);
  head.push_back("status");
  for (const auto& m : metrics) head.push_back(m);
  head.push_back("wall_time_s");
  head.push_back("message");
  t.push_back(head);
  std::vector<const Row*> sorted;
  for (const Row& r : rows) sorted.push_back(&r);
  std::sort(sorted.begin(), sorted.end(),
            [](const Row* a, const Row* b) { return a->index < b->index; });
  for (const Row* r : sorted) {
    const Run& run = s.runs.at(r->index);
    std::vector<Json> row = {run.id};
    for (const Json& v : varied_values(s, run)) row.push_back(v);
    row.push_back(r->result.value("status", "failed"));
    for (const auto& m : metrics) {
      const Json& ms = r->result.contains("metrics") ? r->result["metrics"] : Json::object();
      row.push_back(ms.contains(m) ? ms[m] : Json());
    }
    row.push_back(r->result.contains("wall_time_s") ? r->result["wall_time_s"] : Json());
    row.push_back(r->result.value("message", ""));
    t.push_back(row);
  }
  return t;
}

}  // namespace

Sweep parse_sweep(const Json& j, const std::filesystem::path& file) {
  keys(j, "", {"description", "base", "stop_time", "step", "combine", "vary"});
  Sweep s;
  s.file = file;
  if (j.contains("description")) s.description = text(j["description"], "description");
  if (!j.contains("base")) fail("base", "missing (the base load case, relative to the sweep file)");
  s.base =
      (std::filesystem::absolute(file).parent_path() / text(j["base"], "base")).lexically_normal();
  if (!std::filesystem::is_regular_file(s.base))
    fail("base", "no file '" + j["base"].get<std::string>() + "' (" + s.base.string() + ")");
  if (j.contains("combine")) {
    s.combine = text(j["combine"], "combine");
    if (s.combine != "grid" && s.combine != "zip")
      fail("combine", "unknown value '" + s.combine + "' (grid or zip)");
  }
  s.base_case = read_base(s.base);
  if (j.contains("stop_time")) s.base_case["stop_time"] = positive(j["stop_time"], "stop_time");
  if (j.contains("step")) s.base_case["step"] = positive(j["step"], "step");
  if (!j.contains("vary")) fail("vary", "missing (body, pulse_scale and/or parameters)");
  const Json& vary = j["vary"];
  keys(vary, "vary", {"body", "pulse_scale", "parameters"});
  if (vary.empty()) fail("vary", "empty (body, pulse_scale and/or parameters)");

  // The dimensions, slowest first: body, pulse_scale, the parameters in file order.
  std::vector<Body> body;
  std::vector<double> scales;
  std::vector<std::pair<std::string, std::vector<Json>>> params;
  std::vector<std::pair<std::string, size_t>> dims;  // key, length
  if (vary.contains("body")) {
    body = bodies(vary["body"], "vary.body");
    dims.push_back({"vary.body", body.size()});
    s.columns.insert(s.columns.end(),
                     {"body", "sex", "stature_m", "mass_kg", "sitting_height_ratio"});
  }
  if (vary.contains("pulse_scale")) {
    const Json& l = list(vary["pulse_scale"], "vary.pulse_scale");
    for (size_t i = 0; i < l.size(); ++i)
      scales.push_back(positive(l[i], "vary.pulse_scale[" + std::to_string(i) + "]"));
    bool sled = false;
    if (s.base_case.contains("inputs") && s.base_case["inputs"].is_object())
      for (const auto& [k, v] : s.base_case["inputs"].items())
        sled = sled || k.rfind("sled.", 0) == 0;
    if (!sled)
      fail("vary.pulse_scale",
           "the base case " + s.base.string() + " has no input whose variable starts with 'sled.'");
    dims.push_back({"vary.pulse_scale", scales.size()});
    s.columns.push_back("pulse_scale");
  }
  if (vary.contains("parameters")) {
    const Json& p = vary["parameters"];
    if (!p.is_object() || p.empty())
      fail("vary.parameters", "must be a non-empty object {name: [values]}, got " + shown(p));
    for (const auto& [name, values] : p.items()) {
      const std::string k = "vary.parameters." + name;
      if (name.rfind("body.", 0) == 0)
        fail(k, "vary the body size with vary.body (presets, sizes, a grid or a population)");
      list(values, k);
      std::vector<Json> vs;
      for (size_t i = 0; i < values.size(); ++i) {
        const Json& v = values[i];
        if (!v.is_number() && !v.is_boolean() && !v.is_string())
          fail(k + "[" + std::to_string(i) + "]",
               "must be a number, boolean or string, got " + shown(v));
        vs.push_back(v);
      }
      params.push_back({name, vs});
      dims.push_back({k, vs.size()});
      s.columns.push_back(name);
    }
  }

  size_t total = 1;
  if (s.combine == "zip") {
    for (const auto& d : dims)
      if (d.second != dims.front().second)
        fail("combine", "zip needs lists of equal lengths: " + dims.front().first + " has " +
                            std::to_string(dims.front().second) + " values, " + d.first + " " +
                            std::to_string(d.second));
    total = dims.front().second;
  } else {
    for (const auto& d : dims) total *= d.second;
  }
  const int width = total > 9999 ? static_cast<int>(std::to_string(total).size()) : 4;
  for (size_t n = 0; n < total; ++n) {
    // The index along each dimension: the last one fastest (grid), or n itself (zip).
    std::vector<size_t> at(dims.size(), n);
    if (s.combine == "grid") {
      size_t rest = n;
      for (size_t d = dims.size(); d-- > 0;) {
        at[d] = rest % dims[d].second;
        rest /= dims[d].second;
      }
    }
    Run r;
    char id[32];
    std::snprintf(id, sizeof id, "run_%0*zu", width, n + 1);
    r.id = id;
    size_t d = 0;
    if (!body.empty()) r.body = body[at[d++]];
    if (!scales.empty()) r.pulse_scale = scales[at[d++]];
    for (const auto& [name, vs] : params) r.parameters.push_back({name, vs[at[d++]]});
    s.runs.push_back(r);
  }
  return s;
}

Sweep read_sweep(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw UsageError(file.string() + ": cannot open the sweep file");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception& e) {
    throw UsageError(file.string() + ": not JSON: " + e.what());
  }
  try {
    return parse_sweep(j, file);
  } catch (const UsageError& e) {
    throw UsageError(file.string() + ": " + e.what());
  }
}

std::vector<Json> varied_values(const Sweep& s, const Run& r) {
  std::vector<Json> v;
  if (r.body) {
    v.push_back(r.body->label);
    v.push_back(std::string(anthropometry::to_string(r.body->size.sex)));
    v.push_back(r.body->size.stature);
    v.push_back(r.body->size.mass);
    v.push_back(r.body->size.sitting_height_ratio);
  }
  if (r.pulse_scale) v.push_back(*r.pulse_scale);
  for (const auto& [name, value] : r.parameters) v.push_back(value);
  if (v.size() != s.columns.size()) throw std::logic_error("sweep: a run's values and columns");
  return v;
}

Json case_json(const Sweep& s, const Run& r, const std::filesystem::path& fmu) {
  Json c = s.base_case;
  if (!fmu.empty()) c["fmu"] = std::filesystem::absolute(fmu).lexically_normal().string();
  if (!c.contains("parameters")) c["parameters"] = Json::object();
  Json& p = c["parameters"];
  if (r.body) {
    for (const char* k : kBodyParameters) p.erase(k);
    p["body.preset"] = r.body->preset;
    if (r.body->preset.empty()) {
      p["body.sex"] = std::string(anthropometry::to_string(r.body->size.sex));
      p["body.stature"] = r.body->size.stature;
      p["body.mass"] = r.body->size.mass;
      p["body.sitting_height_ratio"] = r.body->size.sitting_height_ratio;
    }
  }
  if (r.pulse_scale && c.contains("inputs"))
    for (auto& [k, in] : c["inputs"].items())
      if (k.rfind("sled.", 0) == 0 && in.is_object()) {
        const double base =
            in.contains("scale") && in["scale"].is_number() ? in["scale"].get<double>() : 1.0;
        in["scale"] = base * *r.pulse_scale;
      }
  for (const auto& [name, value] : r.parameters) p[name] = value;
  return c;
}

std::string case_hash(const Json& c) {
  const std::string s = c.dump();
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a 64 offset basis
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ull;  // FNV prime
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

const std::vector<std::string>& metric_columns() {
  static const std::vector<std::string> m = {"hic15",
                                             "hic36",
                                             "head_a3ms_g",
                                             "nij_max",
                                             "neck_tension_max_n",
                                             "chest_deflection_max_m",
                                             "vc_max",
                                             "nic_max",
                                             "femur_force_max_n",
                                             "t1_acc_max_m_s2",
                                             "pelvis_acc_max_m_s2",
                                             "head_x_excursion_m",
                                             "head_z_excursion_m",
                                             "t1_x_excursion_m",
                                             "pelvis_x_excursion_m",
                                             "head_angle_y_max_rad",
                                             "head_acc_max_m_s2",
                                             "chest_acc_max_m_s2"};
  return m;
}

Json run_metrics(const Table& t, const std::string& file) {
  const Json crit = injury_criteria(t, file);
  Json m = Json::object();
  for (const auto& k : metric_columns())
    if (crit.contains(k) && crit[k].is_number()) m[k] = crit[k];
  auto max_rise = [&](const char* name, const char* key) {
    const std::vector<double>* c = t.col(name);
    if (c == nullptr || c->empty()) return;
    double best = 0.0;
    for (double x : *c) best = std::max(best, x - c->front());
    m[key] = best;
  };
  max_rise("head.cg.pos.x", "head_x_excursion_m");
  if (const std::vector<double>* z = t.col("head.cg.pos.z"); z != nullptr && !z->empty()) {
    double best = 0.0;
    for (double x : *z)
      if (std::fabs(x - z->front()) > std::fabs(best)) best = x - z->front();
    m["head_z_excursion_m"] = best;
  }
  max_rise("t1.pos.x", "t1_x_excursion_m");
  max_rise("pelvis.pos.x", "pelvis_x_excursion_m");
  if (const std::vector<double>* a = t.col("head.angle.y"); a != nullptr && !a->empty())
    m["head_angle_y_max_rad"] = *std::max_element(a->begin(), a->end());
  auto resultant_max = [&](const std::string& pre, const char* key) {
    const auto *x = t.col(pre + ".x"), *y = t.col(pre + ".y"), *z = t.col(pre + ".z");
    if (x == nullptr || y == nullptr || z == nullptr || x->empty()) return;
    double best = 0.0;
    for (size_t i = 0; i < x->size(); ++i)
      best = std::max(best, std::sqrt((*x)[i] * (*x)[i] + (*y)[i] * (*y)[i] + (*z)[i] * (*z)[i]));
    m[key] = best;
  };
  resultant_max("head.cg.acc", "head_acc_max_m_s2");
  resultant_max("chest.acc", "chest_acc_max_m_s2");
  // In metric_columns() order.
  Json ordered = Json::object();
  for (const auto& k : metric_columns())
    if (m.contains(k)) ordered[k] = m[k];
  return ordered;
}

std::string failure_message(const std::filesystem::path& log, const std::string& how) {
  // The lines that report an error (the FMU's fmi2Error/fmi2Fatal messages, hbm run's "error:"),
  // the last three of them.
  std::ifstream in(log, std::ios::binary);
  std::string line;
  std::vector<std::string> errors;
  while (std::getline(in, line)) {
    if (line.find('\r') != std::string::npos) line = line.substr(line.rfind('\r') + 1);
    std::string low = line;
    for (char& c : low) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (low.find("error") != std::string::npos || low.find("fatal") != std::string::npos)
      errors.push_back(line);
  }
  std::string found;
  for (size_t i = errors.size() > 3 ? errors.size() - 3 : 0; i < errors.size(); ++i)
    found += (found.empty() ? "" : " | ") + errors[i];
  if (found.empty()) found = one_line(tail(log, 3));
  return found + " (" + how + ")";
}

std::string summary_csv(const Sweep& s, const std::vector<Row>& rows) {
  std::string out;
  for (const auto& row : table(s, rows)) {
    std::string line;
    for (size_t i = 0; i < row.size(); ++i) {
      if (i > 0) line += ',';
      line += csv_cell(row[i]);
    }
    out += line + "\n";
  }
  return out;
}

std::string summary_md(const Sweep& s, const std::vector<Row>& rows) {
  size_t ok = 0, resumed = 0;
  for (const Row& r : rows) {
    ok += r.result.value("status", "") == "ok" ? 1 : 0;
    resumed += r.resumed ? 1 : 0;
  }
  std::ostringstream md;
  md << "# Sweep " << s.file.filename().string() << "\n\n";
  if (!s.description.empty()) md << s.description << "\n\n";
  md << "Base load case: `"
     << std::filesystem::relative(s.base, s.file.parent_path()).generic_string()
     << "` (relative to the sweep file); " << s.runs.size() << " runs (" << s.combine << "): " << ok
     << " ok, " << rows.size() - ok << " failed";
  if (resumed > 0) md << " (" << resumed << " from an earlier invocation, not run again)";
  md << ". Written by `hbm sweep`; every figure from running the model (SAE J211 axes, SI).\n\n";
  const auto t = table(s, rows);
  for (size_t r = 0; r < t.size(); ++r) {
    md << "|";
    for (const Json& c : t[r]) md << " " << md_cell(c) << " |";
    md << "\n";
    if (r == 0) {
      md << "|";
      for (size_t i = 0; i < t[r].size(); ++i) md << "---|";
      md << "\n";
    }
  }
  return md.str();
}

void write_atomically(const std::filesystem::path& file, const std::string& text) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary);
    f << text;
    f.close();
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace hbm::cli::sweep
