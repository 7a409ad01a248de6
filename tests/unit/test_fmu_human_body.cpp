// The HumanBody FMU (build/HumanBody.fmu) driven through the master library (validation/master/):
// opened with hbm::master::Fmu, run with hbm::master::Instance, and, for what Instance does not
// wrap (FMU states, illegal call orders, instantiation arguments), through the fmi2 functions the
// master loaded (Fmu::functions()). Simulated spans stay at 5-10 ms (the model runs 10-20x slower
// than real time in Release, ASan 10x slower again).
#include <gtest/gtest.h>

#include <algorithm>

#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "hbm/master/fmu.hpp"

#include "../common/fmu_raw.hpp"

namespace {

using hbm::master::FmiError;
using hbm::master::Fmu;
using hbm::master::Instance;
using hbm::master::LogMessage;

// The opened FMU, fmu(), vr(name), and a raw instance, Raw: the fmi2 functions as the master
// loaded them, with a recording logger (Log) (tests/common/fmu_raw.hpp).
using namespace hbm::fmu_test;

// A 10 g frontal pulse on the sled (decelerating: -x J211) and a head force, the inputs of the
// comparison runs.
void drive(Raw& r) {
  ASSERT_EQ(r.set("sled.acc.x", -98.1), fmi2OK);
  ASSERT_EQ(r.set("port.head.force.x", 50.0), fmi2OK);
}

// n steps of h from t, the outputs after each.
std::vector<std::vector<double>> steps(Raw& r, double t, double h, int n) {
  std::vector<std::vector<double>> out;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(r.f.DoStep(r.c, t + i * h, h, fmi2True), fmi2OK) << r.log.all();
    out.push_back(r.outputs());
  }
  return out;
}

bool bit_identical(const std::vector<std::vector<double>>& a,
                   const std::vector<std::vector<double>>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].size() != b[i].size() ||
        std::memcmp(a[i].data(), b[i].data(), a[i].size() * sizeof(double)) != 0)
      return false;
  return true;
}

// ---- The model description ----

TEST(FmuHumanBody, ModelDescriptionFromTheTable) {
  const auto& md = fmu().description();
  EXPECT_EQ(md.fmi_version, "2.0");
  // 151 of the body (10 force ports x 9), 22 parameters and 15 outputs of the environment
  // (seat, head restraint, belts, impactor), 7 of the flexible thorax (chest deflections, rate,
  // VC), 4 of the posture (torso angle, posture maintenance, its settling time and method), 12
  // femur section loads (force and moment x, y, z, left and right), 7 running injury criteria,
  // 2 of the seated start's reuse and store, 1 animation file; 90 of the momentum balance by
  // region (5 regions x 2 axes x (momentum, 7 load groups, the joints)).
  EXPECT_EQ(md.variables.size(), 444u);
  EXPECT_EQ(md.variable("momentum.torso.x").unit, "N.s");
  EXPECT_EQ(md.variable("force.belts.torso.z").unit, "N");
  EXPECT_EQ(md.variable("force.joints.legs.x").causality, hbm::master::Causality::Output);
  EXPECT_EQ(md.variable("animation.file").type, hbm::master::VariableType::String);
  EXPECT_EQ(md.variable("animation.file").start, "");
  const auto& cs = fmu().co_simulation();
  EXPECT_EQ(cs.model_identifier, "HumanBody");
  EXPECT_TRUE(cs.can_handle_variable_communication_step_size);
  EXPECT_TRUE(cs.can_interpolate_inputs);
  EXPECT_TRUE(cs.can_get_and_set_fmu_state);
  EXPECT_TRUE(cs.can_serialize_fmu_state);
  EXPECT_FALSE(cs.provides_directional_derivative);
  EXPECT_EQ(md.default_experiment.stop_time, 0.3);
  EXPECT_EQ(md.variable("sled.acc.z").unit, "m/s2");
  EXPECT_EQ(md.variable("port.knee_right.force.y").causality, hbm::master::Causality::Input);
  EXPECT_EQ(md.variable("port.chest_right.force.z").causality, hbm::master::Causality::Input);
  EXPECT_EQ(md.variable("port.chest_left.vel.x").causality, hbm::master::Causality::Output);
  EXPECT_EQ(md.variable("neck.upper.moment.y").unit, "N.m");
  EXPECT_EQ(md.variable("body.preset").type, hbm::master::VariableType::String);
  EXPECT_EQ(md.variable("body.preset").start, "50M");
  EXPECT_EQ(md.variable("gravity").start, "9.81");
  EXPECT_EQ(md.variable("integrator.method").start, "ros2");
  EXPECT_EQ(md.variable("posture").type, hbm::master::VariableType::String);
  EXPECT_EQ(md.variable("posture").start, "");
  EXPECT_EQ(md.variable("seat").start, "none");
  EXPECT_EQ(md.variable("belts").start, "none");
  EXPECT_EQ(md.variable("impactor.mass").start, "23.4");
  EXPECT_EQ(md.variable("belt.shoulder_left.force").unit, "N");
  EXPECT_EQ(md.variable("seat.cushion.force.z").causality, hbm::master::Causality::Output);
  EXPECT_EQ(md.variable("impactor.force").unit, "N");
  EXPECT_EQ(md.guid.size(), 38u);
}

