// The NBDL 15 g frontal sled case of hbm validate (validation/cases/nbdl_15g_frontal.json) rated
// against the 7 volunteers with the ISO/TS 18571 rating (hbm/rating/iso18571.hpp), issue 9.
//
// THE DATA. validation/data/nbdl_15g_frontal/ (SOURCE.md there): per channel the 7 volunteer runs
// (columns pid_*), time in ms, the value in the data's unit, in the data's frame: x forward, y
// left, z up relative to the sled (a right-handed frame; head rotation about y positive in
// flexion), displacements relative to their value at t = 0, the head acceleration in sled axes;
// except the head x displacement, which is the head CG's relative to T1 (in every run it is the
// double integral of the head and T1 x accelerations' difference to within 0.8 mm rms:
// validation/tools/nbdl_head_reference.py, the data's SOURCE.md).
// The reference of the rating is the volunteer mean, recomputed here as the mean of the 7 runs at
// each time (the files' own `mean` column agrees to 1e-5 of the unit).
//
// THE CONVERSION of the model's channels (channels.csv of hbm run: time in s, SAE J211 sled frame
// x forward, y right, z down, SI) to the data's frame and units (model_curve()):
//   head x displacement (mm) = 1000 (r(t) - r(0)), r = head.cg.pos.x - t1.pos.x  x is x; the
//     head CG's x relative to T1, as the data's channel
//   head z displacement (mm) = -1000 (head.cg.pos.z(t) - head.cg.pos.z(0))   z up = -z down
//   head y rotation (deg)    = (180/pi) (head.angle.y(t) - head.angle.y(0))  both flexion positive
//     (head.angle.y is not the J211 right-hand angle: it is defined with flexion positive, i.e. the
//     rotation about the model's +y (left) axis, the data's convention)
//   T1 x displacement (mm)   = 1000 (t1.pos.x(t) - t1.pos.x(0))
//   head x acceleration (g)  = (cos(a) head.cg.acc.x - sin(a) head.cg.acc.z) / 9.80665,
//     a = head.angle.y (rad): the head accelerometer's specific force (head local J211 frame,
//     equal to the sled axes in the reference posture) turned into sled axes by the head's pitch
//     relative to the reference posture (the head's local x is (cos a, 0, sin a) and local z is
//     (-sin a, 0, cos a) in J211 sled axes). Gravity has no x component in level sled axes, so
//     this is the inertial acceleration along the sled's x. Planar: the head's roll and yaw
//     (zero in this symmetric case up to round-off) are neglected.
// Time: the case's pulse is given on the volunteers' time base (the pulse file's time_ms), so
// the model's t is the data's t, no shift.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../csv.hpp"
#include "../kinematics_png.hpp"
#include "../plot_png.hpp"
#include "../validation_case.hpp"
#include "hbm/rating/iso18571.hpp"

