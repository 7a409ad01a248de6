// Running (causal) injury criteria: the criteria of hbm/injury/criteria.hpp updated one sample at
// a time, as a co-simulation importer sees them at every communication point (the HumanBody FMU's
// injury.* outputs). FMI-free: a plain state struct (RunningCriteriaState, serializable) and the
// update function.
//
// WHAT DIFFERS FROM THE POST-PROCESSED CRITERIA (hbm criteria, criteria.hpp on the whole record):
//   * FILTERING. Each channel is filtered with its regulation class (criteria.hpp k*Cfc) by ONE
//     forward pass of the J211-1 2-pole Butterworth (filter.hpp, the same coefficients at the
//     sample period h of the latest step), its state started at the steady state of the first
//     sample. Without the backward pass the response is the 2-pole one: amplitude |H1| (not
//     |H1|^2, so a gentler roll-off) and a phase lag (a group delay near sqrt(2) / w_d at low
//     frequency, w_d = 2 pi 2.0775 CFC: about 0.6 ms at CFC 180, 1.8 ms at CFC 60). Peaks come
//     later and slightly different; the figures measured on the NBDL case are in README.md
//     ("Injury criteria as FMU outputs"). A class too high for the step (h >= 1 / (4.155 CFC),
//     cfc_max_sample_period) is not applied: the raw value is used, as hbm criteria does, and
//     filtered(c) says so. When h changes the coefficients follow it, the filter state is kept
//     (an approximation: J211 assumes uniform sampling).
//   * HIC15, HIC36: the largest HIC over every window of samples ending at or before the latest
//     sample (the history of the last 36 ms is kept), the same value as hic() on the same samples
//     (trapezoid rule on the actual sample times). Resultant of the filtered components, in g.
//   * HEAD 3 ms: the level exceeded for a cumulative 3 ms by the record so far (linear
//     interpolation between samples, as cumulative_exceedance_level); 0 until 3 ms have passed.
//     Kept: the segments between consecutive samples that still reach the current level (the
//     level never decreases, so a segment entirely below it never counts again).
//   * NIJ: max over samples of Fz/Fzc + My/Myc (criteria.hpp nij, 50th male intercepts).
//   * CHEST DEFLECTION: max over samples of the filtered deflection (0 at the start).
//   * VC: the 4-point difference of criteria.hpp viscous_criterion at sample i needs samples i+1
//     and i+2: VC(t_i) is computed when sample i+2 arrives, so vc_max lags TWO samples behind the
//     latest one (the step is taken as (t[i+2] - t[i-2]) / 4).
//   * NIC: 0.2 a_rel + v_rel^2 with a_rel = a_T1,x - a_head,x (CFC 180 each), v_rel its trapezoid
//     integral from the first sample; max over samples with t - t0 <= 150 ms (criteria.hpp nic).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "hbm/injury/filter.hpp"

