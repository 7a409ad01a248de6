// The hbm subcommands.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace hbm::cli {

/// A command-line mistake (unknown option, missing or malformed value): exit status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// hbm model [--preset NAME | --sex S --stature M --mass KG --sitting-height-ratio R]
///           [--json] [--export FILE]
int model_command(const std::vector<std::string>& args);

/// hbm run CASE.json --out DIR
int run_command(const std::vector<std::string>& args);

/// hbm criteria CHANNELS.csv [--json]
int criteria_command(const std::vector<std::string>& args);

/// hbm rate SIM.csv REF.csv --sim-column NAME --ref-column NAME [--time-column NAME] [--json]
int rate_command(const std::vector<std::string>& args);

}  // namespace hbm::cli