namespace hbm::cli::validation {

namespace {

constexpr double kStandardGravity = 9.80665;  // m/s^2 per g

struct ChannelSpec {
  const char* key;  // the data file validation/data/nbdl_15g_frontal/nbdl_15g_frontal_<key>.csv
  const char* quantity;    // what it is
  const char* unit;        // the data's unit
  const char* conversion;  // from the model's channels (for the report)
};

const ChannelSpec kChannels[] = {
    {"head_x_disp", "head CG x displacement relative to T1 (forward +)", "mm",
     "1000 (r(t) - r(0)), r = head.cg.pos.x - t1.pos.x"},
    {"head_z_disp", "head CG z displacement (up +)", "mm",
     "-1000 (head.cg.pos.z(t) - head.cg.pos.z(0))"},
    {"head_y_rotation", "head rotation about y (flexion +)", "deg",
     "(180/pi) (head.angle.y(t) - head.angle.y(0))"},
    {"head_x_accel", "head CG x acceleration, sled axes", "g",
     "(cos(a) head.cg.acc.x - sin(a) head.cg.acc.z) / 9.80665, a = head.angle.y"},
    {"t1_x_disp", "T1 x displacement (forward +)", "mm", "1000 (t1.pos.x(t) - t1.pos.x(0))"},
    {"t1_z_disp", "T1 z displacement (up +)", "mm", "-1000 (t1.pos.z(t) - t1.pos.z(0))"},
    {"t1_y_rotation", "T1 rotation about y (flexion +)", "deg",
     "(180/pi) (t1.angle.y(t) - t1.angle.y(0))"},
    {"head_y_angular_accel", "head angular acceleration about y (flexion +)", "rad/s2",
     "-head.angacc.y"},
};

// The value of (t, y) at time t0 by linear interpolation; t0 must lie within the record.
double value_at(const std::vector<double>& t, const std::vector<double>& y, double t0,
                const std::string& what) {
  if (t.empty() || t0 < t.front() || t0 > t.back())
    throw std::runtime_error(what + ": the record does not contain t = " + std::to_string(t0) +
                             " s");
  const auto it = std::lower_bound(t.begin(), t.end(), t0);
  const size_t k = static_cast<size_t>(it - t.begin());
  if (t[k] == t0 || k == 0) return y[k];
  const double w = (t0 - t[k - 1]) / (t[k] - t[k - 1]);
  return (1.0 - w) * y[k - 1] + w * y[k];
}

// The model's channel `key` (kChannels, kReported) from channels.csv, in the data's frame and
// unit (see the top).
rating::Curve model_curve(const Table& ch, const std::string& key, const std::string& file) {
  const std::vector<double>& t = column(ch, "time", file);  // s
  rating::Curve c;
  c.t = t;
  c.y.resize(t.size());
  auto relative = [&](const std::string& name, double scale) {
    const std::vector<double>& v = column(ch, name, file);
    const double v0 = value_at(t, v, 0.0, file + " '" + name + "'");
    for (size_t i = 0; i < t.size(); ++i) c.y[i] = scale * (v[i] - v0);
  };
  // Sled-axes components of a body's specific force (m/s^2, local J211) at pitch a: x forward, z
  // up, in g.
  auto sled = [&](const char* body, const char* angle, bool up) {
    const std::vector<double>& ax = column(ch, std::string(body) + ".acc.x", file);
    const std::vector<double>& az = column(ch, std::string(body) + ".acc.z", file);
    const std::vector<double>& a = column(ch, angle, file);
    for (size_t i = 0; i < t.size(); ++i)
      c.y[i] = (up ? -(std::sin(a[i]) * ax[i] + std::cos(a[i]) * az[i])
                   : std::cos(a[i]) * ax[i] - std::sin(a[i]) * az[i]) /
               kStandardGravity;
  };
  if (key == "head_x_disp") {
    // m -> mm, J211 x forward = data x forward; the head CG relative to T1 (see the top)
    const std::vector<double>& h = column(ch, "head.cg.pos.x", file);
    const std::vector<double>& b = column(ch, "t1.pos.x", file);
    const double r0 =
        value_at(t, h, 0.0, file + " 'head.cg.pos.x'") - value_at(t, b, 0.0, file + " 't1.pos.x'");
    for (size_t i = 0; i < t.size(); ++i) c.y[i] = 1000.0 * (h[i] - b[i] - r0);
  } else if (key == "head_z_disp") {
    relative("head.cg.pos.z", -1000.0);  // m -> mm, J211 z down -> data z up
  } else if (key == "head_y_rotation") {
    relative("head.angle.y", 180.0 / std::numbers::pi);  // rad -> deg, flexion + in both
  } else if (key == "t1_x_disp") {
    relative("t1.pos.x", 1000.0);  // m -> mm
  } else if (key == "head_x_accel") {
    sled("head.cg", "head.angle.y", false);
  } else if (key == "head_z_accel") {
    sled("head.cg", "head.angle.y", true);
  } else if (key == "head_y_angular_accel") {
    const std::vector<double>& w = column(ch, "head.angacc.y", file);  // rad/s^2, J211 y right
    for (size_t i = 0; i < t.size(); ++i) c.y[i] = -w[i];
  } else if (key == "t1_z_disp") {
    relative("t1.pos.z", -1000.0);  // m -> mm, z down -> z up
  } else if (key == "t1_y_rotation") {
    relative("t1.angle.y", 180.0 / std::numbers::pi);  // rad -> deg
  } else if (key == "t1_x_accel") {
    sled("t1", "t1.angle.y", false);
  } else if (key == "t1_z_accel") {
    sled("t1", "t1.angle.y", true);
  } else {
    throw std::logic_error("model_curve: unknown channel " + key);
  }
  return c;
}

// The part of a curve within [t0, t1], the ends interpolated (the common interval of a rating).
rating::Curve clip(const rating::Curve& c, double t0, double t1) {
  rating::Curve out;
  out.t.push_back(t0);
  out.y.push_back(value_at(c.t, c.y, t0, "clip"));
  for (size_t i = 0; i < c.t.size(); ++i)
    if (c.t[i] > t0 && c.t[i] < t1) {
      out.t.push_back(c.t[i]);
      out.y.push_back(c.y[i]);
    }
  out.t.push_back(t1);
  out.y.push_back(value_at(c.t, c.y, t1, "clip"));
  return out;
}

// The channels the paper shows too but the volunteer data here does not have (issue 9: "also
// report"): the model's curve only, in the same frame (x forward, z up relative to the sled,
// flexion positive). The accelerations are the accelerometers' specific force turned into sled
// axes by the body's pitch a (rad, flexion +; the body's local J211 frame equals the sled axes in
// the reference posture: its local x is (cos a, 0, sin a) and its local z (-sin a, 0, cos a) in
// J211 sled axes), so the z ones read +1 g at rest; the angular acceleration is the head's about
// its local y (J211 y right, nose up +), negated for flexion +.
const ChannelSpec kReported[] = {
    {"head_z_accel", "head CG z acceleration, sled axes (up +, specific force)", "g",
     "-(sin(a) head.cg.acc.x + cos(a) head.cg.acc.z) / 9.80665, a = head.angle.y"},
    {"t1_x_accel", "T1 x acceleration, sled axes", "g",
     "(cos(b) t1.acc.x - sin(b) t1.acc.z) / 9.80665, b = t1.angle.y"},
    {"t1_z_accel", "T1 z acceleration, sled axes (up +, specific force)", "g",
     "-(sin(b) t1.acc.x + cos(b) t1.acc.z) / 9.80665, b = t1.angle.y"},
};

struct Volunteers {
  std::vector<double> t;               // s
  std::vector<std::string> ids;        // pid_*
  std::vector<std::vector<double>> y;  // per run, the data's unit
  std::vector<double> mean, sd;        // at each time, the data's unit (sd: sample, n - 1)
  rating::Curve curve(const std::vector<double>& v) const { return {t, v}; }
};

Volunteers read_volunteers(const std::filesystem::path& file) {
  const Table tab = read_csv(file.string());
  Volunteers v;
  for (double ms : column(tab, "time_ms", file.string())) v.t.push_back(1e-3 * ms);  // ms -> s
  for (size_t j = 0; j < tab.names.size(); ++j)
    if (tab.names[j].rfind("pid_", 0) == 0) {
      v.ids.push_back(tab.names[j]);
      v.y.push_back(tab.cols[j]);
    }
  if (v.ids.size() < 2)
    throw std::runtime_error(file.string() + ": fewer than 2 volunteer columns pid_*");
  const double n = static_cast<double>(v.ids.size());
  v.mean.assign(v.t.size(), 0.0);
  v.sd.assign(v.t.size(), 0.0);
  for (size_t i = 0; i < v.t.size(); ++i) {
    double s = 0.0;
    for (const auto& run : v.y) s += run[i];
    v.mean[i] = s / n;
    double q = 0.0;
    for (const auto& run : v.y) q += (run[i] - v.mean[i]) * (run[i] - v.mean[i]);
    v.sd[i] = std::sqrt(q / (n - 1.0));
  }
  return v;
}

struct ChannelResult {
  const ChannelSpec* spec = nullptr;
  rating::Rating model;
  std::vector<rating::Rating> volunteers;  // in the order of Volunteers::ids
  std::vector<std::string> ids;
  double median = 0.0, min = 0.0, max = 0.0;  // volunteers' R, -
  std::string median_id;
  bool goal_met = false;                        // model R >= median volunteer R
  double model_peak = 0.0, model_peak_t = 0.0;  // the data's unit, s (largest |value|)
  double mean_peak = 0.0, mean_peak_t = 0.0;    // the data's unit, s
  std::string png;                              // file name in DIR, or empty
};

void peak(const rating::Curve& c, double& v, double& t) {
  size_t k = 0;
  for (size_t i = 1; i < c.y.size(); ++i)
    if (std::fabs(c.y[i]) > std::fabs(c.y[k])) k = i;
  v = c.y[k];
  t = c.t[k];
}

nlohmann::ordered_json to_json(const rating::Rating& r) {
  nlohmann::ordered_json j;
  j["corridor"] = r.corridor;
  j["phase"] = r.phase;
  j["magnitude"] = r.magnitude;
  j["slope"] = r.slope;
  j["overall"] = r.overall;
  j["grade"] = r.grade;
  j["shift_samples"] = r.shift_samples;
  return j;
}

std::string row(const std::string& name, const rating::Rating& r) {
  return "| " + name + " | " + fmt("%.3f", r.corridor) + " | " + fmt("%.3f", r.phase) + " | " +
         fmt("%.3f", r.magnitude) + " | " + fmt("%.3f", r.slope) + " | **" +
         fmt("%.3f", r.overall) + "** | " + r.grade + " | " +
         fmt("%.1f", 1e3 * r.shift_samples * rating::kSamplePeriod) + " |\n";
}

// The head CG's and T1's paths in the sled's x-z plane (mm, the data's frame: x forward, z up),
// the model's and the 7 volunteers', as out / nbdl_15g_frontal_kinematics_trajectories.png. The
// head's x relative to the sled is its channel (relative to T1) plus T1's x. Returns the file
// name.
std::string kinematics_trajectories(const std::vector<rating::Curve>& sims,
                                    const std::vector<Volunteers>& vols,
                                    const std::filesystem::path& out) {
  auto index = [](const char* key) {
    for (size_t c = 0; c < std::size(kChannels); ++c)
      if (std::string(kChannels[c].key) == key) return c;
    throw std::logic_error(std::string("nbdl_15g_frontal: no channel ") + key);
  };
  Plot plot;
  plot.title = "Head CG and T1 paths relative to the sled, 0 - 300 ms";
  plot.x_label = "x displacement (mm, forward +)";
  plot.y_label = "z displacement (mm, up +)";
  struct Path {
    const char* x;
    const char* x_base;  // the channel x is relative to (nullptr: x is relative to the sled)
    const char* z;
    const char* who;
    std::array<unsigned char, 3> model, volunteers;
  };
  auto sum = [](std::vector<double> a, const std::vector<double>& b) {
    for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
    return a;
  };
  double x_lo = 0.0, x_hi = 0.0;
  for (const Path& p :
       {Path{"head_x_disp", "t1_x_disp", "head_z_disp", "head CG", {200, 20, 20}, {235, 160, 160}},
        Path{"t1_x_disp", nullptr, "t1_z_disp", "T1", {20, 60, 200}, {150, 175, 235}}}) {
    const Volunteers &vx = vols[index(p.x)], &vz = vols[index(p.z)];
    for (size_t k = 0; k < vx.y.size(); ++k)
      plot.lines.push_back({p.x_base ? sum(vx.y[k], vols[index(p.x_base)].y[k]) : vx.y[k], vz.y[k],
                            p.volunteers, 1, k == 0 ? std::string(p.who) + ", 7 volunteers" : ""});
    const std::vector<double>& sx = sims[index(p.x)].y;
    plot.lines.push_back({p.x_base ? sum(sx, sims[index(p.x_base)].y) : sx, sims[index(p.z)].y,
                          p.model, 3, std::string(p.who) + ", model"});
  }
  for (const PlotLine& l : plot.lines)
    for (double x : l.x) x_lo = std::min(x_lo, x), x_hi = std::max(x_hi, x);
  plot.x_min = x_lo - 10.0;
  plot.x_max = x_hi + 10.0;
  const std::string png = "nbdl_15g_frontal_kinematics_trajectories.png";
  write_plot_png(plot, out / png);
  return png;
}

// The report's kinematics: the side-view strip (from the run's animation) beside the paths, and
// a three-quarter view at 120 ms.
std::string kinematics_markdown(const Context& ctx, const std::string& trajectories) {
  std::string md =
      "\n### Kinematics\n\nSide views (seen from the left, the sled fixed) from the "
      "run's animation (`animation.glb`, hbm run), beside the head CG and T1 paths "
      "of the model (thick) and the 7 volunteers (thin):\n\n| side views, 0 - 300 "
      "ms | paths |\n|---|---|\n| ";
  std::string strip = kinematics_strip(ctx, "nbdl_15g_frontal", "nbdl_15g_frontal_kinematics.png",
                                       "NBDL 15 g frontal, side view", default_strip_times());
  if (!strip.empty() && strip.back() == '\n') strip.pop_back();
  md += strip + " | ![paths](" + trajectories + ") |\n\n";
  md += kinematics_strip(ctx, "nbdl_15g_frontal", "nbdl_15g_frontal_kinematics_frame.png",
                         "NBDL 15 g frontal", {0.12}, 0.7, 2);
  return md;
}

Section evaluate(const Context& ctx) {
  const std::filesystem::path data_dir = ctx.validation_dir / "data" / "nbdl_15g_frontal";
  const std::filesystem::path& out = ctx.out_dir;
  const std::string channels_csv = ctx.channels.at("nbdl_15g_frontal").string();
  const Table ch = read_csv(channels_csv);

  std::vector<ChannelResult> results;
  std::vector<rating::Curve> sims;
  std::vector<Volunteers> vols;
  double t_start = 0.0, t_end = 0.0;  // s, the common interval (the same for every channel)
  for (const ChannelSpec& spec : kChannels) {
    const std::filesystem::path file =
        data_dir / ("nbdl_15g_frontal_" + std::string(spec.key) + ".csv");
    vols.push_back(read_volunteers(file));
    sims.push_back(model_curve(ch, spec.key, channels_csv));
  }
  t_start = std::max(sims[0].t.front(), vols[0].t.front());
  t_end = std::min(sims[0].t.back(), vols[0].t.back());
  for (size_t c = 0; c < sims.size(); ++c) {
    t_start = std::max({t_start, sims[c].t.front(), vols[c].t.front()});
    t_end = std::min({t_end, sims[c].t.back(), vols[c].t.back()});
  }
  if (ctx.until > 0.0) {
    if (!(ctx.until > t_start))
      throw std::runtime_error("--until " + fmt("%g", 1e3 * ctx.until) +
                               " ms: not after the start of the common interval, " +
                               fmt("%g", 1e3 * t_start) + " ms");
    t_end = std::min(t_end, ctx.until);
  }
  if (!(t_end > t_start))
    throw std::runtime_error(channels_csv + ": no time in common with the volunteer data (" +
                             fmt("%g", vols[0].t.front()) + " to " + fmt("%g", vols[0].t.back()) +
                             " s)");

  for (size_t c = 0; c < sims.size(); ++c) {
    const Volunteers& v = vols[c];
    ChannelResult r;
    r.spec = &kChannels[c];
    r.ids = v.ids;
    const rating::Curve ref = clip(v.curve(v.mean), t_start, t_end);
    const rating::Curve sim = clip(sims[c], t_start, t_end);
    auto rate = [&](const rating::Curve& s, const std::string& who) {
      try {
        return rating::rate(s, ref);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(std::string(r.spec->key) + ", " + who + ": " + e.what());
      }
    };
    r.model = rate(sim, "model");
    std::vector<std::pair<double, std::string>> rs;
    for (size_t k = 0; k < v.ids.size(); ++k) {
      r.volunteers.push_back(rate(clip(v.curve(v.y[k]), t_start, t_end), v.ids[k]));
      rs.emplace_back(r.volunteers.back().overall, v.ids[k]);
    }
    std::sort(rs.begin(), rs.end());
    const size_t n = rs.size();
    // The median of an even count: the mean of the two middle ones (no volunteer is it).
    r.median = n % 2 == 1 ? rs[n / 2].first : 0.5 * (rs[n / 2 - 1].first + rs[n / 2].first);
    r.median_id = n % 2 == 1 ? rs[n / 2].second : "";
    r.min = rs.front().first;
    r.max = rs.back().first;
    r.goal_met = r.model.overall >= r.median;
    peak(sim, r.model_peak, r.model_peak_t);
    peak(ref, r.mean_peak, r.mean_peak_t);

    // The plot: the volunteers (grey), their mean and +-1 SD band, the model (red).
    const std::string png = std::string("nbdl_15g_frontal_") + r.spec->key + ".png";
    Plot plot;
    plot.title = std::string(r.spec->key) + "  R " + fmt("%.3f", r.model.overall) + " " +
                 r.model.grade + "  (median volunteer " + fmt("%.3f", r.median) + ")";
    plot.x_label = "t (ms)";
    plot.y_label = std::string(r.spec->unit);
    std::vector<double> t_ms;
    for (double t : v.t) t_ms.push_back(1e3 * t);
    std::vector<double> lo(v.t.size()), hi(v.t.size());
    for (size_t i = 0; i < v.t.size(); ++i) {
      lo[i] = v.mean[i] - v.sd[i];
      hi[i] = v.mean[i] + v.sd[i];
    }
    plot.band = {t_ms, lo, hi};
    for (size_t k = 0; k < v.y.size(); ++k)
      plot.lines.push_back({t_ms, v.y[k], {170, 170, 170}, 1, k == 0 ? "volunteers" : ""});
    plot.lines.push_back({t_ms, v.mean, {20, 60, 200}, 2, "volunteer mean, +-1 SD"});
    std::vector<double> sim_ms;
    for (double t : sims[c].t) sim_ms.push_back(1e3 * t);
    plot.lines.push_back({sim_ms, sims[c].y, {210, 30, 30}, 2, "model"});
    plot.x_min = 1e3 * t_start;
    plot.x_max = 1e3 * t_end;
    write_plot_png(plot, out / png);
    r.png = png;
    results.push_back(std::move(r));
  }

  // The reported channels: the model's curve over the same interval, its extremes, a PNG each.
  struct Reported {
    const ChannelSpec* spec;
    double max, max_t, min, min_t;  // the data's unit, s
    std::string png;
  };
  std::vector<Reported> reported;
  std::vector<std::string> not_reported;  // a channel whose columns the record does not have
  for (const ChannelSpec& spec : kReported) {
    rating::Curve full;
    try {
      full = model_curve(ch, spec.key, channels_csv);
    } catch (const std::runtime_error& e) {
      not_reported.push_back(std::string(spec.key) + ": " + e.what());
      continue;
    }
    const rating::Curve c = clip(full, t_start, t_end);
    Reported r{&spec, c.y[0], c.t[0], c.y[0], c.t[0], ""};
    for (size_t i = 1; i < c.y.size(); ++i) {
      if (c.y[i] > r.max) r.max = c.y[i], r.max_t = c.t[i];
      if (c.y[i] < r.min) r.min = c.y[i], r.min_t = c.t[i];
    }
    Plot plot;
    plot.title = std::string(spec.key) + "  (model; no volunteer data)";
    plot.x_label = "t (ms)";
    plot.y_label = spec.unit;
    std::vector<double> t_ms;
    for (double t : c.t) t_ms.push_back(1e3 * t);
    plot.lines.push_back({t_ms, c.y, {210, 30, 30}, 2, "model"});
    plot.x_min = 1e3 * t_start;
    plot.x_max = 1e3 * t_end;
    r.png = std::string("nbdl_15g_frontal_") + spec.key + ".png";
    write_plot_png(plot, out / r.png);
    reported.push_back(r);
  }

  int met = 0;
  double mean_r = 0.0;  // -, the mean model R over the rated channels (issue 22's goal: >= 0.80)
  const ChannelResult* lowest = &results.front();  // the channel of the lowest model R
  for (const ChannelResult& r : results) {
    met += r.goal_met ? 1 : 0;
    mean_r += r.model.overall / static_cast<double>(results.size());
    if (r.model.overall < lowest->model.overall) lowest = &r;
  }
  const std::string mean_line = "mean model R over the " + std::to_string(results.size()) +
                                " channels " + fmt("%.3f", mean_r) + ", lowest " +
                                fmt("%.3f", lowest->model.overall) + " (" + lowest->spec->key +
                                ").";
  Section sec;
  sec.title = "NBDL 15 g frontal: the model against the volunteers (ISO/TS 18571)";
  std::ostringstream md;
  md << "Model: `" << shown(channels_csv) << "`"
     << ". Volunteers: `validation/data/nbdl_15g_frontal/` (7 runs, Ewing & Thomas 1972, NHTSA; "
        "see SOURCE.md there). Reference of every rating: the volunteer mean (the mean of the 7 "
        "runs at each time); each volunteer is rated against it as the model is, and the goal "
        "per channel is the median volunteer's R. Common interval "
     << fmt("%g", 1e3 * t_start) << " to " << fmt("%g", 1e3 * t_end)
     << " ms (the model's t is the data's t: the case's pulse is on the volunteers' time base). "
        "R = 0.4 Z + 0.2 EP + 0.2 EM + 0.2 ES; excellent > 0.94, good >= 0.80, fair >= 0.58.\n\n"
     << "The data's frame: x forward, y left, z up relative to the sled, head rotation flexion "
        "positive; displacements relative to t = 0; the head x displacement is the head CG's "
        "relative to T1 (in every run the double integral of the head and T1 x accelerations' "
        "difference within 0.8 mm rms, `validation/tools/nbdl_head_reference.py`). The model's "
        "channels (SAE J211 sled frame x forward, y right, z down, SI) converted:\n\n"
     << "| channel | quantity | unit | from the model's channels |\n|---|---|---|---|\n";
  for (const ChannelSpec& s : kChannels)
    md << "| " << s.key << " | " << s.quantity << " | " << s.unit << " | `" << s.conversion
       << "` |\n";
  md << "\n### Summary\n\n| channel | model R | grade | median volunteer R | volunteers' R min - "
        "max | goal |\n|---|---|---|---|---|---|\n";
  for (const ChannelResult& r : results)
    md << "| " << r.spec->key << " | " << fmt("%.3f", r.model.overall) << " | " << r.model.grade
       << " | " << fmt("%.3f", r.median) << " | " << fmt("%.3f", r.min) << " - "
       << fmt("%.3f", r.max) << " | " << (r.goal_met ? "met" : "not met") << " |\n";
  md << "\n"
     << met << " of " << results.size() << " channels reach the median volunteer. " << mean_line
     << "\n";
  md << kinematics_markdown(ctx, kinematics_trajectories(sims, vols, out));
  for (const ChannelResult& r : results) {
    md << "\n### " << r.spec->key << ": " << r.spec->quantity << " (" << r.spec->unit << ")\n\n"
       << "| against the mean | Z | EP | EM | ES | R | grade | shift (ms) |\n"
       << "|---|---|---|---|---|---|---|---|\n"
       << row("**model**", r.model);
    for (size_t k = 0; k < r.ids.size(); ++k) md << row(r.ids[k], r.volunteers[k]);
    md << "\nVolunteers' R: median " << fmt("%.3f", r.median)
       << (r.median_id.empty() ? "" : " (" + r.median_id + ")") << ", min " << fmt("%.3f", r.min)
       << ", max " << fmt("%.3f", r.max)
       << ". Goal (model R >= median): " << (r.goal_met ? "met" : "not met")
       << ". Peak |value|: model " << fmt("%.4g", r.model_peak) << " " << r.spec->unit << " at "
       << fmt("%.1f", 1e3 * r.model_peak_t) << " ms, mean " << fmt("%.4g", r.mean_peak) << " "
       << r.spec->unit << " at " << fmt("%.1f", 1e3 * r.mean_peak_t)
       << " ms. Shift > 0: the model lags.\n";
    if (!r.png.empty())
      md << "\n![" << r.spec->key << "](" << r.png
         << ")\n\n(red: model; blue: volunteer mean, shaded +-1 SD; grey: the 7 volunteers)\n";
  }
  md << "\n### Reported channels (no volunteer data)\n\nThe paper shows these too; the volunteer "
        "data here does not have them, so they are the model's only, not rated.\n\n"
     << "| channel | quantity | unit | from the model's channels | max (at ms) | min (at ms) |\n"
     << "|---|---|---|---|---|---|\n";
  for (const Reported& r : reported)
    md << "| " << r.spec->key << " | " << r.spec->quantity << " | " << r.spec->unit << " | `"
       << r.spec->conversion << "` | " << fmt("%.4g", r.max) << " (" << fmt("%.1f", 1e3 * r.max_t)
       << ") | " << fmt("%.4g", r.min) << " (" << fmt("%.1f", 1e3 * r.min_t) << ") |\n";
  for (const std::string& m : not_reported) md << "\nNot reported: " << m << "\n";
  md << "\n";
  for (const Reported& r : reported) md << "![" << r.spec->key << "](" << r.png << ")\n";
  sec.markdown = md.str();

  nlohmann::ordered_json& j = sec.json;
  j["channels_csv"] = channels_csv;
  j["t_start_s"] = t_start;
  j["t_end_s"] = t_end;
  j["goals_met"] = met;
  j["mean_overall"] = mean_r;
  j["lowest_overall"] = lowest->model.overall;
  j["lowest_channel"] = lowest->spec->key;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const ChannelResult& r : results) {
    nlohmann::ordered_json c;
    c["channel"] = r.spec->key;
    c["quantity"] = r.spec->quantity;
    c["unit"] = r.spec->unit;
    c["model"] = to_json(r.model);
    nlohmann::ordered_json vs = nlohmann::ordered_json::object();
    for (size_t k = 0; k < r.ids.size(); ++k) vs[r.ids[k]] = to_json(r.volunteers[k]);
    c["volunteers"] = vs;
    c["volunteer_median_overall"] = r.median;
    c["volunteer_min_overall"] = r.min;
    c["volunteer_max_overall"] = r.max;
    c["goal_met"] = r.goal_met;
    list.push_back(c);
    sec.scores.push_back(
        {r.spec->key, "ISO/TS 18571 R against the volunteer mean", r.model.overall, r.median});
  }
  j["channels"] = list;
  nlohmann::ordered_json rep = nlohmann::ordered_json::array();
  for (const Reported& r : reported) {
    nlohmann::ordered_json c;
    c["channel"] = r.spec->key;
    c["quantity"] = r.spec->quantity;
    c["unit"] = r.spec->unit;
    c["max"] = r.max;
    c["max_time_s"] = r.max_t;
    c["min"] = r.min;
    c["min_time_s"] = r.min_t;
    rep.push_back(c);
  }
  j["reported"] = rep;

