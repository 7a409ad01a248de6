// Shape fits through a store; see hbm/body/shape_store.hpp.
#include "hbm/body/shape_store.hpp"

#include <atomic>
#include <bit>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

namespace hbm::body {

namespace {

std::uint64_t fit_key(const ModelData& md, const anthropometry::BodySize& size,
                      double neck_length) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64
  const auto mix = [&h](std::uint64_t v) {
    for (int i = 0; i < 8; ++i) {
      h ^= (v >> (8 * i)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  mix(md.fingerprint);
  mix(static_cast<std::uint64_t>(size.sex));
  mix(std::bit_cast<std::uint64_t>(size.stature));
  mix(std::bit_cast<std::uint64_t>(size.mass));
  mix(std::bit_cast<std::uint64_t>(size.sitting_height_ratio));
  mix(std::isnan(neck_length) ? 0x7ff8000000000000ull : std::bit_cast<std::uint64_t>(neck_length));
  return h;
}

std::string hex(std::uint64_t k) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, k >>= 4) s[static_cast<size_t>(i)] = kHex[k & 15u];
  return s;
}

// A store file's format, version 1, key and body size.
nlohmann::json file_head(const char* format, std::uint64_t key,
                         const anthropometry::BodySize& size) {
  nlohmann::json j;
  j["format"] = format;
  j["version"] = 1;
  j["key"] = hex(key);
  j["size"] = {{"sex", size.sex == anthropometry::Sex::Male ? "male" : "female"},
               {"stature", size.stature},
               {"mass", size.mass},
               {"sitting_height_ratio", size.sitting_height_ratio}};
  return j;
}

// A number of a store file: null is NaN (JSON has no NaN; nlohmann writes it as null), so that
// what to_json writes reads back (the reference body's neck measure has no target).
nlohmann::json number(double x) {
  return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x);
}
double number(const nlohmann::json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

// Fits computed by stored_fit in this process (shape_fits_computed()).
std::atomic<long> g_fits_computed{0};

nlohmann::json to_json(const ShapeFit& f, std::uint64_t key, const anthropometry::BodySize& size,
                       double neck_length) {
  nlohmann::json j = file_head("hbm.shape_fit", key, size);
  j["neck_length"] = number(neck_length);
  j["targets"] = nlohmann::json::object();
  for (const auto& [name, w] : f.targets) j["targets"][name] = w;
  j["parameters"] = f.parameters;
  j["measures"] = nlohmann::json::array();
  for (const ShapeMeasure& m : f.measures)
    j["measures"].push_back({{"name", m.name},
                             {"target_of", m.target_of},
                             {"target", number(m.target)},
                             {"achieved", number(m.achieved)}});
  j["scale"] = f.scale;
  j["rms_residual"] = number(f.rms_residual);
  j["iterations"] = f.iterations;
  return j;
}

// A fit from a store file of `key`, or nothing (a missing or unfitting file).
std::optional<ShapeFit> read_fit(const std::filesystem::path& file, std::uint64_t key) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return std::nullopt;
  try {
    std::ifstream in(file);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("format") != "hbm.shape_fit" || j.at("version") != 1 || j.at("key") != hex(key))
      return std::nullopt;
    ShapeFit f;
    for (const auto& [name, w] : j.at("targets").items()) f.targets[name] = w.get<double>();
    f.parameters = j.at("parameters").get<std::vector<double>>();
    for (const auto& m : j.at("measures"))
      f.measures.push_back({m.at("name").get<std::string>(), m.at("target_of").get<std::string>(),
                            number(m.at("target")), number(m.at("achieved"))});
    f.scale = j.at("scale").get<double>();
    f.rms_residual = number(j.at("rms_residual"));
    f.iterations = j.at("iterations").get<int>();
    for (const auto& [name, w] : f.targets)
      if (!std::isfinite(w)) return std::nullopt;
    for (double u : f.parameters)
      if (!std::isfinite(u)) return std::nullopt;
    if (!std::isfinite(f.scale) || !(f.scale > 0.0)) return std::nullopt;
    return f;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

std::mutex& cache_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::uint64_t, ShapeFit>& fit_cache() {
  static std::map<std::uint64_t, ShapeFit> c;
  return c;
}

// fit_shape of (size, neck_length) through the cache and the stores.
ShapeFit stored_fit(const ModelData& md, const anthropometry::BodySize& size, double neck_length,
                    const ShapeFitOptions& options) {
  std::mutex& mutex = cache_mutex();
  std::map<std::uint64_t, ShapeFit>& cache = fit_cache();
  const std::uint64_t key = fit_key(md, size, neck_length);
  if (options.reuse) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      const auto it = cache.find(key);
      if (it != cache.end()) return it->second;
    }
    if (auto f = read_fit(md.root / "shape_fits" / (hex(key) + ".json"), key)) {
      const std::lock_guard<std::mutex> lock(mutex);
      cache.emplace(key, *f);
      return *f;
    }
  }
  const ShapeFit f =
      fit_shape(md.skin, size, anthropometry::predict(size, md.regressions), neck_length);
  g_fits_computed.fetch_add(1, std::memory_order_relaxed);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    cache.emplace(key, f);
  }
  if (!options.write.empty()) {
    std::filesystem::create_directories(options.write);
    std::ofstream out(options.write / (hex(key) + ".json"));
    out << to_json(f, key, size, neck_length).dump(1) << "\n";
    if (!out)
      throw std::runtime_error("shape fit store: cannot write " +
                               (options.write / (hex(key) + ".json")).string());
  }
  return f;
}

}  // namespace

