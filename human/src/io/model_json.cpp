#include "hbm/io/model_json.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "hbm/forces/joint_resistance_io.hpp"

namespace hbm::io {

namespace {

using Json = nlohmann::ordered_json;

Json vec3(const Vec3& v) {
  return Json::array({v.x(), v.y(), v.z()});
}
Json mat3(const Mat3& m) {
  Json rows = Json::array();
  for (int r = 0; r < 3; ++r) rows.push_back(Json::array({m(r, 0), m(r, 1), m(r, 2)}));
  return rows;
}

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw std::invalid_argument("model file: " + where + ": " + what);
}

// Rejects keys outside `allowed` and `optional`; every key of `allowed` must exist.
void check_keys(const Json& j, const std::string& where, std::initializer_list<const char*> allowed,
                std::initializer_list<const char*> optional = {}) {
  if (!j.is_object()) fail(where, "expected an object");
  std::set<std::string> ok(allowed.begin(), allowed.end());
  ok.insert(optional.begin(), optional.end());
  for (const auto& [k, v] : j.items())
    if (!ok.count(k)) fail(where, "unknown key '" + k + "'");
  for (const char* k : allowed)
    if (!j.contains(k)) fail(where, std::string("missing key '") + k + "'");
}

constexpr const char* kResistanceDescription =
    "lumped joint resistance of this model's joints; laws, axes, signs, frame and reference: "
    "hbm/forces/joint_resistance.hpp";

double number(const Json& j, const std::string& where) {
  if (!j.is_number()) fail(where, "expected a number");
  return j.get<double>();
}

Vec3 read_vec3(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where, "expected an array of 3 numbers");
  return Vec3(number(j[0], where), number(j[1], where), number(j[2], where));
}

Mat3 read_mat3(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where, "expected 3 rows of 3 numbers");
  Mat3 m;
  for (int r = 0; r < 3; ++r) m.row(r) = read_vec3(j[static_cast<size_t>(r)], where).transpose();
  return m;
}

JointType joint_type_of(const std::string& s, const std::string& where) {
  for (JointType t : {JointType::Fixed, JointType::Revolute, JointType::Prismatic,
                      JointType::Spherical, JointType::Free})
    if (joint_type_name(t) == s) return t;
  fail(where, "unknown joint type '" + s + "' (fixed, revolute, prismatic, spherical, free)");
}

std::string text(const Json& j, const std::string& where) {
  if (!j.is_string()) fail(where, "expected a string");
  return j.get<std::string>();
}

}  // namespace

Json model_to_json(const Model& m, const std::vector<forces::JointResistance>& resistance) {
  Json bodies = Json::array();
  for (int i = 0; i < m.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const Transform& X = m.joint_placement[k];
    const Inertia& I = m.inertia[k];
    Json joint;
    joint["type"] = std::string(joint_type_name(m.joint_type[k]));
    joint["name"] = m.joint_name[k];
    joint["rotation"] = mat3(X.E);
    joint["origin"] = vec3(X.r);
    joint["axis"] = vec3(m.joint_axis[k]);
    Json inertia;
    inertia["mass"] = I.m;
    inertia["first_moment"] = vec3(I.h);
    inertia["inertia_about_origin"] = mat3(I.I);
    Json b;
    b["name"] = m.body_name[k];
    b["parent"] = m.parent[k] < 0 ? std::string() : m.body_name[static_cast<size_t>(m.parent[k])];
    b["joint"] = joint;
    b["inertia"] = inertia;
    bodies.push_back(b);
  }
  Json landmarks = Json::array();
  for (const auto& l : m.landmarks)
    landmarks.push_back({{"name", l.name},
                         {"body", m.body_name[static_cast<size_t>(l.body)]},
                         {"point", vec3(l.point)}});
  Json j;
  j["format"] = "hbm-model";
  j["version"] = 1;
  j["units"] = "SI: m, kg, s, rad; see hbm/io/model_json.hpp for each field's frame";
  j["bodies"] = bodies;
  j["landmarks"] = landmarks;
  if (!resistance.empty()) {
    const forces::ResistanceSet bound(m, resistance);  // throws naming a joint that does not bind
    j["joint_resistance"] = forces::to_json({kResistanceDescription, resistance});
  }
  return j;
}