// ---- The legal sequence (its timings: build/bin/hbm_bench_fmu) ----

TEST(FmuHumanBody, LegalSequenceThroughTheMaster) {
  std::vector<LogMessage> messages;
  Instance in(fmu(), "legal", [&](const LogMessage& m) { messages.push_back(m); });
  in.set("hpoint.x", 0.1);
  in.set("hpoint.z", -0.2);
  in.set("body.preset", std::string("95M"));
  in.setup_experiment(0.0, 0.3);
  in.enter_initialization_mode();
  in.exit_initialization_mode();
  // The pelvis point is the H-point, at hpoint in the sled frame at t = 0.
  EXPECT_NEAR(in.get("pelvis.pos.x"), 0.1, 1e-12);
  EXPECT_NEAR(in.get("pelvis.pos.z"), -0.2, 1e-12);
  const double head_z0 = in.get("head.cg.pos.z");
  EXPECT_LT(head_z0, -0.2 - 0.5);  // the head well above the H-point of a 95M (z down)
  in.set("sled.acc.x", -98.1);
  in.do_step(0.0, 1e-3);
  for (int i = 1; i < 10; ++i) in.do_step(i * 1e-3, 1e-3);
  // 10 ms of a 10 g deceleration: the body moves forward relative to the sled, by about
  // 0.5 * 98.1 * 0.01^2 = 4.9 mm (less at the pelvis, held back by nothing yet: all of it).
  const double dx = in.get("pelvis.pos.x") - 0.1;
  EXPECT_GT(dx, 3e-3);
  EXPECT_LT(dx, 7e-3);
  for (const auto& v : fmu().description().variables) {
    if (v.causality == hbm::master::Causality::Output) {
      EXPECT_TRUE(std::isfinite(in.get(v.name))) << v.name;
    }
  }
  in.terminate();
  // No message but the time integration's work at fmi2Terminate (logStatistics).
  ASSERT_EQ(messages.size(), 1u) << messages.front().message;
  EXPECT_EQ(messages.front().category, "logStatistics");
  EXPECT_EQ(messages.front().status, fmi2OK);
  EXPECT_NE(messages.front().message.find("time integration (ros2)"), std::string::npos)
      << messages.front().message;
}

TEST(FmuHumanBody, CustomSizeIgnoredUnderAPresetWithAWarning) {
  Raw r;
  ASSERT_EQ(r.set("body.stature", 1.6), fmi2OK);
  ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
  EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Warning);
  EXPECT_TRUE(r.log.contains(fmi2Warning, "body.preset = '50M'", "ignored")) << r.log.all();
}

TEST(FmuHumanBody, DoStepReachesExactlyTPlusH) {
  Raw r;
  ASSERT_EQ(r.init(0.25), fmi2OK) << r.log.all();
  double t = 0.25;
  for (const double h : {1e-3, 3e-4, 1.7e-3}) {
    ASSERT_EQ(r.f.DoStep(r.c, t, h, fmi2True), fmi2OK) << r.log.all();
    double reached = 0.0;
    ASSERT_EQ(r.f.GetRealStatus(r.c, fmi2LastSuccessfulTime, &reached), fmi2OK);
    EXPECT_EQ(reached, t + h);
    t = reached;
  }
}