double stored_neck_length_target(const ModelData& md, const anthropometry::BodySize& size,
                                 const ShapeFitOptions& options) {
  // neck_length_target (shape.cpp) with the reference body's fit from the stores.
  const anthropometry::BodySize ref = neck_reference_body(size.sex, md.regressions);
  const ShapeFit f = stored_fit(md, ref, std::numeric_limits<double>::quiet_NaN(), options);
  double length = std::numeric_limits<double>::quiet_NaN();
  for (const ShapeMeasure& m : f.measures)
    if (m.name == "neck_length") length = m.achieved;
  if (!std::isfinite(length))
    throw std::logic_error("stored_neck_length_target: the reference fit reports no neck length");
  const auto& v2c = md.regressions.of(size.sex).regression("vertex_to_cervicale");
  return length * v2c(cervical_reference_body(size, md.regressions)) / v2c(ref);
}

long shape_fits_computed() {
  return g_fits_computed.load(std::memory_order_relaxed);
}

ShapeFit body_shape_fit(const ModelData& md, const anthropometry::BodySize& size,
                        const ShapeFitOptions& options) {
  return stored_fit(md, size, stored_neck_length_target(md, size, options), options);
}

namespace {

std::uint64_t volume_key(const ModelData& md, const anthropometry::BodySize& size) {
  // The fit's key of the size with a neck length no fit has (-1 m): another domain.
  return fit_key(md, size, -1.0);
}

std::map<std::uint64_t, std::vector<double>>& volume_cache() {
  static std::map<std::uint64_t, std::vector<double>> c;
  return c;
}

}  // namespace

bool read_volume_integrals(const ModelData& md, const anthropometry::BodySize& size,
                           std::vector<double>& values, const ShapeFitOptions& options) {
  if (!options.reuse) return false;
  const std::uint64_t key = volume_key(md, size);
  {
    const std::lock_guard<std::mutex> lock(cache_mutex());
    const auto it = volume_cache().find(key);
    if (it != volume_cache().end()) {
      values = it->second;
      return true;
    }
  }
  const std::filesystem::path file = md.root / "shape_fits" / (hex(key) + ".volume.json");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return false;
  try {
    std::ifstream in(file);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("format") != "hbm.volume_integrals" || j.at("version") != 1 || j.at("key") != hex(key))
      return false;
    std::vector<double> v = j.at("values").get<std::vector<double>>();
    for (double x : v)
      if (!std::isfinite(x)) return false;
    const std::lock_guard<std::mutex> lock(cache_mutex());
    volume_cache().emplace(key, v);
    values = std::move(v);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

void store_volume_integrals(const ModelData& md, const anthropometry::BodySize& size,
                            const std::vector<double>& values, const ShapeFitOptions& options) {
  const std::uint64_t key = volume_key(md, size);
  {
    const std::lock_guard<std::mutex> lock(cache_mutex());
    volume_cache().emplace(key, values);
  }
  if (options.write.empty()) return;
  nlohmann::json j = file_head("hbm.volume_integrals", key, size);
  j["layout"] =
      "per segment of segment_table(): cells, sum of centres (3, m), sum of outer products (9, "
      "m^2, row-major); then the volume (m^3)";
  j["values"] = values;
  std::filesystem::create_directories(options.write);
  const std::filesystem::path file = options.write / (hex(key) + ".volume.json");
  std::ofstream out(file);
  out << j.dump(1) << "\n";
  if (!out) throw std::runtime_error("volume integral store: cannot write " + file.string());
}

void clear_shape_fit_cache() {
  const std::lock_guard<std::mutex> lock(cache_mutex());
  fit_cache().clear();
  volume_cache().clear();
}

std::string shape_fit_file_name(const ModelData& md, const anthropometry::BodySize& size,
                                double neck_length) {
  return hex(fit_key(md, size, neck_length)) + ".json";
}

}  // namespace hbm::body
