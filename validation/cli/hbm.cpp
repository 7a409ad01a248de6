// hbm: the project's command line. `hbm help` lists the commands.
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "commands.hpp"

namespace hbm::cli {

std::string option_value(const std::vector<std::string>& args, size_t& i) {
  if (i + 1 >= args.size()) throw UsageError(args[i] + " needs a value");
  return args[++i];
}

int whole_number_option(const std::string& option, const std::string& value) {
  size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || n < 1)
    throw UsageError(option + " " + value + ": not a whole number >= 1");
  return n;
}

double number_option(const std::string& option, const std::string& value) {
  size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !std::isfinite(x))
    throw UsageError(option + " needs a number, got '" + value + "'");
  return x;
}

double positive_number_option(const std::string& option, const std::string& value) {
  double x = 0.0;
  try {
    x = number_option(option, value);
  } catch (const UsageError&) {
    x = 0.0;
  }
  if (!(x > 0.0)) throw UsageError(option + " " + value + ": not a number > 0");
  return x;
}

}  // namespace hbm::cli

namespace {

void usage(std::FILE* out) {
  std::fputs(
      "usage: hbm <command> [options]\n"
      "\n"
      "commands:\n"
      "  model   build the human body model of a body size and show it\n"
      "          (hbm model --help for its options)\n"
      "  run     run a load case (JSON) through an FMU, write DIR/channels.csv\n"
      "          (hbm run CASE.json --out DIR; hbm run --help)\n"
      "  criteria injury criteria of a channels.csv (HIC, Nij, VC, NIC, ...), filtered\n"
      "          as regulations do (hbm criteria channels.csv [--json]; hbm criteria --help)\n"
      "  rate    ISO/TS 18571 rating of a simulated curve against a reference\n"
      "          (hbm rate SIM.csv REF.csv --sim-column NAME --ref-column NAME [--json])\n"
      "  validate the validation cases run in parallel and rated against their reference\n"
      "          data, written to validation/report/ (report.md, ratings.json); --check\n"
      "          compares with a record (hbm validate --help)\n"
      "  sweep   a load case over body sizes, pulse scales and parameters, the runs in\n"
      "          parallel (and across machines under mpirun), summary.csv and plots\n"
      "          (hbm sweep SWEEP.json --out DIR; hbm sweep --help)\n"
      "  help    this text\n",
      out);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    usage(stderr);
    return 2;
  }
  const std::string cmd = args.front();
  args.erase(args.begin());
  try {
    if (cmd == "model") return hbm::cli::model_command(args);
    if (cmd == "run") return hbm::cli::run_command(args);
    if (cmd == "criteria") return hbm::cli::criteria_command(args);
    if (cmd == "rate") return hbm::cli::rate_command(args);
    if (cmd == "validate") return hbm::cli::validate_command(args);
    if (cmd == "sweep") return hbm::cli::sweep_command(args);
    if (cmd == "help" || cmd == "--help" || cmd == "-h") {
      usage(stdout);
      return 0;
    }
    std::fprintf(stderr, "hbm: unknown command '%s'\n", cmd.c_str());
    usage(stderr);
    return 2;
  } catch (const hbm::cli::UsageError& e) {
    std::fprintf(stderr, "hbm %s: %s\n", cmd.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hbm %s: error: %s\n", cmd.c_str(), e.what());
    return 1;
  }
}