TEST(FmuHumanBody, InputDerivativeOfOrderOne) {
  Raw r;
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  const fmi2ValueReference ref = vr("sled.acc.x");
  const fmi2Integer order = 1;
  const double rate = -2000.0;  // m/s^3
  ASSERT_EQ(r.f.SetRealInputDerivatives(r.c, &ref, 1, &order, &rate), fmi2OK) << r.log.all();
  steps(r, 0.0, 2.5e-3, 2);
  EXPECT_NEAR(r.get("sled.acc.x"), -10.0, 1e-9);  // u(5 ms) = -2000 * 0.005
  const fmi2Integer order2 = 2;
  EXPECT_EQ(r.f.SetRealInputDerivatives(r.c, &ref, 1, &order2, &rate), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "sled.acc.x", "order 2"));
}

// ---- Illegal call orders and refused values ----

TEST(FmuHumanBody, IllegalCallOrdersAnswerErrorWithAMessage) {
  {  // a step before initialization
    Raw r;
    ASSERT_NE(r.c, nullptr);
    EXPECT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2DoStep", "not allowed in the state instantiated"))
        << r.log.all();
    // Usable afterwards: reset, then the legal sequence.
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
  }
  {  // exit initialization without entering it; get before initialization
    Raw r;
    EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2ExitInitializationMode", "instantiated"));
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    const fmi2ValueReference ref = vr("gravity");
    double g = 0;
    EXPECT_EQ(r.f.GetReal(r.c, &ref, 1, &g), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2GetReal", "instantiated"));
  }
  {  // setup experiment in initialization mode; unknown value references; no Integer variables
    Raw r;
    EXPECT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
    const fmi2ValueReference bad = 9999;
    double v = 0;
    EXPECT_EQ(r.f.GetReal(r.c, &bad, 1, &v), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2GetReal", "unknown value reference 9999"));
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    EXPECT_EQ(r.f.SetReal(r.c, &bad, 1, &v), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2SetReal", "unknown value reference 9999"));
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    const fmi2ValueReference zero = 0;
    int i = 0;
    EXPECT_EQ(r.f.SetInteger(r.c, &zero, 1, &i), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2SetInteger", "no Integer variables"));
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    EXPECT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
    EXPECT_EQ(r.f.SetupExperiment(r.c, fmi2False, 0, 0, fmi2False, 0), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2SetupExperiment", "initialization mode"));
  }
  {  // after initialization: a parameter, an output, a wrong time, terminate twice
    Raw r;
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    EXPECT_EQ(r.set("gravity", 5.0), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "parameter gravity is fixed")) << r.log.all();
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    EXPECT_EQ(r.set("head.cg.pos.x", 1.0), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "head.cg.pos.x is an output"));
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    EXPECT_EQ(r.f.DoStep(r.c, 0.5, 1e-3, fmi2True), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "currentCommunicationPoint = 0.5"));
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    EXPECT_EQ(r.f.DoStep(r.c, 0.0, -1e-3, fmi2True), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "communicationStepSize = -0.001"));
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    EXPECT_EQ(r.f.Terminate(r.c), fmi2OK);
    EXPECT_EQ(r.f.Terminate(r.c), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2Terminate", "not allowed in the state terminated"));
    EXPECT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2Error);  // in the error state
    EXPECT_EQ(r.f.GetDirectionalDerivative(r.c, nullptr, 0, nullptr, 0, nullptr, nullptr),
              fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "directional derivatives are not provided"));
    EXPECT_EQ(r.f.CancelStep(r.c), fmi2Error);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2CancelStep"));
  }
  {  // NULL instance: nothing to log to, no crash
    const auto& f = fmu().functions();
    f.FreeInstance(nullptr);
    EXPECT_EQ(f.DoStep(nullptr, 0.0, 1e-3, fmi2True), fmi2Error);
    EXPECT_EQ(f.Terminate(nullptr), fmi2Error);
    EXPECT_EQ(f.Reset(nullptr), fmi2Error);
    EXPECT_EQ(f.EnterInitializationMode(nullptr), fmi2Error);
  }
}

TEST(FmuHumanBody, MasterInstanceReportsIllegalOrders) {
  std::vector<LogMessage> messages;
  Instance in(fmu(), "order", [&](const LogMessage& m) { messages.push_back(m); });
  EXPECT_THROW(in.do_step(0.0, 1e-3), FmiError);
  ASSERT_FALSE(messages.empty());
  EXPECT_EQ(messages.back().status, fmi2Error);
  EXPECT_EQ(messages.back().instance_name, "order");
  EXPECT_EQ(messages.back().category, "logStatusError");
}

