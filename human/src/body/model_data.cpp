#include "hbm/body/model_data.hpp"

#include <algorithm>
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

namespace {

// FNV-1a 64 (offset basis 14695981039346656037, prime 1099511628211) of every regular file under
// root: its path relative to root, its size and its bytes, in sorted path order.
std::uint64_t directory_fingerprint(const std::filesystem::path& root) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file()) files.push_back(std::filesystem::relative(e.path(), root));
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