ModelFile model_file_from_json(const Json& j) {
  check_keys(j, "top level", {"format", "version", "units", "bodies", "landmarks"},
             {"joint_resistance"});
  if (j["format"] != "hbm-model") fail("format", "expected \"hbm-model\"");
  if (j["version"] != 1) fail("version", "expected 1, got " + j["version"].dump());
  if (!j["bodies"].is_array()) fail("bodies", "expected an array");
  ModelBuilder b;
  for (size_t i = 0; i < j["bodies"].size(); ++i) {
    const Json& jb = j["bodies"][i];
    const std::string where = "bodies[" + std::to_string(i) + "]";
    check_keys(jb, where, {"name", "parent", "joint", "inertia"});
    const std::string name = text(jb["name"], where + ".name");
    const std::string w = "body '" + name + "'";
    const Json& jj = jb["joint"];
    check_keys(jj, w + " joint", {"type", "name", "rotation", "origin", "axis"});
    const Json& ji = jb["inertia"];
    check_keys(ji, w + " inertia", {"mass", "first_moment", "inertia_about_origin"});
    BodySpec s;
    s.name = name;
    s.parent = text(jb["parent"], w + " parent");
    s.joint = joint_type_of(text(jj["type"], w + " joint type"), w + " joint type");
    s.joint_name = text(jj["name"], w + " joint name");
    s.placement.E = read_mat3(jj["rotation"], w + " joint rotation");
    s.placement.r = read_vec3(jj["origin"], w + " joint origin");
    s.axis = read_vec3(jj["axis"], w + " joint axis");
    s.inertia.m = number(ji["mass"], w + " mass");
    s.inertia.h = read_vec3(ji["first_moment"], w + " first_moment");
    s.inertia.I = read_mat3(ji["inertia_about_origin"], w + " inertia_about_origin");
    b.add_body(s);
  }
  if (!j["landmarks"].is_array()) fail("landmarks", "expected an array");
  for (size_t i = 0; i < j["landmarks"].size(); ++i) {
    const Json& jl = j["landmarks"][i];
    const std::string where = "landmarks[" + std::to_string(i) + "]";
    check_keys(jl, where, {"name", "body", "point"});
    b.add_landmark(text(jl["name"], where + ".name"), text(jl["body"], where + ".body"),
                   read_vec3(jl["point"], where + ".point"));
  }
  ModelFile f{b.build(), {}};
  if (j.contains("joint_resistance")) {
    try {
      f.resistance = forces::joint_resistance_from_json(j["joint_resistance"]).joints;
      const forces::ResistanceSet bound(f.model, f.resistance);  // names, kinds, sizes
    } catch (const std::invalid_argument& e) {
      fail("joint_resistance", e.what());
    }
  }
  return f;
}

Model model_from_json(const Json& j) {
  return model_file_from_json(j).model;
}

std::string write_model(const Model& model,
                        const std::vector<forces::JointResistance>& resistance) {
  return model_to_json(model, resistance).dump(2) + "\n";
}

ModelFile read_model_file(const std::string& t) {
  Json j;
  try {
    j = Json::parse(t);
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("model file: not valid JSON: ") + e.what());
  }
  return model_file_from_json(j);
}

Model read_model(const std::string& t) {
  return read_model_file(t).model;
}

void save_model(const Model& model, const std::filesystem::path& path,
                const std::vector<forces::JointResistance>& resistance) {
  const std::string text = write_model(model, resistance);  // throws before the file is opened
  std::ofstream f(path);
  if (!f) throw std::runtime_error("cannot write the model file " + path.string());
  f << text;
  if (!f) throw std::runtime_error("error writing the model file " + path.string());
}

ModelFile load_model_file(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open the model file " + path.string());
  std::stringstream ss;
  ss << f.rdbuf();
  return read_model_file(ss.str());
}

Model load_model(const std::filesystem::path& path) {
  return load_model_file(path).model;
}

}  // namespace hbm::io
