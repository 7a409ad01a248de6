// The validation cases of hbm validate (issue 9): what a case is, what it gives back to the
// driver (validate_command.cpp), and the list of all cases (validation_cases.cpp).
//
// A case names the load cases it needs run through the FMU (`runs`, each an hbm run of a case
// file of validation/cases/); the driver runs every run of every selected case (in parallel, one
// process and FMU instance per run) and then calls each case's `evaluate` with the channels.csv
// of its runs. A case without runs (a quasi-static component test computed with the model
// library directly) is evaluated the same way. `evaluate` writes its PNGs into ctx.out_dir and
// returns a Section: Markdown for report.md, JSON for hbm validate --json, and its Scores.
//
// SCORES are what the repository records (validation/report/ratings.json) and CI checks: a score
// that falls by more than the tolerance from its recorded value fails the check. Only quantities
// that rate agreement with reference data (higher is better, in [0, 1]) are scores: an ISO/TS
// 18571 R, the fraction of a curve inside a corridor. Reported values with no reference (rear
// impact NIC, ...) go into the Markdown and JSON only.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hbm::cli::validation {

/// One load case run through the FMU by the master (as hbm run does).
struct Run {
  std::string id;                   // unique within its case, e.g. "hub_4p3"
  std::filesystem::path case_file;  // a load case file (absolute, in validation/cases/)
  std::string about;                // wall-time hint for the progress line, e.g. "about 90 s"
};

/// What evaluate() is given.
struct Context {
  std::filesystem::path validation_dir;  // the source tree's validation/ (data, cases)
  std::filesystem::path out_dir;         // where the report and the PNGs go (exists)
  std::map<std::string, std::filesystem::path> channels;  // Run::id -> its channels.csv
  double until = 0.0;  // s: > 0, the NBDL case rates over its common interval up to this time
                       // only (hbm validate --until, a what-if); 0, over the whole record
};

/// A recorded, checked figure of agreement with reference data: higher is better, in [0, 1].
struct Score {
  std::string channel;  // unique within the case, e.g. "head_x_disp"
  std::string what;     // e.g. "ISO/TS 18571 R vs volunteer mean", "fraction inside corridor"
  double value = 0.0;   // -
  double goal = -1.0;   // the value to reach (e.g. the median volunteer's R), or < 0: none
};

/// What a case gives back.
struct Section {
  std::string title;            // the report's heading for the case
  std::string markdown;         // the case's part of report.md (below its heading; PNG links
                                // relative to out_dir)
  nlohmann::ordered_json json;  // the case's part of hbm validate --json (an object)
  std::vector<Score> scores;    // possibly empty (a case that only reports)
  std::string text;             // the case's lines of the terminal summary
};

struct Case {
  std::string name;                                 // e.g. "nbdl_15g_frontal"
  std::string description;                          // one line, for --list and the report
  std::vector<Run> runs;                            // possibly empty
  std::function<Section(const Context&)> evaluate;  // throws std::runtime_error on bad data
};

/// printf-style formatting of one number (the report's tables).
std::string fmt(const char* format, double v);

/// A path as the report shows it: relative to the source tree when inside it.
std::string shown(const std::filesystem::path& p);

/// The kinematics strip of run `run` (its animation.glb, beside its channels.csv, as hbm run
/// writes it) at `times` (s) as ctx.out_dir / png, titled `title`, viewed at `azimuth` (rad, 0 from
/// the left) and `zoom` (kinematics_png.hpp). Returns the report's Markdown: the image, or a line
/// saying why there is none (no animation beside the channels, e.g. hbm validate --channels-from).
std::string kinematics_strip(const Context& ctx, const std::string& run, const std::string& png,
                             const std::string& title, const std::vector<double>& times,
                             double azimuth = 0.0, int zoom = 1);

/// Every validation case, in report order. validation_dir: the source tree's validation/.
std::vector<Case> all_cases(const std::filesystem::path& validation_dir);

// The cases, one factory per file (validation/cli/cases/<name>.cpp).
Case nbdl_15g_frontal_case(const std::filesystem::path& validation_dir);
Case thorax_hub_case(const std::filesystem::path& validation_dir);
Case rear_impact_case(const std::filesystem::path& validation_dir);
Case spine_bending_case(const std::filesystem::path& validation_dir);
Case spine_components_case(const std::filesystem::path& validation_dir);

}  // namespace hbm::cli::validation
