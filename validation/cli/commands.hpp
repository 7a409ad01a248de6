// The hbm subcommands.
#pragma once

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace hbm::cli {

/// A command-line mistake (unknown option, missing or malformed value): exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The value after the option args[i] (advances i to it); UsageError "OPTION needs a value" when
/// args[i] is the last argument.
std::string option_value(const std::vector<std::string>& args, size_t& i);

/// The value of a command-line option that takes a whole number >= 1 (--jobs, --workers);
/// UsageError "OPTION VALUE: not a whole number >= 1" otherwise.
int whole_number_option(const std::string& option, const std::string& value);

/// The value of a command-line option that takes a finite number (hbm model --stature ...);
/// UsageError "OPTION needs a number, got 'VALUE'" otherwise.
double number_option(const std::string& option, const std::string& value);

/// The value of a command-line option that takes a finite number > 0 (hbm validate --until);
/// UsageError "OPTION VALUE: not a number > 0" otherwise.
double positive_number_option(const std::string& option, const std::string& value);

/// hbm model [--preset NAME | --sex S --stature M --mass KG --sitting-height-ratio R]
///           [--json] [--export FILE]
int model_command(const std::vector<std::string>& args);

/// hbm run CASE.json --out DIR
int run_command(const std::vector<std::string>& args);

/// What hbm run writes besides the channels.
struct RunCaseOptions {
  bool animation = true;         // out_dir/animation.glb (the FMU's animation.file)
  std::filesystem::path frames;  // non-empty: frames/kinematics.png, drawn from the animation
};

/// The work of hbm run: the load case through its FMU (fmu_override: another .fmu, or empty),
/// writes out_dir/channels.csv, channels_isomme.csv, fmu.log and (options) animation.glb and the
/// kinematics strip, prints the summary (peaks, wall time, the files written) to `report`.
/// Returns the path of channels.csv.
std::filesystem::path run_case(const std::string& case_file, const std::string& out_dir,
                               const std::string& fmu_override, std::FILE* report,
                               const RunCaseOptions& options = {});

/// hbm validate [--out DIR] [--json] [--case NAME]... [--jobs N] [--record FILE] [--check FILE]
///              [--readme FILE] [--readme-check FILE] [--channels-from CHANNELS.csv] [--fmu FILE]
int validate_command(const std::vector<std::string>& args);

/// hbm sweep SWEEP.json --out DIR [--workers N] [--fmu FILE] [--list] [--retry-failed]
int sweep_command(const std::vector<std::string>& args);

/// hbm criteria CHANNELS.csv [--json]
int criteria_command(const std::vector<std::string>& args);

/// hbm rate SIM.csv REF.csv --sim-column NAME --ref-column NAME [--time-column NAME] [--json]
int rate_command(const std::vector<std::string>& args);

}  // namespace hbm::cli
