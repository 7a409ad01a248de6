// The model's data, read from one data directory (human/data/ in the source tree, the FMU's
// resources/ folder): everything build_human and the occupant read from files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hbm/anthropometry/regressions.hpp"
#include "hbm/body/shoulder.hpp"
#include "hbm/contact/belt.hpp"
#include "hbm/contact/penalty.hpp"
#include "hbm/forces/joint_resistance.hpp"
#include "hbm/forces/thorax.hpp"
#include "hbm/skin/skin.hpp"

namespace hbm::body {

/// The lumped in-vivo factors of one region's joint laws (joint_resistance/in_vivo.json): the
/// living spine's laws are the in-vitro laws of `joints` with their loads times `stiffness`, their
/// damping times `damping` and, where `hysteresis` >= 0, their hysteresis energy fraction set to
/// it (sim::OccupantConfig::in_vivo_laws applies them; the identification that found them and
/// its bounds: validation/tools/identify.py, validation/identification/).
struct InVivoFactors {
  std::string region;        // a sim::ResistanceRegion id: "cervical_rotation", ...
  double stiffness = 1.0;    // 1, factor on the loads, in (0, 100]
  double damping = 1.0;      // 1, factor on the damping, in (0, 100]
  double hysteresis = -1.0;  // 1 (eta), in [0, 0.95]; -1: the law's own
};

/// Reads joint_resistance/in_vivo.json: {"format": "hbm.in_vivo_factors", "version": 1,
/// "description": "...", "source": "...", "regions": {"<region>": {"stiffness": k, "damping": c,
/// "hysteresis": eta}, ...}} ("hysteresis" optional, -1 if absent). Throws std::invalid_argument
/// naming `what` and the key for an unknown or missing key, a wrong type or a value out of range
/// (the region names are checked by the occupant, which knows them).
std::vector<InVivoFactors> in_vivo_factors_from_json(const nlohmann::json& j,
                                                     const std::string& what);

/// Immutable once loaded; share it between models built from the same directory.
struct ModelData {
  std::filesystem::path root;                   // the data directory it was read from
  anthropometry::RegressionSet regressions;     // anthropometry/ansur2_regressions.json
  skin::SkinTemplate skin;                      // skin/ (mesh, morph targets, rig)
  std::vector<forces::JointResistance> joints;  // unscaled, in file order: joint_resistance/
                                                // spine.json, limbs.json, then
                                                // shoulder/girdle_joint_resistance.json
  ScapulaRestraintData scapula;                 // shoulder/scapula_restraints.json
  contact::ContactLaw skin_law;                 // contact/skin.json: the skin's contact stress
  contact::ContactLaw chin_chest_law;           // contact/chin_chest.json: the chin on the chest
  contact::BeltMaterial webbing;                // belts/webbing.json: belt force-strain
  forces::ThoraxData thorax;                    // thorax/thorax.json: the flexible thorax
  std::vector<InVivoFactors> in_vivo;           // joint_resistance/in_vivo.json
  std::uint64_t fingerprint = 0;  // FNV-1a 64 of every file under root but seated_starts/,
                                  // shape_fits/ and the documentation (*.md, *.txt, LICENSE*)
                                  // (sorted paths and their bytes): equal data, equal fingerprint
                                  // (the seated-start and shape-fit caches and stores)
};

/// Reads every file of the model data from `root`. Throws std::runtime_error naming the missing
/// or malformed file (the full path).
std::shared_ptr<const ModelData> load_model_data(const std::filesystem::path& root);

/// load_model_data through a process-wide cache keyed by the directory's fingerprint (every
/// file's path and bytes: a changed file is read afresh), at most 4 entries. Thread-safe.
std::shared_ptr<const ModelData> shared_model_data(const std::filesystem::path& root);

/// The data of hbm::data_dir() (the environment variable HBM_DATA_DIR, else the directory
/// compiled in), read once per process on first use (thread-safe); for the command line and
/// the tests. The FMU never uses it: it reads its own resources/ through load_model_data.
const std::shared_ptr<const ModelData>& default_model_data();

}  // namespace hbm::body