TEST(FmuHumanBody, NonFiniteInputsRefusedNamingTheVariable) {
  Raw r;
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  EXPECT_EQ(r.set("sled.acc.y", std::numeric_limits<double>::quiet_NaN()), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "sled.acc.y = nan", "not finite")) << r.log.all();
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  EXPECT_EQ(r.set("port.knee_left.force.z", std::numeric_limits<double>::infinity()), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "port.knee_left.force.z = inf"));
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
  EXPECT_EQ(r.set("body.mass", -std::numeric_limits<double>::infinity()), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "body.mass = -inf"));
}

TEST(FmuHumanBody, OutOfRangeParametersRefusedAtExitInitializationMode) {
  struct Case {
    const char* name;
    double value;
    const char* expect;
  };
  for (const Case& k : {Case{"gravity", -1.0, "parameter gravity = -1 refused"},
                        Case{"integrator.rtol", 0.0, "parameter integrator.rtol = 0 refused"},
                        Case{"hpoint.y", 20.0, "hpoint.y = 20"},
                        Case{"body.stature", 0.3, "parameter body.stature = 0.3 refused"}}) {
    Raw r;
    const fmi2ValueReference preset = vr("body.preset");
    const char* empty = "";
    ASSERT_EQ(r.f.SetString(r.c, &preset, 1, &empty), fmi2OK);
    ASSERT_EQ(r.set(k.name, k.value), fmi2OK);  // accepted when set, judged at initialization
    ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
    EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Error) << k.name;
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2ExitInitializationMode", k.expect)) << r.log.all();
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);  // usable: reset to the defaults, which initialize
  }
  Raw r;
  const fmi2ValueReference preset = vr("body.preset");
  const char* unknown = "70M";
  ASSERT_EQ(r.f.SetString(r.c, &preset, 1, &unknown), fmi2OK);
  ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
  EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "parameter body.preset = '70M' refused"));
}

// The posture and the integrator, by String parameters; refused values are named at
// fmi2ExitInitializationMode.
TEST(FmuHumanBody, PostureAndIntegratorMethodParameters) {
  auto set_string = [](Raw& r, const char* name, const char* value) {
    const fmi2ValueReference ref = vr(name);
    return r.f.SetString(r.c, &ref, 1, &value);
  };
  Raw ref;
  ASSERT_EQ(ref.init(), fmi2OK) << ref.log.all();
  {  // the head nodded forward by 0.2 rad at C0C1 starts elsewhere
    Raw r;
    ASSERT_EQ(set_string(r, "posture", "C0C1=0,0.2,0"), fmi2OK);
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    EXPECT_GT(std::abs(r.get("head.cg.pos.x") - ref.get("head.cg.pos.x")), 5e-3);
    EXPECT_NEAR(r.get("t1.pos.x"), ref.get("t1.pos.x"), 1e-12);  // below the joint: unmoved
  }
  {  // another integrator runs
    Raw r;
    ASSERT_EQ(set_string(r, "integrator.method", "cvode_adams"), fmi2OK);
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
    EXPECT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2OK) << r.log.all();
  }
  struct Case {
    const char* name;
    const char* value;
    const char* expect;
  };
  for (const Case& k :
       {Case{"posture", "C0C1=0,0.2", "parameter posture = 'C0C1=0,0.2' refused"},
        Case{"posture", "no_joint=0,0.1,0", "OccupantConfig.posture[0].joint = 'no_joint'"},
        Case{"integrator.method", "euler", "parameter integrator.method = 'euler' refused"},
        Case{"seated_start.reuse", "maybe", "parameter seated_start.reuse = 'maybe' refused"}}) {
    Raw r;
    ASSERT_EQ(set_string(r, k.name, k.value), fmi2OK);
    ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
    EXPECT_EQ(r.f.ExitInitializationMode(r.c), fmi2Error) << k.value;
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2ExitInitializationMode", k.expect)) << r.log.all();
    EXPECT_TRUE(r.log.contains(fmi2Error, "parameter " + std::string(k.name))) << r.log.all();
    EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
  }
}

// ---- Instantiation ----

