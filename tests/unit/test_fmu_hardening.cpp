// Issue 24: the defects an outside black-box probe of HumanBody.fmu found, one test each (each
// failed before its fix). The calls go straight to the fmi2 functions (tests/common/fmu_raw.hpp).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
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

// FNV-1a 64 (the checksum of the FMU's serialized states), to forge a corrupted state whose
// checksums are valid.
std::uint64_t fnv1a64(const std::uint8_t* p, size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}
std::uint64_t get_u64(const std::vector<fmi2Byte>& b, size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(b[at + i])) << (8 * i);
  return v;
}
void put_u64(std::vector<fmi2Byte>& b, size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<fmi2Byte>((v >> (8 * i)) & 0xffu);
}
void put_f64(std::vector<fmi2Byte>& b, size_t at, double x) {
  put_u64(b, at, std::bit_cast<std::uint64_t>(x));
}
// The checksum of the block (magic 8, version 4, payload size 8, payload, FNV-1a 64) at `at`.
void reseal(std::vector<fmi2Byte>& b, size_t at) {
  const size_t n = get_u64(b, at + 12);
  put_u64(b, at + 20 + n, fnv1a64(reinterpret_cast<const std::uint8_t*>(b.data() + at + 20), n));
}
size_t find(const std::vector<fmi2Byte>& b, std::string_view magic) {
  const std::string_view all(b.data(), b.size());
  const size_t at = all.find(magic);
  EXPECT_NE(at, std::string_view::npos) << magic;
  return at;
}

// Item 4: a state corrupted with valid checksums was accepted, and then gave inf in injury.hic15,
// hic36, vc_max and nic with fmi2OK. Now fmi2DeSerializeFMUstate refuses a state whose values are
// not finite or outside physical ranges, naming the value; the good state still restores.
TEST(FmuHardening, ACorruptedStateWithValidChecksumsIsRefused) {
  Raw r;
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  double t = 0.0;
  for (int k = 0; k < 20; ++k, t += 1e-3) ASSERT_EQ(r.f.DoStep(r.c, t, 1e-3, fmi2True), fmi2OK);
  fmi2FMUstate s = nullptr;
  ASSERT_EQ(r.f.GetFMUstate(r.c, &s), fmi2OK);
  size_t n = 0;
  ASSERT_EQ(r.f.SerializedFMUstateSize(r.c, s, &n), fmi2OK);
  std::vector<fmi2Byte> good(n);
  ASSERT_EQ(r.f.SerializeFMUstate(r.c, s, good.data(), n), fmi2OK);
  ASSERT_EQ(r.f.FreeFMUstate(r.c, &s), fmi2OK);

  const size_t crit = find(good, "HBMRUNCR"), occ = find(good, "HBMOCCST");
  // The criteria's payload: samples, t0, t_last, h_last, 8 filters of 4, then the HIC history's
  // three vectors (count, values), then hic15.
  const size_t hic_t = crit + 20 + 8 + 24 + 8 * 4 * 8;
  const size_t nh = get_u64(good, hic_t);
  const size_t hic15 = hic_t + 3 * (8 + 8 * nh);
  // The occupant state's payload: model key, time, the count of y, y (q first).
  const size_t y0 = occ + 20 + 8 + 8 + 8;
  struct Corruption {
    const char* what;
    size_t block, at;
    double value;
    const char* expect;
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (const Corruption& k :
       {Corruption{"hic15 = inf", crit, hic15, inf, "RunningCriteriaState"},
        Corruption{"hic15 = 1e300", crit, hic15, 1e300, "outside"},
        Corruption{"hic15 = -5", crit, hic15, -5.0, "outside [0"},
        Corruption{"y[0] = 1e300", occ, y0, 1e300, "outside the physical range"},
        Corruption{"y[0] = nan", occ, y0, std::nan(""), "non-finite"}}) {
    SCOPED_TRACE(k.what);
    std::vector<fmi2Byte> bad = good;
    put_f64(bad, k.at, k.value);
    reseal(bad, k.block);
    reseal(bad, 0);
    Raw q;
    ASSERT_EQ(q.init(), fmi2OK);
    fmi2FMUstate st = nullptr;
    const fmi2Status ds = q.f.DeSerializeFMUstate(q.c, bad.data(), bad.size(), &st);
    fmi2Status ss = fmi2Error;
    if (ds == fmi2OK) ss = q.f.SetFMUstate(q.c, st);
    EXPECT_TRUE(ds == fmi2Error || ss == fmi2Error) << "accepted: " << q.log.all();
    EXPECT_TRUE(q.log.contains(fmi2Error, k.expect)) << q.log.all();
    EXPECT_EQ(q.f.FreeFMUstate(q.c, &st), fmi2OK);
    // The instance is usable: reset, the good state restores and steps with finite outputs.
    ASSERT_EQ(q.f.Reset(q.c), fmi2OK);
    ASSERT_EQ(q.init(), fmi2OK) << q.log.all();
    ASSERT_EQ(q.f.DeSerializeFMUstate(q.c, good.data(), good.size(), &st), fmi2OK) << q.log.all();
    ASSERT_EQ(q.f.SetFMUstate(q.c, st), fmi2OK) << q.log.all();
    ASSERT_EQ(q.f.FreeFMUstate(q.c, &st), fmi2OK);
    ASSERT_EQ(q.f.DoStep(q.c, t, 1e-3, fmi2True), fmi2OK) << q.log.all();
    expect_finite_outputs(q);
  }
}

}  // namespace
