// The master algorithm: one FMU instance run over a communication-point schedule with tabulated
// inputs and coupled models (coupling.hpp), its outputs recorded at every communication point.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "hbm/master/coupling.hpp"
#include "hbm/master/fmu.hpp"
#include "hbm/master/signal.hpp"

namespace hbm::master {

/// A parameter value: a number (Real, Integer, Enumeration, Boolean as 0/1) or a string.
using ParameterValue = std::variant<double, std::string>;

/// A tabulated signal fed to a Real input of the FMU.
struct InputSignal {
  std::string variable;  ///< the FMU input's name
  Signal signal;         ///< time in s, value in the input's SI unit
};

struct RunOptions {
  double start_time = 0.0;  ///< s
  double stop_time = 0.0;   ///< s
  /// Fixed communication step (s), used when communication_points is empty. A span that is not
  /// a multiple of it ends with one shorter step (only for an FMU that handles variable steps).
  double step = 0.0;
  /// An explicit schedule (s): strictly increasing, from start_time to stop_time. Unequal steps
  /// need canHandleVariableCommunicationStepSize.
  std::vector<double> communication_points;
  std::vector<std::pair<std::string, ParameterValue>> parameters;  ///< set before initialization
  std::vector<InputSignal> inputs;
  /// Coupled models (explicit, one step delay: see coupling.hpp), called in this order at every
  /// communication point but the last. An input is fed by a table or by one coupling, not both.
  std::vector<Coupling> couplings;
  /// Variables recorded (Real, Integer, Enumeration or Boolean); nullopt: every output.
  std::optional<std::vector<std::string>> outputs;
  std::optional<double> tolerance;  ///< relative, passed to fmi2SetupExperiment
  std::string instance_name = "hbm";
  LogSink log;  ///< the FMU's log messages
  /// Called after every communication step with the time reached and the stop time (s).
  std::function<void(double t, double stop_time)> progress;
};

/// The recorded channels.
struct Recording {
  std::vector<std::string> names;           ///< the recorded variables
  std::vector<std::string> units;           ///< their declared units ("" if none)
  std::vector<double> time;                 ///< s, every communication point
  std::vector<std::vector<double>> values;  ///< values[j][i]: names[j] at time[i], SI
  double wall_time = 0.0;                   ///< s, instantiate to free
  double wall_time_instantiate = 0.0;       ///< s, of it: fmi2Instantiate
  double wall_time_initialize = 0.0;        ///< s, of it: the parameters set, then
                                            ///< fmi2EnterInitializationMode to
                                            ///< fmi2ExitInitializationMode (model, seated start)
  double wall_time_simulate = 0.0;          ///< s, of it: the first fmi2DoStep to the last

  /// The channel of that name; throws std::invalid_argument naming it if there is none.
  const std::vector<double>& channel(std::string_view name) const;
};

/// The communication points from start to stop with step h (s), computed as start + i h (no
/// accumulated round-off), the last one exactly stop.
std::vector<double> fixed_schedule(double start, double stop, double h);

/// Checks the options against the FMU (names, causalities, types, schedule, capabilities)
/// without running anything; throws std::invalid_argument naming the offending variable or
/// setting.
void check_run_options(const ModelDescription& md, const RunOptions& opt);

/// Runs the FMU: instantiate, setup experiment, parameters, initialization with the inputs at the
/// start time (coupled inputs keep their start values there), outputs read, then at every
/// communication point t_i: tabulated inputs set to their values at t_i (and, when the FMU can
/// interpolate inputs, their first derivatives to the slope of the table over [t_i, t_i+1] by
/// fmi2SetRealInputDerivatives), the couplings' reads got at t_i, their updates called and their
/// writes set (held over the step), fmi2DoStep(t_i, t_i+1 - t_i), outputs read. A recorded input
/// shows at t_i+1 the value set for the step that ended there. Terminates and frees the instance.
/// Throws what check_run_options throws, FmiError, or what a coupling's update throws.
Recording simulate(const Fmu& fmu, const RunOptions& opt);

/// Writes the recording as CSV: a header "time,<name>,...", then one line per communication
/// point (shortest round-trip decimal numbers). Throws std::runtime_error naming the file.
void write_csv(const Recording& rec, const std::filesystem::path& file);

}  // namespace hbm::master
