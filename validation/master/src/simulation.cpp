#include "hbm/master/simulation.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <stdexcept>

namespace hbm::master {

const std::vector<double>& Recording::channel(std::string_view name) const {
  for (size_t j = 0; j < names.size(); ++j)
    if (names[j] == name) return values[j];
  throw std::invalid_argument("no recorded channel '" + std::string(name) + "'");
}

std::vector<double> fixed_schedule(double start, double stop, double h) {
  if (!std::isfinite(start) || !std::isfinite(stop) || !(stop > start))
    throw std::invalid_argument("stop time " + std::to_string(stop) +
                                " s must be after the start time " + std::to_string(start) + " s");
  if (!std::isfinite(h) || !(h > 0.0))
    throw std::invalid_argument("communication step " + std::to_string(h) + " s must be > 0");
  const double span = stop - start;
  const double steps = span / h;
  if (steps > 1e9) throw std::invalid_argument("more than 1e9 communication steps");
  // Whole steps, a last shorter one only if the span is not a multiple (within round-off).
  auto n = static_cast<size_t>(std::llround(steps));
  if (std::fabs(static_cast<double>(n) * h - span) > 1e-9 * span)
    n = static_cast<size_t>(std::ceil(steps));
  std::vector<double> t(n + 1);
  for (size_t i = 0; i < n; ++i) t[i] = start + static_cast<double>(i) * h;
  t[n] = stop;
  return t;
}

namespace {

std::vector<double> schedule_of(const RunOptions& opt) {
  if (opt.communication_points.empty())
    return fixed_schedule(opt.start_time, opt.stop_time, opt.step);
  return opt.communication_points;
}

bool equal_steps(const std::vector<double>& t) {
  const double h0 = t[1] - t[0];
  for (size_t i = 1; i + 1 < t.size(); ++i)
    if (std::fabs((t[i + 1] - t[i]) - h0) > 1e-9 * h0) return false;
  return true;
}

}  // namespace

void check_run_options(const ModelDescription& md, const RunOptions& opt) {
  if (!md.co_simulation) throw std::invalid_argument("the FMU has no co-simulation interface");
  const std::vector<double> t = schedule_of(opt);
  if (!opt.communication_points.empty()) {
    if (t.size() < 2) throw std::invalid_argument("communication_points: fewer than two points");
    for (size_t i = 0; i < t.size(); ++i) {
      if (!std::isfinite(t[i]))
        throw std::invalid_argument("communication_points[" + std::to_string(i) +
                                    "] is not finite");
      if (i > 0 && !(t[i] > t[i - 1]))
        throw std::invalid_argument("communication_points[" + std::to_string(i) +
                                    "] = " + std::to_string(t[i]) + " s does not increase");
    }
    if (t.front() != opt.start_time || t.back() != opt.stop_time)
      throw std::invalid_argument(
          "communication_points must run from start_time to stop_time exactly");
  }
  if (!md.co_simulation->can_handle_variable_communication_step_size && !equal_steps(t))
    throw std::invalid_argument(
        "the communication steps are not all equal, but the FMU " + md.model_name +
        " does not declare canHandleVariableCommunicationStepSize (for a fixed step, make "
        "stop_time - start_time a multiple of step)");
  std::set<std::string> seen;
  for (const auto& [name, value] : opt.parameters) {
    const Variable* v = md.find(name);
    if (!v) throw std::invalid_argument("parameter '" + name + "': no such variable in the FMU");
    if (v->causality != Causality::Parameter && v->causality != Causality::Input)
      throw std::invalid_argument("parameter '" + name + "': the variable's causality is " +
                                  std::string(to_string(v->causality)) +
                                  ", not parameter or input");
    if (v->variability == Variability::Constant)
      throw std::invalid_argument("parameter '" + name + "': a constant cannot be set");
    const bool is_string = std::holds_alternative<std::string>(value);
    if (is_string != (v->type == VariableType::String))
      throw std::invalid_argument("parameter '" + name + "': the variable is a " +
                                  std::string(to_string(v->type)) + ", the value a " +
                                  (is_string ? "string" : "number"));
    if (!seen.insert(name).second)
      throw std::invalid_argument("parameter '" + name + "' is set twice");
  }
  seen.clear();
  for (const InputSignal& in : opt.inputs) {
    const Variable* v = md.find(in.variable);
    if (!v) throw std::invalid_argument("input '" + in.variable + "': no such variable in the FMU");
    if (v->causality != Causality::Input || v->type != VariableType::Real)
      throw std::invalid_argument("input '" + in.variable + "': the variable is a " +
                                  std::string(to_string(v->type)) + " " +
                                  std::string(to_string(v->causality)) + ", not a Real input");
    if (in.signal.time().empty())
      throw std::invalid_argument("input '" + in.variable + "': an empty signal");
    if (!seen.insert(in.variable).second)
      throw std::invalid_argument("input '" + in.variable + "' is fed twice");
  }
  // seen: the tabulated inputs. Every coupled input is fed by one coupling only.
  std::set<std::string> coupled;
  for (size_t k = 0; k < opt.couplings.size(); ++k) {
    const Coupling& c = opt.couplings[k];
    const std::string where = "coupling[" + std::to_string(k) + "]";
    if (!c.update) throw std::invalid_argument(where + ": no update function");
    for (const std::string& name : c.reads) {
      const Variable* v = md.find(name);
      if (!v)
        throw std::invalid_argument(where + ": read '" + name + "': no such variable in the FMU");
      if (v->causality != Causality::Output || v->type != VariableType::Real)
        throw std::invalid_argument(where + ": read '" + name + "': the variable is a " +
                                    std::string(to_string(v->type)) + " " +
                                    std::string(to_string(v->causality)) + ", not a Real output");
    }
    for (const std::string& name : c.writes) {
      const Variable* v = md.find(name);
      if (!v)
        throw std::invalid_argument(where + ": write '" + name + "': no such variable in the FMU");
      if (v->causality != Causality::Input || v->type != VariableType::Real)
        throw std::invalid_argument(where + ": write '" + name + "': the variable is a " +
                                    std::string(to_string(v->type)) + " " +
                                    std::string(to_string(v->causality)) + ", not a Real input");
      if (seen.count(name))
        throw std::invalid_argument(where + ": write '" + name +
                                    "': the input is also fed by a table (input '" + name +
                                    "'); an input is either tabulated or coupled");
      if (!coupled.insert(name).second)
        throw std::invalid_argument(where + ": write '" + name +
                                    "': the input is written by another coupling already");
    }
  }
  if (opt.outputs) {
    seen.clear();
    for (const std::string& name : *opt.outputs) {
      const Variable* v = md.find(name);
      if (!v) throw std::invalid_argument("output '" + name + "': no such variable in the FMU");
      if (v->type == VariableType::String)
        throw std::invalid_argument("output '" + name + "': a String cannot be recorded");
      if (!seen.insert(name).second)
        throw std::invalid_argument("output '" + name + "' is listed twice");
    }
  }
}

Recording simulate(const Fmu& fmu, const RunOptions& opt) {
  const ModelDescription& md = fmu.description();
  check_run_options(md, opt);
  const std::vector<double> t = schedule_of(opt);
  const bool interpolate = fmu.co_simulation().can_interpolate_inputs;

  // What is recorded, grouped by type.
  Recording rec;
  std::vector<const Variable*> recorded;
  if (opt.outputs) {
    for (const std::string& n : *opt.outputs) recorded.push_back(&md.variable(n));
  } else {
    for (const Variable& v : md.variables)
      if (v.causality == Causality::Output && v.type != VariableType::String)
        recorded.push_back(&v);
  }
  std::vector<fmi2ValueReference> real_vr, int_vr, bool_vr;
  std::vector<size_t> real_col, int_col, bool_col;
  for (size_t j = 0; j < recorded.size(); ++j) {
    const Variable& v = *recorded[j];
    rec.names.push_back(v.name);
    rec.units.push_back(v.unit);
    if (v.type == VariableType::Real) {
      real_vr.push_back(v.value_reference);
      real_col.push_back(j);
    } else if (v.type == VariableType::Boolean) {
      bool_vr.push_back(v.value_reference);
      bool_col.push_back(j);
    } else {
      int_vr.push_back(v.value_reference);
      int_col.push_back(j);
    }
  }
  rec.values.assign(recorded.size(), {});
  for (auto& c : rec.values) c.reserve(t.size());
  rec.time.reserve(t.size());

  std::vector<fmi2ValueReference> in_vr;
  for (const InputSignal& in : opt.inputs)
    in_vr.push_back(md.variable(in.variable).value_reference);
  std::vector<double> in_val(in_vr.size()), in_der(in_vr.size());
  const std::vector<int> order(in_vr.size(), 1);

  // The couplings: value references, buffers and a fresh copy of each update per run. The
  // writes start from the values the instance is given before initialization (a parameter
  // setting them, else the start value, else 0).
  struct Coupled {
    std::vector<fmi2ValueReference> read_vr, write_vr;
    std::vector<double> read, write;
    std::function<void(double, std::span<const double>, std::span<double>)> update;
  };
  std::vector<Coupled> couplings;
  for (const Coupling& c : opt.couplings) {
    Coupled k;
    for (const std::string& n : c.reads) k.read_vr.push_back(md.variable(n).value_reference);
    for (const std::string& n : c.writes) {
      const Variable& v = md.variable(n);
      k.write_vr.push_back(v.value_reference);
      double x0 = 0.0;
      if (v.start) x0 = std::strtod(v.start->c_str(), nullptr);
      for (const auto& [name, value] : opt.parameters)
        if (name == n) x0 = std::get<double>(value);
      k.write.push_back(x0);
    }
    k.read.resize(k.read_vr.size());
    k.update = c.update;
    couplings.push_back(std::move(k));
  }

  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  const auto wall0 = Clock::now();
  {
    Instance inst(fmu, opt.instance_name, opt.log);
    const auto wall1 = Clock::now();
    rec.wall_time_instantiate = seconds(wall0, wall1);

    std::vector<double> rv(real_vr.size());
    std::vector<int> iv(int_vr.size()), bv(bool_vr.size());
    auto record = [&](double time) {
      if (!real_vr.empty()) inst.get_real(real_vr, rv);
      if (!int_vr.empty()) inst.get_integer(int_vr, iv);
      if (!bool_vr.empty()) inst.get_boolean(bool_vr, bv);
      rec.time.push_back(time);
      for (size_t k = 0; k < real_col.size(); ++k) rec.values[real_col[k]].push_back(rv[k]);
      for (size_t k = 0; k < int_col.size(); ++k) rec.values[int_col[k]].push_back(iv[k]);
      for (size_t k = 0; k < bool_col.size(); ++k)
        rec.values[bool_col[k]].push_back(bv[k] != 0 ? 1.0 : 0.0);
    };
    auto set_inputs = [&](double t0, double t1) {
      if (in_vr.empty()) return;
      for (size_t k = 0; k < in_vr.size(); ++k) in_val[k] = opt.inputs[k].signal.at(t0);
      inst.set_real(in_vr, in_val);
      if (interpolate && t1 > t0) {
        for (size_t k = 0; k < in_vr.size(); ++k) in_der[k] = opt.inputs[k].signal.secant(t0, t1);
        inst.set_real_input_derivatives(in_vr, order, in_der);
      }
    };

    auto update_couplings = [&](double time) {
      for (Coupled& k : couplings) {
        if (!k.read_vr.empty()) inst.get_real(k.read_vr, k.read);
        k.update(time, k.read, k.write);
      }
      // Set after every update: the couplings are Jacobi-type, all of them read at t_i.
      for (Coupled& k : couplings)
        if (!k.write_vr.empty()) inst.set_real(k.write_vr, k.write);
    };

    inst.setup_experiment(t.front(), t.back(), opt.tolerance);
    for (const auto& [name, value] : opt.parameters) {
      if (const double* x = std::get_if<double>(&value))
        inst.set(name, *x);
      else
        inst.set(name, std::get<std::string>(value));
    }
    inst.enter_initialization_mode();
    set_inputs(t.front(), t.front());
    inst.exit_initialization_mode();
    const auto wall2 = Clock::now();
    rec.wall_time_initialize = seconds(wall1, wall2);
    record(t.front());
    for (size_t i = 0; i + 1 < t.size(); ++i) {
      set_inputs(t[i], t[i + 1]);
      update_couplings(t[i]);
      inst.do_step(t[i], t[i + 1] - t[i]);
      record(t[i + 1]);
      if (opt.progress) opt.progress(t[i + 1], t.back());
    }
    rec.wall_time_simulate = seconds(wall2, Clock::now());
    inst.terminate();
  }
  rec.wall_time = seconds(wall0, Clock::now());
  return rec;
}

namespace {
void append_number(std::string& out, double x) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, ec == std::errc() ? p : buf);
}
}  // namespace

void write_csv(const Recording& rec, const std::filesystem::path& file) {
  std::ofstream f(file, std::ios::binary);
  if (!f) throw std::runtime_error("cannot write " + file.string());
  std::string line = "time";
  for (const std::string& n : rec.names) line += "," + n;
  line += '\n';
  f << line;
  for (size_t i = 0; i < rec.time.size(); ++i) {
    line.clear();
    append_number(line, rec.time[i]);
    for (const auto& c : rec.values) {
      line += ',';
      append_number(line, c[i]);
    }
    line += '\n';
    f << line;
  }
  f.close();
  if (!f) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace hbm::master