TEST(FmuHumanBody, InstantiateChecksGuidTypeAndResourceLocation) {
  {
    Raw r(false, "{00000000-0000-0000-0000-000000000000}");
    EXPECT_EQ(r.c, nullptr);
    EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2Instantiate", "does not match this FMU's GUID"));
  }
  {
    Raw r(false, fmu().description().guid, fmu().resource_location(), fmi2ModelExchange);
    EXPECT_EQ(r.c, nullptr);
    EXPECT_TRUE(r.log.contains(fmi2Error, "co-simulation only"));
  }
  {
    Raw r(false, fmu().description().guid, "http://example.org/resources");
    EXPECT_EQ(r.c, nullptr);
    EXPECT_TRUE(r.log.contains(fmi2Error, "resource location", "not a file: URI"));
  }
  {
    Raw r(false, fmu().description().guid, "file:///tmp/x%2");
    EXPECT_EQ(r.c, nullptr);
    EXPECT_TRUE(r.log.contains(fmi2Error, "malformed %-escape"));
  }
  {  // no location, or one naming no directory: refused (the model data are read from it)
    Raw r(false, fmu().description().guid, "");
    EXPECT_EQ(r.c, nullptr);
    EXPECT_TRUE(r.log.contains(fmi2Error, "no resource location given")) << r.log.all();
    Raw s(false, fmu().description().guid, "file:///nonexistent%20dir/resources");
    EXPECT_EQ(s.c, nullptr);
    EXPECT_TRUE(s.log.contains(fmi2Error, "no directory '/nonexistent dir/resources'"))
        << s.log.all();
  }
  // Accepted spellings of one directory (with a space, %-encoded or not).
  const std::filesystem::path dir =
      std::filesystem::path(testing::TempDir()) / "fmu loc test" / "resources";
  std::filesystem::create_directories(dir);
  const std::string enc = std::regex_replace(dir.string(), std::regex(" "), "%20");
  for (const std::string& loc : {"file://" + enc + "/", "file://" + enc, "file:" + enc,
                                 "file://localhost" + dir.string() + "//"}) {
    Raw r(true, fmu().description().guid, loc.c_str());
    ASSERT_NE(r.c, nullptr) << loc << "\n" << r.log.all();
    EXPECT_TRUE(r.log.contains(fmi2OK, "resources '" + dir.string() + "'")) << r.log.all();
  }
  // The instance name is copied.
  std::string name = "copied";
  const auto& f = fmu().functions();
  Log log;
  fmi2CallbackFunctions cb{&record, nullptr, nullptr, nullptr, &log};
  const std::string guid = fmu().description().guid;
  const std::string loc = fmu().resource_location();
  fmi2Component c = f.Instantiate(name.c_str(), fmi2CoSimulation, guid.c_str(), loc.c_str(), &cb,
                                  fmi2False, fmi2False);
  ASSERT_NE(c, nullptr);
  name = "XXXXXX";
  EXPECT_EQ(f.DoStep(c, 0, 1e-3, fmi2True), fmi2Error);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_EQ(log.messages[0].instance_name, "copied");
  f.FreeInstance(c);
}

// The model data come from the resource location (CTest runs these tests with HBM_DATA_DIR set to
// a directory that does not exist, so no test passes by reading the source tree's human/data).
TEST(FmuHumanBody, ModelDataReadThroughTheResourceLocation) {
  const std::filesystem::path empty =
      std::filesystem::path(testing::TempDir()) / "fmu_empty_resources";
  std::filesystem::create_directories(empty);
  Raw r(false, fmu().description().guid, "file://" + empty.string());
  ASSERT_NE(r.c, nullptr) << r.log.all();
  EXPECT_EQ(r.init(), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2ExitInitializationMode",
                             "model data file not found: " + empty.string()))
      << r.log.all();
  // The instance recovers: reset, then freed by ~Raw.
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
}

TEST(FmuHumanBody, DebugLoggingHonoursTheCategories) {
  Raw r(false);
  ASSERT_NE(r.c, nullptr);
  EXPECT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
  EXPECT_EQ(r.log.size(), 0u);  // logCalls off without loggingOn
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
  const fmi2String calls[] = {"logCalls"};
  EXPECT_EQ(r.f.SetDebugLogging(r.c, fmi2True, 1, calls), fmi2OK);
  EXPECT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
  EXPECT_TRUE(r.log.contains(fmi2OK, "fmi2EnterInitializationMode"));
  const fmi2String errors[] = {"logStatusError"};
  EXPECT_EQ(r.f.SetDebugLogging(r.c, fmi2False, 1, errors), fmi2OK);
  const size_t n = r.log.size();
  EXPECT_EQ(r.f.Terminate(r.c), fmi2Error);  // refused, but logStatusError is off
  EXPECT_EQ(r.log.size(), n);
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);  // logging back to the instantiation's settings
  const fmi2String unknown[] = {"logEverything"};
  EXPECT_EQ(r.f.SetDebugLogging(r.c, fmi2True, 1, unknown), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "unknown log category 'logEverything'"));
}

