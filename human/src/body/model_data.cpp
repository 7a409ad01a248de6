#include "hbm/body/model_data.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <iterator>
#include <mutex>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "hbm/data_dir.hpp"
#include "hbm/forces/joint_resistance_io.hpp"

namespace hbm::body {

namespace {
std::filesystem::path checked(const std::filesystem::path& root, const char* relative) {
  const std::filesystem::path p = root / relative;
  if (!std::filesystem::exists(p))
    throw std::runtime_error("model data file not found: " + p.string());
  return p;
}

nlohmann::json read_json(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read model data file " + p.string());
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("model data file " + p.string() + ": malformed JSON: " + e.what());
  }
}
}  // namespace

std::vector<InVivoFactors> in_vivo_factors_from_json(const nlohmann::json& j,
                                                     const std::string& what) {
  auto fail = [&](const std::string& key, const std::string& why) {
    throw std::invalid_argument(what + ": " + key + " " + why);
  };
  if (!j.is_object()) fail("(top level)", "must be an object");
  for (const auto& [k, v] : j.items()) {
    (void)v;
    if (k != "format" && k != "version" && k != "description" && k != "source" && k != "regions")
      fail("'" + k + "'",
           "is not a key of hbm.in_vivo_factors (format, version, description, "
           "source, regions)");
  }
  if (!j.contains("format") || j["format"] != "hbm.in_vivo_factors")
    fail("'format'", "must be \"hbm.in_vivo_factors\"");
  if (!j.contains("version") || j["version"] != 1) fail("'version'", "must be 1");
  if (!j.contains("regions") || !j["regions"].is_object()) fail("'regions'", "must be an object");
  std::vector<InVivoFactors> out;
  for (const auto& [region, r] : j["regions"].items()) {
    const std::string at = "'regions." + region + "'";
    if (!r.is_object()) fail(at, "must be an object");
    InVivoFactors f;
    f.region = region;
    for (const auto& [k, v] : r.items()) {
      if (k != "stiffness" && k != "damping" && k != "hysteresis")
        fail(at + " key '" + k + "'", "is not one of stiffness, damping, hysteresis");
      if (!v.is_number()) fail(at + "." + k, "must be a number");
    }
    for (const char* k : {"stiffness", "damping"}) {
      if (!r.contains(k)) fail(at + "." + k, "is missing");
      const double x = r[k].get<double>();
      if (!std::isfinite(x) || x <= 0.0 || x > 100.0)
        fail(at + "." + k + " = " + std::to_string(x), "must be in (0, 100]");
      (std::string(k) == "stiffness" ? f.stiffness : f.damping) = x;
    }
    if (r.contains("hysteresis")) {
      f.hysteresis = r["hysteresis"].get<double>();
      if (!std::isfinite(f.hysteresis) ||
          (f.hysteresis != -1.0 && (f.hysteresis < 0.0 || f.hysteresis > 0.95)))
        fail(at + ".hysteresis = " + std::to_string(f.hysteresis),
             "must be in [0, 0.95], or -1 (the law's own)");
    }
    out.push_back(f);
  }
  return out;
}

