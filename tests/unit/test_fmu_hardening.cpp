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

}  // namespace