// ---- Determinism: two instances, two threads, FMU state, reset ----

std::vector<std::vector<double>> run5ms(Raw& r) {
  EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
  drive(r);
  return steps(r, 0.0, 1e-3, 5);
}

TEST(FmuHumanBody, TwoInstancesAndTwoThreadsGiveIdenticalResults) {
  std::vector<std::vector<double>> alone;
  {
    Raw r;
    alone = run5ms(r);
  }
  {  // two instances, interleaved in one thread
    Raw a, b;
    ASSERT_EQ(a.init(), fmi2OK);
    ASSERT_EQ(b.init(), fmi2OK);
    drive(a);
    drive(b);
    std::vector<std::vector<double>> ra, rb;
    for (int i = 0; i < 5; ++i) {
      ra.push_back(steps(a, i * 1e-3, 1e-3, 1)[0]);
      rb.push_back(steps(b, i * 1e-3, 1e-3, 1)[0]);
    }
    EXPECT_TRUE(bit_identical(ra, alone));
    EXPECT_TRUE(bit_identical(rb, alone));
  }
  {  // two threads
    std::vector<std::vector<double>> r1, r2;
    std::thread t1([&] {
      Raw r;
      r1 = run5ms(r);
    });
    std::thread t2([&] {
      Raw r;
      r2 = run5ms(r);
    });
    t1.join();
    t2.join();
    EXPECT_TRUE(bit_identical(r1, alone));
    EXPECT_TRUE(bit_identical(r2, alone));
  }
}

TEST(FmuHumanBody, CommunicationStepsAgreeWithinTheIntegratorTolerance) {
  // 10 ms of the drive() inputs with communication steps of 0.1 ms, 1 ms and an irregular mix:
  // the kinematics at 10 ms agree within 10 (rtol x 1 m + atol) (positions are of the order of
  // 1 m, angles of 1 rad), for the former default (ARKODE ERK, rtol 1e-6, atol 1e-8) and the
  // default (ros2 at its default tolerances). The internal steps follow the
  // communication steps (the SUNDIALS methods restart at every step, for bit-identical FMU
  // states; ros2 takes powers of two of each), so the runs are not identical.
  const std::vector<std::string> names = {"head.cg.pos.x", "head.cg.pos.z", "t1.pos.x",
                                          "pelvis.pos.x",  "head.angle.y",  "t1.angle.y"};
  // The default integrator's tolerances, as the model description declares them.
  const auto& md = fmu().description();
  const double def_rtol = std::stod(md.variable("integrator.rtol").start.value());
  const double def_atol = std::stod(md.variable("integrator.atol").start.value());
  struct Method {
    const char* name;
    double rtol, atol;
  };
  for (const Method& method :
       {Method{"arkode_erk", 1e-6, 1e-8}, Method{"ros2", def_rtol, def_atol}}) {
    auto run = [&](const std::vector<double>& hs) {
      Raw r;
      EXPECT_EQ(r.set("integrator.rtol", method.rtol), fmi2OK);
      EXPECT_EQ(r.set("integrator.atol", method.atol), fmi2OK);
      const fmi2ValueReference ref = vr("integrator.method");
      const fmi2String value = method.name;
      EXPECT_EQ(r.f.SetString(r.c, &ref, 1, &value), fmi2OK);
      EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
      drive(r);
      double t = 0.0;
      for (double h : hs) {
        EXPECT_EQ(r.f.DoStep(r.c, t, h, fmi2True), fmi2OK) << r.log.all();
        t += h;
      }
      std::vector<double> v;
      for (const auto& n : names) v.push_back(r.get(n));
      return v;
    };
    const std::vector<double> fine = run(std::vector<double>(100, 1e-4));
    const std::vector<double> coarse = run(std::vector<double>(10, 1e-3));
    const std::vector<double> mix =
        run({0.5e-3, 1.5e-3, 0.2e-3, 2.8e-3, 1e-3, 0.7e-3, 1.3e-3, 2e-3});  // sums to 10 ms
    const double tol = 10.0 * (method.rtol * 1.0 + method.atol);
    double worst = 0.0;
    for (size_t i = 0; i < names.size(); ++i) {
      EXPECT_NEAR(coarse[i], fine[i], tol) << method.name << " " << names[i];
      EXPECT_NEAR(mix[i], fine[i], tol) << method.name << " " << names[i];
      worst = std::max({worst, std::abs(coarse[i] - fine[i]), std::abs(mix[i] - fine[i])});
    }
    std::printf("%s: communication steps agree within %.3g (tolerance %.3g)\n", method.name, worst,
                tol);
    // The run moved: the comparison is not between resting bodies.
    EXPECT_GT(std::abs(fine[0] - run({1e-4})[0]), 1e-3);
  }
}