namespace {

// FNV-1a 64 (offset basis 14695981039346656037, prime 1099511628211) of every regular file under
// root: its path relative to root, its size and its bytes, in sorted path order.
std::uint64_t directory_fingerprint(const std::filesystem::path& root) {
  std::vector<std::filesystem::path> files;
  // seated_starts/ and shape_fits/ are left out: they hold results computed from the rest
  // (hbm/sim/occupant.hpp's seated-start stores, hbm/body/shape_store.hpp), keyed by this
  // fingerprint.
  for (auto it = std::filesystem::recursive_directory_iterator(root);
       it != std::filesystem::recursive_directory_iterator(); ++it) {
    if (it.depth() == 0 && it->is_directory() &&
        (it->path().filename() == "seated_starts" || it->path().filename() == "shape_fits")) {
      it.disable_recursion_pending();
      continue;
    }
    // Documentation (*.md, *.txt, LICENSE*) is left out too: the model does not read it, and
    // the FMU's resources/ (this folder with a README.txt) and the project's folder then have
    // the same fingerprint, so that the stores serve both.
    const std::string name = it->path().filename().string();
    const std::string ext = it->path().extension().string();
    if (ext == ".md" || ext == ".txt" || name.rfind("LICENSE", 0) == 0) continue;
    if (it->is_regular_file()) files.push_back(std::filesystem::relative(it->path(), root));
  }
  std::sort(files.begin(), files.end());
  std::uint64_t h = 14695981039346656037ull;
  const auto mix = [&h](const char* p, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(p[i]);
      h *= 1099511628211ull;
    }
  };
  std::vector<char> buf;
  for (const auto& f : files) {
    const std::string name = f.generic_string();
    mix(name.data(), name.size() + 1);
    std::ifstream in(root / f, std::ios::binary);
    buf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    const std::uint64_t n = buf.size();
    mix(reinterpret_cast<const char*>(&n), sizeof n);
    mix(buf.data(), buf.size());
  }
  return h;
}

// load_model_data with the directory's fingerprint already computed.
std::shared_ptr<const ModelData> load(const std::filesystem::path& root,
                                      std::uint64_t fingerprint) {
  auto d = std::make_shared<ModelData>();
  d->root = root;
  d->fingerprint = fingerprint;
  d->regressions =
      anthropometry::load_regressions(checked(root, "anthropometry/ansur2_regressions.json"));
  d->skin = skin::load_template(root / "skin");
  for (const char* file : {"joint_resistance/spine.json", "joint_resistance/limbs.json",
                           "shoulder/girdle_joint_resistance.json"})
    for (auto& j : forces::load_joint_resistances(checked(root, file)).joints)
      d->joints.push_back(std::move(j));
  d->scapula = load_scapula_restraint_data(checked(root, "shoulder/scapula_restraints.json"));
  try {
    d->skin_law = contact::contact_law_from_json(read_json(checked(root, "contact/skin.json")),
                                                 (root / "contact/skin.json").string());
    d->in_vivo =
        in_vivo_factors_from_json(read_json(checked(root, "joint_resistance/in_vivo.json")),
                                  (root / "joint_resistance/in_vivo.json").string());
    d->chin_chest_law =
        contact::contact_law_from_json(read_json(checked(root, "contact/chin_chest.json")),
                                       (root / "contact/chin_chest.json").string());
    d->webbing = contact::belt_material_from_json(read_json(checked(root, "belts/webbing.json")),
                                                  (root / "belts/webbing.json").string());
    try {
      d->thorax =
          forces::thorax_data_from_json(read_json(checked(root, "thorax/thorax.json")).dump());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument((root / "thorax/thorax.json").string() + ": " + e.what());
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  return d;
}

}  // namespace

std::shared_ptr<const ModelData> load_model_data(const std::filesystem::path& root) {
  if (!std::filesystem::is_directory(root))
    throw std::runtime_error("model data directory not found: " + root.string());
  return load(root, directory_fingerprint(root));
}

std::shared_ptr<const ModelData> shared_model_data(const std::filesystem::path& root) {
  if (!std::filesystem::is_directory(root))
    throw std::runtime_error("model data directory not found: " + root.string());
  static std::mutex mutex;
  static std::deque<std::shared_ptr<const ModelData>> entries;
  const std::uint64_t key = directory_fingerprint(root);
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& e : entries)
      if (e->fingerprint == key) return e;
  }
  auto d = load(root, key);
  std::lock_guard<std::mutex> lock(mutex);
  if (entries.size() >= 4) entries.pop_front();
  entries.push_back(d);
  return d;
}

const std::shared_ptr<const ModelData>& default_model_data() {
  static const std::shared_ptr<const ModelData> data = load_model_data(data_dir());
  return data;
}

}  // namespace hbm::body
