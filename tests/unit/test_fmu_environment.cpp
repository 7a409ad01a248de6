// The environment's FMU parameters (seat, floor, head restraint, belts, impactor, body-part
// contact): they reach the core, and refused values are named at fmi2ExitInitializationMode with
// the instance still usable.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "../common/fmu_raw.hpp"

using hbm::fmu_test::Raw;
using hbm::fmu_test::vr;

namespace {

fmi2Status set_string(Raw& r, const char* name, const char* value) {
  const fmi2ValueReference ref = vr(name);
  return r.f.SetString(r.c, &ref, 1, &value);
}

}  // namespace

TEST(FmuEnvironment, SeatAndBeltsCarryTheBody) {
  Raw r;
  ASSERT_EQ(set_string(r, "seat", "rigid"), fmi2OK);
  ASSERT_EQ(set_string(r, "belts", "three_point"), fmi2OK);
  ASSERT_EQ(r.set("belts.pretension", 50.0), fmi2OK);
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  EXPECT_NEAR(r.get("belt.diagonal.force"), 50.0, 1e-6);  // the pretension at t = 0
  EXPECT_NEAR(r.get("belt.lap.force"), 50.0, 1e-6);
  EXPECT_EQ(r.get("belt.shoulder_left.force"), 0.0);  // not part of a 3-point belt
  EXPECT_EQ(r.get("contact.max_penetration"), 0.0);   // the fitted seat just touches
  for (int i = 0; i < 50; ++i) ASSERT_EQ(r.f.DoStep(r.c, 1e-3 * i, 1e-3, fmi2True), fmi2OK);
  // After 50 ms under gravity the cushion carries the body (J211: the seat pushes up, -z).
  EXPECT_LT(r.get("seat.cushion.force.z"), -200.0);
  EXPECT_GT(r.get("contact.max_penetration"), 0.0);
  EXPECT_LT(r.get("contact.max_penetration"), 0.03);
}

TEST(FmuEnvironment, RefusedEnvironmentValuesAreNamed) {
  struct Case {
    const char* name;
    const char* text;  // String parameters; nullptr: a Real
    double value;
    const char* expect;
  };
  for (const Case& k :
       {Case{"seat", "soft", 0.0, "parameter seat = 'soft' refused: not one of none, rigid"},
        Case{"belts", "four_point", 0.0, "parameter belts = 'four_point' refused"},
        Case{"contact.internal", "yes", 0.0, "parameter contact.internal = 'yes' refused"},
        Case{"limbs.hands", "tied", 0.0,
             "parameter limbs.hands = 'tied' refused: not one of free, on_thighs"},
        Case{"limbs.feet", "on", 0.0, "parameter limbs.feet = 'on' refused: not one of free, held"},
        Case{"seat.cushion.angle", nullptr, 0.9, "parameter seat.cushion.angle = 0.9 refused"},
        Case{"impactor.mass", nullptr, -2.0, "parameter impactor.mass = -2 refused"},
        Case{"belts.slack", nullptr, -0.1, "parameter belts.slack = -0.1 refused"},
        Case{"resistance.cervical_rotation.stiffness_scale", nullptr, -1.0,
             "parameter resistance.cervical_rotation.stiffness_scale = -1.000000 refused: must "
             "be in (0, 100]"},
        Case{"resistance.lumbar_translation.damping_scale", nullptr, 200.0,
             "parameter resistance.lumbar_translation.damping_scale = 200.000000 refused"},
        Case{"resistance.thoracic_rotation.hysteresis", nullptr, 0.99,
             "parameter resistance.thoracic_rotation.hysteresis = 0.990000 refused: must be in "
             "[0, 0.95], or -1 (the laws' own)"}}) {
    Raw r;
    if (k.text)
      ASSERT_EQ(set_string(r, k.name, k.text), fmi2OK);
    else
      ASSERT_EQ(r.set(k.name, k.value), fmi2OK);
    ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
    EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Error) << k.name;
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2ExitInitializationMode", k.expect)) << r.log.all();
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);  // usable: back to the defaults, which initialize
    EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
  }
}

TEST(FmuEnvironment, ImpactorStrikesAndItsForceIsItsDeceleration) {
  Raw r;
  ASSERT_EQ(set_string(r, "impactor", "hub"), fmi2OK);
  ASSERT_EQ(r.set("impactor.velocity", 4.3), fmi2OK);
  ASSERT_EQ(r.set("gravity", 0.0), fmi2OK);
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  EXPECT_EQ(r.get("impactor.pos"), 0.0);
  const double h = 1e-4;
  double impulse = 0.0, f_prev = r.get("impactor.force"), s_prev = 0.0, v = 4.3;
  for (int i = 0; i < 200; ++i) {  // 20 ms: to about the force's peak (22 ms at 4.3 m/s)
    ASSERT_EQ(r.f.DoStep(r.c, h * i, h, fmi2True), fmi2OK);
    const double f = r.get("impactor.force"), s = r.get("impactor.pos");
    impulse += 0.5 * (f + f_prev) * h;
    v = (s - s_prev) / h;
    f_prev = f;
    s_prev = s;
  }
  std::printf("impactor: impulse %.2f N s over 20 ms, velocity %.3f m/s\n", impulse, v);
  EXPECT_GT(impulse, 10.0);                                   // N s: it pressed on the chest
  EXPECT_NEAR(impulse, 23.4 * (4.3 - v), 0.03 * 23.4 * 4.3);  // m dv, v from its travel
}
