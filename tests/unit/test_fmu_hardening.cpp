// Issue 24: the defects an outside black-box probe of HumanBody.fmu found, one test each (each
// failed before its fix). The calls go straight to the fmi2 functions (tests/common/fmu_raw.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "../common/fmu_raw.hpp"

namespace {

using namespace hbm::fmu_test;

// All outputs finite.
void expect_finite_outputs(Raw& r) {
  const std::vector<double> out = r.outputs();
  for (size_t i = 0; i < out.size(); ++i) EXPECT_TRUE(std::isfinite(out[i])) << "output " << i;
}

// Item 2: a legal step too small to move the time (t + h == t in double precision) or just
// large enough to move it broke the instance ("RunningCriteria::update: time 0.001 s is not
// after the previous sample's 0.001 s"). Each such step succeeds, and the run goes on.
TEST(FmuHardening, TinyStepsSucceedAndTheRunGoesOn) {
  Raw r;
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  ASSERT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2OK) << r.log.all();
  double t = 1e-3;
  for (const double h : {1e-300, 1e-19, 1e-15, 1e-12, 1e-9}) {
    SCOPED_TRACE("h = " + std::to_string(h));
    ASSERT_EQ(r.f.DoStep(r.c, t, h, fmi2True), fmi2OK) << r.log.all();
    t += h;
    double now = 0.0;
    ASSERT_EQ(r.f.GetRealStatus(r.c, fmi2LastSuccessfulTime, &now), fmi2OK);
    EXPECT_EQ(now, t);
    expect_finite_outputs(r);
  }
  for (int k = 0; k < 5; ++k, t += 1e-3) ASSERT_EQ(r.f.DoStep(r.c, t, 1e-3, fmi2True), fmi2OK);
  expect_finite_outputs(r);
}

fmi2Status set_string(Raw& r, const char* name, const char* value) {
  const fmi2ValueReference ref = vr(name);
  return r.f.SetString(r.c, &ref, 1, &value);
}

// Item 5: integrator.method = rk4 with the default settings failed in its first step (a
// non-finite scapula restraint force at 0.9 ms: its fixed step, 0.1 ms, was 70 times the
// stability limit). It now runs, with finite outputs.
TEST(FmuHardening, Rk4RunsWithTheDefaultSettings) {
  Raw r;
  ASSERT_EQ(set_string(r, "integrator.method", "rk4"), fmi2OK);
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  double t = 0.0;
  for (int k = 0; k < 3; ++k, t += 1e-3)
    ASSERT_EQ(r.f.DoStep(r.c, t, 1e-3, fmi2True), fmi2OK) << "step " << k << "\n" << r.log.all();
  expect_finite_outputs(r);
}

// Item 6: parameters accepted and then failing later (or never) are refused at
// fmi2ExitInitializationMode, naming the parameter and its range; the instance resets and runs.
TEST(FmuHardening, OutOfRangeIntegratorAndPostureParametersAreRefusedNamingTheRange) {
  struct Real {
    const char* name;
    double value;
    const char* expect;
  };
  for (const Real& k : {Real{"integrator.rtol", 1e30, "must be in [1e-14, 0.1]"},
                        Real{"integrator.rtol", 10.0, "must be in [1e-14, 0.1]"},
                        Real{"integrator.atol", 1e30, "must be in [0, 0.1]"},
                        Real{"integrator.max_step", 1e-300, "[1e-8, 1] s"}}) {
    SCOPED_TRACE(std::string(k.name) + " = " + std::to_string(k.value));
    Raw r;
    ASSERT_EQ(r.set(k.name, k.value), fmi2OK);
    ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
    EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, k.name, k.expect)) << r.log.all();
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
  }
  struct Text {
    const char* value;
    const char* expect;
  };
  for (const Text& k : {Text{";;;", "posture[0] = '': an empty entry"},
                        Text{"C0C1=0,0.1,0;;knee_l=0,0.3,0", "posture[1] = '': an empty entry"},
                        Text{"knee_l=0,3.1,0", "beyond its range of motion"}}) {
    SCOPED_TRACE(std::string("posture = ") + k.value);
    Raw r;
    ASSERT_EQ(set_string(r, "posture", k.value), fmi2OK);
    ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
    EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "posture", k.expect)) << r.log.all();
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
  }
  // The documented example is inside the ranges.
  Raw r;
  ASSERT_EQ(set_string(r, "posture", "C0C1=0,0.1,0; knee_l=0,0.3,0"), fmi2OK);
  EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
}

// Item 7: with posture maintenance and seat = none the body fell 0.8 m during the settling and
// fmi2ExitInitializationMode answered fmi2OK without a word. It now warns, naming the fall and
// the seat; the NBDL set-up (its seat holds the body) does not.
TEST(FmuHardening, SettlingWithoutASeatWarnsOfTheFall) {
  Raw r;
  ASSERT_EQ(set_string(r, "posture_maintenance", "spine_hips"), fmi2OK);
  ASSERT_EQ(set_string(r, "seat", "none"), fmi2OK);
  ASSERT_EQ(r.f.SetupExperiment(r.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
  ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
  EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Warning) << r.log.all();
  EXPECT_TRUE(r.log.contains(fmi2Warning, "fell during the settling", "seat = 'none'"))
      << r.log.all();
  Raw held;
  ASSERT_EQ(set_string(held, "posture_maintenance", "spine_hips"), fmi2OK);
  ASSERT_EQ(set_string(held, "seat", "rigid"), fmi2OK);
  EXPECT_EQ(held.init(), fmi2OK) << held.log.all();
  EXPECT_FALSE(held.log.contains(fmi2Warning, "fell during the settling")) << held.log.all();
}

}  // namespace
