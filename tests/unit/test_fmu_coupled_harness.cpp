// The NBDL harness computed by the master from the HumanBody FMU's force ports
// (validation/cases/nbdl_15g_frontal_coupled.json: "belts": "none" and a "belts" coupling,
// coupling.hpp) against the FMU's internal harness (validation/cases/nbdl_15g_frontal.json, its
// step overridden to the coupled case's 0.1 ms): the same belts, the same law, so the same run up
// to the coupling's zero-order hold (one step delay). 0.3 s simulated twice at 0.1 ms.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "hbm/master/fmu.hpp"
#include "hbm/master/load_case.hpp"
#include "hbm/master/simulation.hpp"

namespace fs = std::filesystem;
using namespace hbm::master;

namespace {

const fs::path kCases = fs::path(HBM_SOURCE_DIR) / "validation" / "cases";
// The straps, in the order of the coupled case's belts and with the FMU's belt.<name>.force.
const std::array<std::string, 5> kStraps = {"shoulder_left", "pelvic_left", "shoulder_right",
                                            "pelvic_right", "lap"};

double peak(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace

TEST(FmuCoupledHarness, TheMastersBeltsReproduceTheInternalHarness) {
  const Fmu fmu(HBM_FMU_FILE);
  const double step = 1e-4;  // s

  // The internal harness at the coupled case's step.
  LoadCase internal = read_load_case(kCases / "nbdl_15g_frontal.json", HBM_FMU_FILE);
  internal.step = step;
  // Both without posture maintenance (the shipped case settles first; the coupled case does not):
  // what is compared is the harness.
  std::erase_if(internal.parameters,
                [](const auto& p) { return p.first == "posture_maintenance"; });
  internal.parameters.emplace_back("posture_maintenance", std::string("off"));
  std::vector<std::string> outputs = {"head.cg.pos.x"};
  for (const std::string& s : kStraps) outputs.push_back("belt." + s + ".force");
  internal.outputs = outputs;
  const Recording ri = simulate(fmu, prepare_run(internal, fmu.description()));

  // The coupled harness; the tension of each strap's first segment (as belt.<name>.force) logged
  // at every communication point.
  LoadCase coupled = read_load_case(kCases / "nbdl_15g_frontal_coupled.json", HBM_FMU_FILE);
  ASSERT_EQ(coupled.step, step);
  ASSERT_EQ(coupled.couplings.size(), 1u);
  ASSERT_EQ(coupled.couplings[0].type, "belts");
  const BeltsCoupling& spec = coupled.couplings[0].belts;
  ASSERT_EQ(spec.belts.size(), kStraps.size());
  for (size_t b = 0; b < kStraps.size(); ++b) EXPECT_EQ(spec.belts[b].name, kStraps[b]);
  std::vector<double> log_time;
  std::vector<std::array<double, 5>> log_tension;
  coupled.couplings[0].belts.observe = [&](double t, const std::vector<std::vector<double>>& T) {
    log_time.push_back(t);
    std::array<double, 5> first{};
    for (size_t b = 0; b < first.size(); ++b) first[b] = T[b].front();
    log_tension.push_back(first);
  };
  const RunOptions opt = prepare_run(coupled, fmu.description());
  ASSERT_EQ(opt.couplings.size(), 1u);
  // The routing ports' forces written, the ports' (and the anchors' reference ports') kinematics
  // read.
  EXPECT_EQ(opt.couplings[0].writes.size(), 3u * 6u);
  EXPECT_EQ(opt.couplings[0].reads.size(), 6u * 6u);
  const Recording rc = simulate(fmu, opt);

  ASSERT_EQ(ri.time.size(), 3001u);
  ASSERT_EQ(rc.time, ri.time);
  ASSERT_EQ(log_time.size(), rc.time.size() - 1);  // every communication point but the last

  // Head x displacement: within 5 mm at every communication point.
  const auto& xi = ri.channel("head.cg.pos.x");
  const auto& xc = rc.channel("head.cg.pos.x");
  EXPECT_EQ(xi.front(), xc.front());  // the same start
  double max_diff = 0.0, t_max = 0.0;
  for (size_t i = 0; i < xi.size(); ++i) {
    ASSERT_TRUE(std::isfinite(xc[i])) << ri.time[i];
    const double d = std::abs(xc[i] - xi[i]);
    if (d > max_diff) {
      max_diff = d;
      t_max = ri.time[i];
    }
  }
  const double excursion =
      *std::max_element(xi.begin(), xi.end()) - xi.front();  // m, the head thrown forward
  std::printf(
      "head.cg.pos.x: max |coupled - internal| = %.3f mm at t = %.4f s (forward "
      "excursion %.1f mm); wall %.1f s internal, %.1f s coupled\n",
      1e3 * max_diff, t_max, 1e3 * excursion, ri.wall_time, rc.wall_time);
  EXPECT_GT(excursion, 0.1);
  EXPECT_LT(max_diff, 5e-3);

  // The strap tensions: of the same size (peaks within 10 %) and none at the start (no
  // pretension, no slack; the body just fitted in the harness).
  for (size_t b = 0; b < kStraps.size(); ++b) {
    const auto& fi = ri.channel("belt." + kStraps[b] + ".force");
    std::vector<double> fc;
    for (const auto& T : log_tension) fc.push_back(T[b]);
    const double pi = peak(fi), pc = peak(fc);
    double max_df = 0.0;  // N, at the common times t_0 .. t_{n-1}
    for (size_t i = 0; i < fc.size(); ++i) max_df = std::max(max_df, std::abs(fc[i] - fi[i]));
    std::printf(
        "belt %-14s peak tension %7.0f N internal, %7.0f N coupled; max difference "
        "%6.0f N\n",
        kStraps[b].c_str(), pi, pc, max_df);
    EXPECT_EQ(fc.front(), 0.0) << kStraps[b];
    EXPECT_GT(pi, 100.0) << kStraps[b];
    EXPECT_NEAR(pc, pi, 0.1 * pi) << kStraps[b];
  }
}