  std::ostringstream txt;
  txt << "NBDL 15 g frontal, " << fmt("%g", 1e3 * t_start) << " to " << fmt("%g", 1e3 * t_end)
      << " ms, against the volunteer mean:\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-20s %7s %7s %7s %7s %7s %-10s %9s %15s  goal\n", "channel",
                "Z", "EP", "EM", "ES", "R", "grade", "median R", "volunteers R");
  txt << line;
  for (const ChannelResult& r : results) {
    std::snprintf(line, sizeof line,
                  "  %-20s %7.4f %7.4f %7.4f %7.4f %7.4f %-10s %9.4f %7.4f-%.4f  %s\n", r.spec->key,
                  r.model.corridor, r.model.phase, r.model.magnitude, r.model.slope,
                  r.model.overall, r.model.grade.c_str(), r.median, r.min, r.max,
                  r.goal_met ? "met" : "not met");
    txt << line;
  }
  txt << met << " of " << results.size() << " channels reach the median volunteer; " << mean_line
      << "\n";
  txt << "  reported (no volunteer data):";
  for (const Reported& r : reported)
    txt << " " << r.spec->key << " " << fmt("%.3g", r.min) << " to " << fmt("%.3g", r.max) << " "
        << r.spec->unit << ";";
  txt << "\n";
  for (const std::string& m : not_reported) txt << "  not reported: " << m << "\n";
  sec.text = txt.str();
  return sec;
}

}  // namespace

Case nbdl_15g_frontal_case(const std::filesystem::path& validation_dir) {
  Case c;
  c.name = "nbdl_15g_frontal";
  c.description =
      "NBDL 15 g frontal sled (harness, rigid seat, posture maintenance on) rated "
      "against 7 volunteers";
  c.runs.push_back(
      {"nbdl_15g_frontal", validation_dir / "cases" / "nbdl_15g_frontal.json", "about 3 s"});
  c.evaluate = evaluate;
  return c;
}

}  // namespace hbm::cli::validation