TEST(FmuHumanBody, SerializedStateContinuesBitIdentically) {
  Raw r;
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  drive(r);
  steps(r, 0.0, 1e-3, 3);
  fmi2FMUstate state = nullptr;
  ASSERT_EQ(r.f.GetFMUstate(r.c, &state), fmi2OK) << r.log.all();
  size_t size = 0;
  ASSERT_EQ(r.f.SerializedFMUstateSize(r.c, state, &size), fmi2OK);
  std::vector<fmi2Byte> bytes(size);
  ASSERT_EQ(r.f.SerializeFMUstate(r.c, state, bytes.data(), bytes.size()), fmi2OK);
  ASSERT_EQ(r.f.FreeFMUstate(r.c, &state), fmi2OK);
  EXPECT_EQ(state, nullptr);
  // Change an input after the save: the restored state carries the inputs it was saved with.
  const auto first = steps(r, 3e-3, 1e-3, 4);
  ASSERT_EQ(r.set("sled.acc.z", 30.0), fmi2OK);
  steps(r, 7e-3, 1e-3, 1);

  fmi2FMUstate restored = nullptr;
  ASSERT_EQ(r.f.DeSerializeFMUstate(r.c, bytes.data(), bytes.size(), &restored), fmi2OK)
      << r.log.all();
  ASSERT_EQ(r.f.SetFMUstate(r.c, restored), fmi2OK) << r.log.all();
  EXPECT_EQ(r.get("sled.acc.z"), 0.0);
  const auto second = steps(r, 3e-3, 1e-3, 4);
  EXPECT_TRUE(bit_identical(first, second));
  ASSERT_EQ(r.f.FreeFMUstate(r.c, &restored), fmi2OK);

  // A corrupted buffer (one byte of the payload flipped) and a truncated one are refused.
  std::vector<fmi2Byte> corrupted = bytes;
  corrupted[corrupted.size() / 2] ^= 0x40;
  fmi2FMUstate s = nullptr;
  EXPECT_EQ(r.f.DeSerializeFMUstate(r.c, corrupted.data(), corrupted.size(), &s), fmi2Error);
  EXPECT_EQ(s, nullptr);
  EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2DeSerializeFMUstate", "checksum mismatch"))
      << r.log.all();
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
  EXPECT_EQ(r.f.DeSerializeFMUstate(r.c, bytes.data(), 10, &s), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2DeSerializeFMUstate", "too short")) << r.log.all();
  EXPECT_EQ(s, nullptr);
}

TEST(FmuHumanBody, ResetAndRerunIdentical) {
  Raw r;
  const auto first = run5ms(r);
  ASSERT_EQ(r.f.Terminate(r.c), fmi2OK);
  ASSERT_EQ(r.f.Reset(r.c), fmi2OK);
  // Reset restores the start values: an input read back after initialization is 0 again.
  ASSERT_EQ(r.init(), fmi2OK);
  EXPECT_EQ(r.get("sled.acc.x"), 0.0);
  drive(r);
  const auto second = steps(r, 0.0, 1e-3, 5);
  EXPECT_TRUE(bit_identical(first, second));
}

// The seated start is found once per process and set-up (issue 23): after fmi2Reset and in
// another instance with the same parameters it comes from the cache of seated starts, the same
// to the bit, and the instance is up within a fraction of the first one's time.
TEST(FmuHumanBody, SeatedStartReusedAfterResetAndByAnotherInstance) {
  auto setup = [](Raw& r) {
    for (const auto& [name, value] : {std::pair<const char*, const char*>{"seat", "rigid"},
                                      {"belts", "nbdl_harness"},
                                      {"posture_maintenance", "spine_hips"}}) {
      const fmi2ValueReference ref = vr(name);
      const fmi2String v = value;
      ASSERT_EQ(r.f.SetString(r.c, &ref, 1, &v), fmi2OK);
    }
    // A settling time no other test of this process uses: the first start is computed here.
    ASSERT_EQ(r.set("posture_maintenance.settle_time", 0.35), fmi2OK);
  };
  using Clock = std::chrono::steady_clock;
  Raw a;
  setup(a);
  const auto t0 = Clock::now();
  ASSERT_EQ(a.init(), fmi2OK) << a.log.all();
  const double first = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_TRUE(a.log.contains(fmi2OK, "initial state: settled 0.35 s")) << a.log.all();
  EXPECT_FALSE(a.log.contains(fmi2OK, "from the cache of seated starts")) << a.log.all();
  const std::vector<double> start = a.outputs();
  ASSERT_EQ(a.f.Reset(a.c), fmi2OK);
  setup(a);
  ASSERT_EQ(a.init(), fmi2OK) << a.log.all();
  EXPECT_TRUE(a.log.contains(fmi2OK, "from the cache of seated starts")) << a.log.all();
  EXPECT_TRUE(a.outputs() == start);
  Raw b;
  setup(b);
  const auto t1 = Clock::now();
  ASSERT_EQ(b.init(), fmi2OK) << b.log.all();
  const double again = std::chrono::duration<double>(Clock::now() - t1).count();
  EXPECT_TRUE(b.log.contains(fmi2OK, "from the cache of seated starts")) << b.log.all();
  EXPECT_TRUE(b.outputs() == start);
  // Not a timing test (that is BM_Initialize_50M_Posture): the cached start does no settling
  // and builds no model, so it is far cheaper whatever the machine's load.
  std::printf("initialization %.3f s, again from the caches %.3f s\n", first, again);
  EXPECT_LT(again, first);
}

}  // namespace