namespace hbm::injury {

/// The channels of one sample (what the occupant core's outputs hold at a communication point;
/// signs and frames: hbm/sim/occupant.hpp "OUTPUT SIGN CONVENTIONS").
struct RunningSample {
  double time = 0.0;                 // s
  std::array<double, 3> head_acc{};  // m/s^2, head CG specific force, head local J211
  double neck_fz = 0.0;              // N, upper neck (C0C1) Fz, head local J211, > 0 tension
  double neck_my = 0.0;              // N m, upper neck My about the condyles, > 0 flexion
  double chest_deflection = 0.0;     // m, mid-sternum vs T10, > 0 compression
  double t1_ax = 0.0;                // m/s^2, T1 x specific force, T1 local J211
};

/// The forward-pass state of one channel's filter: the last two inputs and outputs.
struct CausalFilterState {
  double x1 = 0.0, x2 = 0.0;  // the channel's unit, x[n-1], x[n-2]
  double y1 = 0.0, y2 = 0.0;  // the channel's unit, y[n-1], y[n-2]
  bool operator==(const CausalFilterState&) const = default;
};

/// The filtered channels, in this order (index into RunningCriteriaState::filter).
enum class RunningChannel : int {
  kHeadAccX,         // head_acc[0], CFC 1000 (HIC, 3 ms)
  kHeadAccY,         // head_acc[1], CFC 1000
  kHeadAccZ,         // head_acc[2], CFC 1000
  kNeckFz,           // CFC 600 (Nij)
  kNeckMy,           // CFC 600 (Nij)
  kChestDeflection,  // CFC 180 (deflection, VC)
  kNicHeadAccX,      // head_acc[0], CFC 180 (NIC)
  kNicT1AccX,        // t1_ax, CFC 180 (NIC)
};
inline constexpr int kRunningChannelCount = 8;
/// The class of each channel (criteria.hpp constants).
Cfc running_channel_cfc(RunningChannel c);

/// A segment of the head resultant between two consecutive samples (head 3 ms).
struct ExceedanceSegment {
  double a = 0.0;   // g, resultant at the segment's start
  double b = 0.0;   // g, resultant at its end
  double dt = 0.0;  // s, its duration
  bool operator==(const ExceedanceSegment&) const = default;
};

/// Everything the running criteria carry from one sample to the next: plain, copyable,
/// comparable (bitwise ==) data.
struct RunningCriteriaState {
  std::uint64_t samples = 0;  // number of samples taken (0: nothing yet)
  double t0 = 0.0;            // s, time of the first sample
  double t_last = 0.0;        // s, time of the latest sample
  double h_last = 0.0;        // s, the latest step t_last - (previous sample's time); 0 at first
  std::array<CausalFilterState, kRunningChannelCount> filter{};  // per RunningChannel
  // HIC history: the samples of the last 36 ms (the starts of every later window): times,
  // resultant, and the trapezoid integral of the resultant from t0.
  std::vector<double> hic_t;    // s
  std::vector<double> hic_a;    // g
  std::vector<double> hic_cum;  // g s
  double hic15 = 0.0;           // -, running HIC15
  double hic36 = 0.0;           // -, running HIC36
  double last_head_g = 0.0;     // g, resultant of the latest sample (the next segment's start)
  double span_3ms = 0.0;        // s, t_last - t0
  std::vector<ExceedanceSegment> segments;  // segments that reach a3ms_level
  double a3ms_level = 0.0;                  // g, running head 3 ms (0 until 3 ms have passed)
  double nij = 0.0;                         // -, running Nij max (all four modes)
  double deflection_max = 0.0;              // m, running max of the filtered deflection
  std::array<double, 5> defl{};             // m, filtered deflection of the last 5 samples
  std::array<double, 5> defl_t{};           // s, their times (defl[4] the latest)
  double vc_max = 0.0;                      // m/s, running VC max (two samples behind)
  double a_rel_last = 0.0;                  // m/s^2, NIC a_rel of the latest sample
  double v_rel = 0.0;                       // m/s, NIC v_rel at the latest sample
  double nic_max = 0.0;                     // m^2/s^2, running NIC max within the window
  bool operator==(const RunningCriteriaState&) const = default;

  /// Bytes: magic "HBMRUNCR", version (u32), payload size (u64), payload (little-endian),
  /// FNV-1a 64 of the payload (u64).
  std::vector<std::uint8_t> serialize() const;
  /// The inverse; throws std::invalid_argument naming what is wrong (too short, magic, version,
  /// size, checksum, a count out of range, trailing bytes, and what validate() refuses).
  static RunningCriteriaState deserialize(std::span<const std::uint8_t> bytes);
  /// Throws std::invalid_argument naming the field unless every value is finite and within
  /// +-kValueBound (SI: s, m/s^2, N, N m, m, g; so that no criterion can overflow to inf: HIC's
  /// mean to the power 2.5 stays below 1e30), the non-negative ones (times since, HIC, the head
  /// resultant, 3 ms, the histories' resultants and integrals) >= 0, the HIC history's three
  /// vectors of one length with increasing times up to t_last (issue 24: a state corrupted with
  /// valid checksums gave inf criteria).
  static constexpr double kValueBound = 1e12;
  void validate() const;
};

/// The current values of the running criteria.
struct RunningValues {
  double hic15 = 0.0;                 // - (a in g, t in s)
  double hic36 = 0.0;                 // -
  double head_a3ms_g = 0.0;           // g
  double nij = 0.0;                   // -
  double chest_deflection_max = 0.0;  // m
  double vc_max = 0.0;                // m/s
  double nic = 0.0;                   // m^2/s^2
};

/// The running criteria: holds a RunningCriteriaState and updates it sample by sample.
class RunningCriteria {
 public:
  /// Takes the next sample (time strictly after the previous one, all values finite; throws
  /// std::invalid_argument naming the field otherwise, the state then unchanged).
  void update(const RunningSample& s);
  RunningValues values() const;
  /// Whether the class of channel c was applied at the latest step (false: raw value used, the
  /// step too coarse, or no step yet).
  bool filtered(RunningChannel c) const;
  const RunningCriteriaState& state() const { return s_; }
  void restore(const RunningCriteriaState& s) { s_ = s; }
  void reset() { s_ = {}; }

 private:
  RunningCriteriaState s_;
};

}  // namespace hbm::injury
