// Issue 24: the defects of an outside probe of HumanBody.fmu whose tests take seconds (label
// "long": run by ./build_fmu/test.sh, not by the sanitizer build, whose allocator would also
// change what the memory test measures). The quick ones: test_fmu_hardening.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "../common/fmu_raw.hpp"

namespace {

using namespace hbm::fmu_test;

void expect_finite_outputs(Raw& r) {
  const std::vector<double> out = r.outputs();
  for (size_t i = 0; i < out.size(); ++i) EXPECT_TRUE(std::isfinite(out[i])) << "output " << i;
}

fmi2Status set_string(Raw& r, const char* name, const char* value) {
  const fmi2ValueReference ref = vr(name);
  return r.f.SetString(r.c, &ref, 1, &value);
}

// Item 3: unbounded work. A huge communication step ran 100000 internal steps (19 s here, 36-38 s
// for the probe) before its Discard; a violent pulse (100 g held) threw the body 44 m through the
// harness and the run went on with fmi2OK. Now one fmi2DoStep takes at most 20000 internal steps
// (integrator max_num_steps), and a body that leaves the set-up (2 m from its start or 50 m/s,
// relative to the sled) ends the step in a Discard naming the body. The state stays at the step's
// start, and fmi2Reset brings the instance back.
TEST(FmuHardeningLong, TheWorkOfAStepIsBounded) {
  {
    Raw r;
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    ASSERT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2OK) << r.log.all();
    EXPECT_EQ(r.f.DoStep(r.c, 1e-3, 1e3, fmi2True), fmi2Discard) << r.log.all();
    EXPECT_TRUE(r.log.contains(fmi2Discard, "ros2 took 20000 steps")) << r.log.all();
    double now = 0.0;
    ASSERT_EQ(r.f.GetRealStatus(r.c, fmi2LastSuccessfulTime, &now), fmi2OK);
    EXPECT_EQ(now, 1e-3);
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
  }
  {
    Raw r;
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    ASSERT_EQ(r.set("sled.acc.x", -100.0 * 9.81), fmi2OK);
    double t = 0.0;
    fmi2Status s = fmi2OK;
    for (int k = 0; k < 300 && s == fmi2OK; ++k, t += 1e-3) s = r.f.DoStep(r.c, t, 1e-3, fmi2True);
    EXPECT_EQ(s, fmi2Discard) << "t = " << t << "\n" << r.log.all();
    EXPECT_TRUE(r.log.contains(fmi2Discard, "stage bounds: body", "left the seat and the belts"))
        << r.log.all();
    EXPECT_LT(t, 0.3);
  }
  {
    Raw r;
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    ASSERT_EQ(r.set("sled.acc.x", 1e30), fmi2OK);
    EXPECT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2Discard) << r.log.all();
  }
}

// Item 5: integrator.method = rk4 with the default settings failed in its first step (a
// non-finite scapula restraint force at 0.9 ms: its fixed step, 0.1 ms, was 70 times the
// stability limit). It now runs, with finite outputs.
TEST(FmuHardeningLong, Rk4RunsWithTheDefaultSettings) {
  Raw r;
  ASSERT_EQ(set_string(r, "integrator.method", "rk4"), fmi2OK);
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  double t = 0.0;
  for (int k = 0; k < 3; ++k, t += 1e-3)
    ASSERT_EQ(r.f.DoStep(r.c, t, 1e-3, fmi2True), fmi2OK) << "step " << k << "\n" << r.log.all();
  expect_finite_outputs(r);
}

// Resident memory of this process, MB (/proc/self/statm).
double resident_mb() {
  std::ifstream f("/proc/self/statm");
  long size = 0, resident = 0;
  f >> size >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0;
}

// Item 8: freed memory stayed with the process (114 MB after freeing 8 instances, for the
// probe). It was reuse, not a leak: rounds of 8 instances freed did not grow it (and the sanitizer
// build's leak check finds nothing), but glibc's allocator kept the freed memory (46-58 MB here).
// Now the last fmi2FreeInstance gives it back: after 8 instances of 8 set-ups (4 models stay
// cached) are freed, the process holds at most 16 MB more than after the first instance, and a
// second round adds at most 4 MB to the first.
TEST(FmuHardeningLong, FreedInstancesGiveTheirMemoryBack) {
  {
    Raw warm;
    ASSERT_EQ(warm.init(), fmi2OK) << warm.log.all();
  }
  const double base = resident_mb();
  double after[2] = {0.0, 0.0};
  for (int round = 0; round < 2; ++round) {
    {
      std::vector<std::unique_ptr<Raw>> alive;
      for (int i = 0; i < 8; ++i) {
        alive.push_back(std::make_unique<Raw>());
        Raw& r = *alive.back();
        ASSERT_EQ(r.set("gravity", 9.0 + 0.1 * i), fmi2OK);
        ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
        ASSERT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2OK) << r.log.all();
      }
    }
    after[round] = resident_mb();
    std::printf("resident: %.1f MB after the first instance, %.1f MB after round %d freed\n", base,
                after[round], round + 1);
  }
  EXPECT_LT(after[0] - base, 16.0);
  EXPECT_LT(after[1] - after[0], 4.0);
}

}  // namespace