namespace {

TEST(FmuHumanBody, NumericalFailureEndsTheStepWithAMessage) {
  Raw r;
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  steps(r, 0.0, 1e-3, 1);
  const auto before = r.outputs();
  // A finite but absurd force: the accelerations overflow.
  ASSERT_EQ(r.set("port.head.force.x", 1e300), fmi2OK);
  const fmi2Status s = r.f.DoStep(r.c, 1e-3, 1e-3, fmi2True);
  EXPECT_EQ(s, fmi2Discard) << r.log.all();
  EXPECT_TRUE(r.log.contains(fmi2Discard, "fmi2DoStep: numerical failure", "kept at 0.001 s"))
      << r.log.all();
  double t = 0.0;
  ASSERT_EQ(r.f.GetRealStatus(r.c, fmi2LastSuccessfulTime, &t), fmi2OK);
  EXPECT_EQ(t, 1e-3);
  // The outputs stay those of the last successful time (finite, no NaN), and in the state step
  // failed the instance may be terminated; a further step is refused.
  const auto after = r.outputs();
  EXPECT_EQ(after[0], before[0]);  // port.sternum.pos.x: a function of the state only
  for (const double v : after) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(r.f.DoStep(r.c, 1e-3, 1e-3, fmi2True), fmi2Error);
  EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2DoStep", "not allowed in the state step failed"));
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
  // From step failed, a saved state brings the instance back.
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  steps(r, 0.0, 1e-3, 1);
  fmi2FMUstate saved = nullptr;
  ASSERT_EQ(r.f.GetFMUstate(r.c, &saved), fmi2OK);
  ASSERT_EQ(r.set("port.head.force.x", 1e300), fmi2OK);
  EXPECT_EQ(r.f.DoStep(r.c, 1e-3, 1e-3, fmi2True), fmi2Discard);
  ASSERT_EQ(r.f.SetFMUstate(r.c, saved), fmi2OK) << r.log.all();
  EXPECT_EQ(r.outputs(), before);
  EXPECT_EQ(r.f.FreeFMUstate(r.c, &saved), fmi2OK);
  EXPECT_EQ(r.f.Terminate(r.c), fmi2OK);
}

}  // namespace
