// The HumanBody FMU's call-order state machine against the table of the FMI 2.0 standard
// (FMI 2.0.x, section 4.2.4 "State Machine of Calling Sequence from Master to Slave"): every fmi2
// function with instance in every reachable state (instantiated, initialization mode, step
// complete, step failed, terminated, error; step in progress and step canceled never occur, since
// fmi2DoStep never returns fmi2Pending), then NULL arguments, then instantiate/free cycles.
// The calls go straight to the fmi2 functions the master loaded (tests/common/fmu_raw.hpp).
//
// Leaks: the CI runs the unit tests in an ASan+UBSan build with ASAN_OPTIONS=detect_leaks=1, so an
// instance or FMU state the FMU does not free (fmi2FreeInstance, fmi2FreeFMUstate) fails there;
// the cycles below are the main probe.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "../common/fmu_raw.hpp"

namespace {

using namespace hbm::fmu_test;

// Error: after a refused call once the simulation exists; ErrorEarly: after a refused call in
// the instantiated state, before any simulation (issue 24: fmi2GetReal was refused there).
enum class St {
  Instantiated,
  InitializationMode,
  StepComplete,
  StepFailed,
  Terminated,
  Error,
  ErrorEarly
};
constexpr std::array kStates = {St::Instantiated, St::InitializationMode, St::StepComplete,
                                St::StepFailed,   St::Terminated,         St::Error,
                                St::ErrorEarly};

// The FMU's name of a state (in its messages).
const char* name(St s) {
  switch (s) {
    case St::Instantiated:
      return "instantiated";
    case St::InitializationMode:
      return "initialization mode";
    case St::StepComplete:
      return "step complete";
    case St::StepFailed:
      return "step failed";
    case St::Terminated:
      return "terminated";
    case St::Error:
    case St::ErrorEarly:
      return "error";
  }
  return "?";
}

// A cell of the matrix.
enum class Expect {
  A,  // allowed by the table: answers the row's status, logs no error
  R,  // forbidden by the table: fmi2Error, an error message naming the function and the state
  U,  // a capability the FMU declares absent: fmi2Error with the row's reason, in every state
  W,  // allowed, but some values are not there (outputs before a simulation): fmi2Warning
};
using enum Expect;

// Serialized FMU state of a default instance at t = 0 (step complete), made once.
const std::vector<fmi2Byte>& saved_bytes() {
  static const std::vector<fmi2Byte> bytes = [] {
    Raw r;
    EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
    fmi2FMUstate s = nullptr;
    EXPECT_EQ(r.f.GetFMUstate(r.c, &s), fmi2OK) << r.log.all();
    size_t n = 0;
    EXPECT_EQ(r.f.SerializedFMUstateSize(r.c, s, &n), fmi2OK);
    std::vector<fmi2Byte> b(n);
    EXPECT_EQ(r.f.SerializeFMUstate(r.c, s, b.data(), b.size()), fmi2OK);
    EXPECT_EQ(r.f.FreeFMUstate(r.c, &s), fmi2OK);
    return b;
  }();
  return bytes;
}

// One instance brought to a state, holding an FMU state of its own (deserialized while still
// instantiated) for the rows that take one.
struct Cell {
  std::optional<Raw> r;
  fmi2FMUstate state = nullptr;
};

// The legal sequence from a fresh instance to s.
void reach(Cell& k, St s) {
  Raw& r = *k.r;
  ASSERT_NE(r.c, nullptr) << r.log.all();
  const auto& b = saved_bytes();
  ASSERT_EQ(r.f.DeSerializeFMUstate(r.c, b.data(), b.size(), &k.state), fmi2OK) << r.log.all();
  if (s == St::Instantiated) return;
  if (s == St::ErrorEarly) {  // an illegal call before initialization
    ASSERT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2Error);
    return;
  }
  ASSERT_EQ(r.f.SetupExperiment(r.c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
  ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2OK);
  if (s == St::InitializationMode) return;
  ASSERT_EQ(r.f.ExitInitializationMode(r.c), fmi2OK) << r.log.all();
  switch (s) {
    case St::StepFailed:  // a finite but absurd force: the step fails numerically at once
      ASSERT_EQ(r.set("port.head.force.x", 1e300), fmi2OK);
      ASSERT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2Discard) << r.log.all();
      break;
    case St::Terminated:
      ASSERT_EQ(r.f.Terminate(r.c), fmi2OK);
      break;
    case St::Error:  // an illegal call after initialization
      ASSERT_EQ(r.f.EnterInitializationMode(r.c), fmi2Error);
      break;
    default:
      break;
  }
}

struct Row {
  const char* fn;
  std::array<Expect, 7> in;  // by kStates
  std::function<fmi2Status(Cell&)> call;
  fmi2Status ok = fmi2OK;     // the status when allowed
  const char* why = nullptr;  // U and a refusal not worded by state: text of the message
};

// Valid arguments throughout, so that only the state decides. The FMU has no Integer, Boolean or
// String input, so Get/Set Integer/Boolean and SetString go with nvr = 0 (the state is checked
// first); SetReal sets an input (a parameter would be refused after initialization for being
// fixed, not for the state).
std::vector<Row> rows() {
  const fmi2ValueReference reals[] = {vr("gravity"), vr("sled.acc.x"), vr("head.cg.pos.x")};
  const fmi2ValueReference input = vr("sled.acc.x"), output = vr("head.cg.pos.x");
  const fmi2ValueReference preset = vr("body.preset");
  const auto status_row = [](const char* fn, std::function<fmi2Status(Cell&)> call, fmi2Status ok) {
    return Row{fn, {R, R, A, A, A, R, R}, std::move(call), ok};
  };
  return {
      {"fmi2SetDebugLogging",
       {A, A, A, A, A, A, A},
       [](Cell& k) {
         const fmi2String cat[] = {"logStatusError"};
         return k.r->f.SetDebugLogging(k.r->c, fmi2True, 1, cat);
       }},
      {"fmi2SetupExperiment",
       {A, R, R, R, R, R, R},
       [](Cell& k) { return k.r->f.SetupExperiment(k.r->c, fmi2True, 1e-6, 0.0, fmi2True, 0.3); }},
      {"fmi2EnterInitializationMode",
       {A, R, R, R, R, R, R},
       [](Cell& k) { return k.r->f.EnterInitializationMode(k.r->c); }},
      {"fmi2ExitInitializationMode",
       {R, A, R, R, R, R, R},
       [](Cell& k) { return k.r->f.ExitInitializationMode(k.r->c); }},
      {"fmi2Terminate", {R, R, A, A, R, R, R}, [](Cell& k) { return k.r->f.Terminate(k.r->c); }},
      {"fmi2Reset", {A, A, A, A, A, A, A}, [](Cell& k) { return k.r->f.Reset(k.r->c); }},
      // A parameter, an input and an output: in the error state before a simulation, the output
      // reads NaN with a warning.
      {"fmi2GetReal",
       {R, A, A, A, A, A, W},
       [=](Cell& k) {
         double v[3] = {};
         return k.r->f.GetReal(k.r->c, reals, 3, v);
       }},
      {"fmi2GetInteger",
       {R, A, A, A, A, A, A},
       [=](Cell& k) {
         fmi2Integer v = 0;
         return k.r->f.GetInteger(k.r->c, &input, 0, &v);
       }},
      {"fmi2GetBoolean",
       {R, A, A, A, A, A, A},
       [=](Cell& k) {
         fmi2Boolean v = 0;
         return k.r->f.GetBoolean(k.r->c, &input, 0, &v);
       }},
      {"fmi2GetString",
       {R, A, A, A, A, A, A},
       [=](Cell& k) {
         fmi2String v = nullptr;
         return k.r->f.GetString(k.r->c, &preset, 1, &v);
       }},
      {"fmi2SetReal",
       {A, A, A, R, R, R, R},
       [=](Cell& k) {
         const double v = 0.0;
         return k.r->f.SetReal(k.r->c, &input, 1, &v);
       }},
      {"fmi2SetInteger",
       {A, A, A, R, R, R, R},
       [=](Cell& k) {
         const fmi2Integer v = 0;
         return k.r->f.SetInteger(k.r->c, &input, 0, &v);
       }},
      {"fmi2SetBoolean",
       {A, A, A, R, R, R, R},
       [=](Cell& k) {
         const fmi2Boolean v = 0;
         return k.r->f.SetBoolean(k.r->c, &input, 0, &v);
       }},
      {"fmi2SetString",
       {A, A, A, R, R, R, R},
       [=](Cell& k) {
         const fmi2String v = "50M";
         return k.r->f.SetString(k.r->c, &preset, 0, &v);
       }},
      {"fmi2GetFMUstate",
       {A, A, A, A, A, A, A},
       [](Cell& k) {
         fmi2FMUstate s = nullptr;
         const fmi2Status st = k.r->f.GetFMUstate(k.r->c, &s);
         EXPECT_EQ(st == fmi2OK, s != nullptr);
         EXPECT_EQ(k.r->f.FreeFMUstate(k.r->c, &s), fmi2OK);
         return st;
       },
       fmi2OK},
      {"fmi2SetFMUstate",
       {A, A, A, A, A, A, A},
       [](Cell& k) { return k.r->f.SetFMUstate(k.r->c, k.state); },
       fmi2OK},
      {"fmi2FreeFMUstate",
       {A, A, A, A, A, A, A},
       [](Cell& k) {
         const fmi2Status st = k.r->f.FreeFMUstate(k.r->c, &k.state);
         EXPECT_EQ(k.state, nullptr);
         return st;
       }},
      {"fmi2SerializedFMUstateSize",
       {A, A, A, A, A, A, A},
       [](Cell& k) {
         size_t n = 0;
         const fmi2Status st = k.r->f.SerializedFMUstateSize(k.r->c, k.state, &n);
         if (st == fmi2OK) {
           EXPECT_EQ(n, saved_bytes().size());
         }
         return st;
       }},
      {"fmi2SerializeFMUstate",
       {A, A, A, A, A, A, A},
       [](Cell& k) {
         std::vector<fmi2Byte> b(saved_bytes().size());
         const fmi2Status st = k.r->f.SerializeFMUstate(k.r->c, k.state, b.data(), b.size());
         if (st == fmi2OK) {
           EXPECT_EQ(b, saved_bytes());
         }
         return st;
       }},
      {"fmi2DeSerializeFMUstate",
       {A, A, A, A, A, A, A},
       [](Cell& k) {
         fmi2FMUstate s = nullptr;
         const auto& b = saved_bytes();
         const fmi2Status st = k.r->f.DeSerializeFMUstate(k.r->c, b.data(), b.size(), &s);
         EXPECT_EQ(k.r->f.FreeFMUstate(k.r->c, &s), fmi2OK);
         return st;
       }},
      // The table allows it from initialization mode on, but providesDirectionalDerivative =
      // false: an importer must not call it; the FMU refuses it in every state.
      {"fmi2GetDirectionalDerivative",
       {U, U, U, U, U, U, U},
       [=](Cell& k) {
         const double dk = 1.0;
         double du = 0.0;
         return k.r->f.GetDirectionalDerivative(k.r->c, &output, 1, &input, 1, &dk, &du);
       },
       fmi2OK,
       "directional derivatives are not provided"},
      {"fmi2SetRealInputDerivatives",
       {A, A, A, R, R, R, R},
       [=](Cell& k) {
         const fmi2Integer order = 1;
         const double v = 0.0;
         return k.r->f.SetRealInputDerivatives(k.r->c, &input, 1, &order, &v);
       }},
      // Allowed from step complete on by the table, but maxOutputDerivativeOrder = 0.
      {"fmi2GetRealOutputDerivatives",
       {U, U, U, U, U, U, U},
       [=](Cell& k) {
         const fmi2Integer order = 1;
         double v = 0.0;
         return k.r->f.GetRealOutputDerivatives(k.r->c, &output, 1, &order, &v);
       },
       fmi2OK,
       "output derivatives are not provided"},
      {"fmi2DoStep",
       {R, R, A, R, R, R, R},
       [](Cell& k) { return k.r->f.DoStep(k.r->c, 0.0, 1e-3, fmi2True); }},
      // Allowed in step in progress only, which never occurs.
      {"fmi2CancelStep",
       {R, R, R, R, R, R, R},
       [](Cell& k) { return k.r->f.CancelStep(k.r->c); },
       fmi2OK,
       "no asynchronous step to cancel"},
      // fmi2DoStepStatus and fmi2PendingStatus exist only after fmi2Pending, and no Integer status
      // is defined: fmi2Discard where allowed.
      status_row(
          "fmi2GetStatus",
          [](Cell& k) {
            fmi2Status v = fmi2OK;
            return k.r->f.GetStatus(k.r->c, fmi2DoStepStatus, &v);
          },
          fmi2Discard),
      status_row(
          "fmi2GetRealStatus",
          [](Cell& k) {
            double t = -1.0;
            const fmi2Status st = k.r->f.GetRealStatus(k.r->c, fmi2LastSuccessfulTime, &t);
            if (st == fmi2OK) {
              EXPECT_EQ(t, 0.0);
            }
            return st;
          },
          fmi2OK),
      status_row(
          "fmi2GetIntegerStatus",
          [](Cell& k) {
            fmi2Integer v = 0;
            return k.r->f.GetIntegerStatus(k.r->c, fmi2LastSuccessfulTime, &v);
          },
          fmi2Discard),
      status_row(
          "fmi2GetBooleanStatus",
          [](Cell& k) {
            fmi2Boolean v = fmi2True;
            const fmi2Status st = k.r->f.GetBooleanStatus(k.r->c, fmi2Terminated, &v);
            if (st == fmi2OK) {
              EXPECT_EQ(v, fmi2False);
            }
            return st;
          },
          fmi2OK),
      status_row(
          "fmi2GetStringStatus",
          [](Cell& k) {
            fmi2String v = nullptr;
            return k.r->f.GetStringStatus(k.r->c, fmi2PendingStatus, &v);
          },
          fmi2Discard),
      // Allowed in every state; void. The FMU state goes first (it needs the instance).
      {"fmi2FreeInstance",
       {A, A, A, A, A, A, A},
       [](Cell& k) {
         EXPECT_EQ(k.r->f.FreeFMUstate(k.r->c, &k.state), fmi2OK);
         k.r->f.FreeInstance(k.r->c);
         k.r->c = nullptr;
         return fmi2OK;
       }},
  };
}

bool logged_error(const std::vector<hbm::master::LogMessage>& ms, const std::string& a,
                  const std::string& b) {
  for (const auto& m : ms)
    if (m.status == fmi2Error && m.category == "logStatusError" &&
        m.message.find(a) != std::string::npos && m.message.find(b) != std::string::npos)
      return true;
  return false;
}

TEST(FmuCallMatrix, EveryFunctionInEveryStateFollowsTheStandardTable) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Row> table = rows();
  int cells = 0, refused = 0;
  // Per state, the first row starts from a fresh instance, the others from the same instance
  // returned to instantiated by fmi2Reset (the standard's equivalent of a new instance; it keeps
  // the built model, whose construction costs about 0.2 s in Release), or from a fresh one again
  // after fmi2FreeInstance.
  for (size_t i = 0; i < kStates.size(); ++i) {
    const St st = kStates[i];
    Cell k;
    for (const Row& row : table) {
      const Expect e = row.in[i];
      SCOPED_TRACE(std::string(row.fn) + " in the state " + name(st));
      if (!k.r || !k.r->c) {
        k.r.emplace();
      } else {
        ASSERT_EQ(k.r->f.Reset(k.r->c), fmi2OK) << k.r->log.all();
      }
      reach(k, st);
      if (testing::Test::HasFatalFailure()) return;
      const size_t before = k.r->log.size();
      const fmi2Status s = row.call(k);
      const auto ms = k.r->log.since(before);
      ++cells;
      if (e == A || e == W) {
        EXPECT_EQ(s, e == W ? fmi2Warning : row.ok) << k.r->log.all();
        EXPECT_FALSE(logged_error(ms, "", "")) << k.r->log.all();
      } else {
        ++refused;
        EXPECT_EQ(s, fmi2Error) << k.r->log.all();
        const std::string why =
            row.why ? row.why : std::string("not allowed in the state ") + name(st);
        EXPECT_TRUE(logged_error(ms, row.fn, why)) << "expected '" << why << "'\n"
                                                   << k.r->log.all();
        // The refusal left the instance in the error state: fmi2Reset (allowed there) brings it
        // back to instantiated, where fmi2EnterInitializationMode is legal (the instance is freed
        // after the state's last row, or by fmi2FreeInstance's row).
        EXPECT_EQ(k.r->f.Reset(k.r->c), fmi2OK) << k.r->log.all();
        EXPECT_EQ(k.r->f.EnterInitializationMode(k.r->c), fmi2OK) << k.r->log.all();
      }
      if (k.r->c) {
        EXPECT_EQ(k.r->f.FreeFMUstate(k.r->c, &k.state), fmi2OK);
      }
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%d cells (%zu functions x %zu states), %d refused: %.2f s wall\n", cells,
              table.size(), kStates.size(), refused, s);
  EXPECT_EQ(cells, 31 * 7);
}

// Issue 24, item 1: after an error before any simulation, fmi2GetReal answers for diagnosis (it
// was refused: "not allowed in the state error before a simulation exists"): the parameters and
// inputs as set, the outputs NaN with a warning naming them, and no simulation built.
TEST(FmuCallMatrix, GetRealAnswersInTheErrorStateBeforeASimulation) {
  Raw r;
  ASSERT_EQ(r.set("gravity", 9.5), fmi2OK);
  ASSERT_EQ(r.set("sled.acc.x", -3.0), fmi2OK);
  ASSERT_EQ(r.f.DoStep(r.c, 0.0, 1e-3, fmi2True), fmi2Error);  // illegal: instantiated
  const fmi2ValueReference refs[] = {vr("gravity"), vr("sled.acc.x"), vr("head.cg.pos.x"),
                                     vr("injury.hic15")};
  double v[4] = {0.0, 0.0, 0.0, 0.0};
  const size_t before = r.log.size();
  EXPECT_EQ(r.f.GetReal(r.c, refs, 4, v), fmi2Warning) << r.log.all();
  EXPECT_EQ(v[0], 9.5);
  EXPECT_EQ(v[1], -3.0);
  EXPECT_TRUE(std::isnan(v[2]));
  EXPECT_TRUE(std::isnan(v[3]));
  bool warned = false;
  for (const auto& m : r.log.since(before)) {
    EXPECT_NE(m.status, fmi2Error) << m.message;
    if (m.status == fmi2Warning && m.message.find("head.cg.pos.x") != std::string::npos &&
        m.message.find("injury.hic15") != std::string::npos)
      warned = true;
  }
  EXPECT_TRUE(warned) << r.log.all();
  // Parameters alone: fmi2OK. Then the instance resets and runs.
  EXPECT_EQ(r.f.GetReal(r.c, refs, 2, v), fmi2OK) << r.log.all();
  EXPECT_EQ(r.f.Reset(r.c), fmi2OK);
  EXPECT_EQ(r.init(), fmi2OK) << r.log.all();
  EXPECT_TRUE(std::isfinite(r.get("head.cg.pos.x")));
}

// ---- NULL arguments: fmi2Error with a message naming the function, no crash ----

TEST(FmuCallMatrix, NullArgumentsAreRefusedWithAMessage) {
  Raw r;
  ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  const auto& f = r.f;
  const fmi2ValueReference ref = vr("sled.acc.x"), str = vr("body.preset");
  double v = 0.0;
  fmi2Integer iv = 0, order = 1;
  fmi2Boolean bv = 0;
  fmi2String sv = "50M";
  size_t size = 0;
  const auto& bytes = saved_bytes();
  fmi2FMUstate state = nullptr;
  ASSERT_EQ(f.DeSerializeFMUstate(r.c, bytes.data(), bytes.size(), &state), fmi2OK);
  struct Case {
    const char* fn;
    const char* why;
    std::function<fmi2Status()> call;
  };
  const std::vector<Case> cases = {
      {"fmi2GetReal", "NULL array", [&] { return f.GetReal(r.c, nullptr, 1, &v); }},
      {"fmi2GetReal", "NULL array", [&] { return f.GetReal(r.c, &ref, 1, nullptr); }},
      {"fmi2SetReal", "NULL array", [&] { return f.SetReal(r.c, nullptr, 1, &v); }},
      {"fmi2SetReal", "NULL array", [&] { return f.SetReal(r.c, &ref, 1, nullptr); }},
      {"fmi2GetString", "NULL array", [&] { return f.GetString(r.c, nullptr, 1, &sv); }},
      {"fmi2GetString", "NULL array", [&] { return f.GetString(r.c, &str, 1, nullptr); }},
      {"fmi2SetString", "NULL array", [&] { return f.SetString(r.c, nullptr, 1, &sv); }},
      {"fmi2GetInteger", "no Integer variables",
       [&] { return f.GetInteger(r.c, nullptr, 1, &iv); }},
      {"fmi2SetInteger", "no Integer variables",
       [&] { return f.SetInteger(r.c, &ref, 1, nullptr); }},
      {"fmi2GetBoolean", "no Boolean variables",
       [&] { return f.GetBoolean(r.c, nullptr, 1, &bv); }},
      {"fmi2SetBoolean", "no Boolean variables",
       [&] { return f.SetBoolean(r.c, &ref, 1, nullptr); }},
      {"fmi2SetRealInputDerivatives", "NULL array",
       [&] { return f.SetRealInputDerivatives(r.c, nullptr, 1, &order, &v); }},
      {"fmi2SetRealInputDerivatives", "NULL array",
       [&] { return f.SetRealInputDerivatives(r.c, &ref, 1, nullptr, &v); }},
      {"fmi2SetRealInputDerivatives", "NULL array",
       [&] { return f.SetRealInputDerivatives(r.c, &ref, 1, &order, nullptr); }},
      {"fmi2GetFMUstate", "NULL FMUstate pointer", [&] { return f.GetFMUstate(r.c, nullptr); }},
      {"fmi2SetFMUstate", "NULL", [&] { return f.SetFMUstate(r.c, nullptr); }},
      {"fmi2SerializedFMUstateSize", "NULL",
       [&] { return f.SerializedFMUstateSize(r.c, nullptr, &size); }},
      {"fmi2SerializedFMUstateSize", "size is NULL",
       [&] { return f.SerializedFMUstateSize(r.c, state, nullptr); }},
      {"fmi2SerializeFMUstate", "NULL",
       [&] { return f.SerializeFMUstate(r.c, nullptr, nullptr, 0); }},
      {"fmi2SerializeFMUstate", "buffer of",
       [&] { return f.SerializeFMUstate(r.c, state, nullptr, bytes.size()); }},
      {"fmi2DeSerializeFMUstate", "NULL",
       [&] { return f.DeSerializeFMUstate(r.c, nullptr, bytes.size(), &state); }},
      {"fmi2DeSerializeFMUstate", "NULL",
       [&] { return f.DeSerializeFMUstate(r.c, bytes.data(), bytes.size(), nullptr); }},
      {"fmi2SetDebugLogging", "NULL category list",
       [&] { return f.SetDebugLogging(r.c, fmi2True, 1, nullptr); }},
      {"fmi2GetStatus", "NULL value", [&] { return f.GetStatus(r.c, fmi2DoStepStatus, nullptr); }},
      {"fmi2GetRealStatus", "NULL value",
       [&] { return f.GetRealStatus(r.c, fmi2LastSuccessfulTime, nullptr); }},
      {"fmi2GetIntegerStatus", "NULL value",
       [&] { return f.GetIntegerStatus(r.c, fmi2LastSuccessfulTime, nullptr); }},
      {"fmi2GetBooleanStatus", "NULL value",
       [&] { return f.GetBooleanStatus(r.c, fmi2Terminated, nullptr); }},
      {"fmi2GetStringStatus", "NULL value",
       [&] { return f.GetStringStatus(r.c, fmi2PendingStatus, nullptr); }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.fn) + " / " + c.why);
    const size_t before = r.log.size();
    EXPECT_EQ(c.call(), fmi2Error);
    EXPECT_TRUE(logged_error(r.log.since(before), c.fn, c.why)) << r.log.all();
    // Usable afterwards: reset (the model is kept) and initialized again.
    ASSERT_EQ(r.f.Reset(r.c), fmi2OK);
    ASSERT_EQ(r.init(), fmi2OK) << r.log.all();
  }
  // The state given back untouched by the refused calls; freeing NULL is a no-op.
  EXPECT_NE(state, nullptr);
  EXPECT_EQ(f.FreeFMUstate(r.c, &state), fmi2OK);
  EXPECT_EQ(f.FreeFMUstate(r.c, nullptr), fmi2OK);
  EXPECT_EQ(f.FreeFMUstate(r.c, &state), fmi2OK);  // *FMUstate == NULL now
  // fmi2Instantiate without a name, a GUID or callbacks: NULL, no crash.
  const std::string guid = fmu().description().guid, loc = fmu().resource_location();
  EXPECT_EQ(f.Instantiate(nullptr, fmi2CoSimulation, guid.c_str(), loc.c_str(), &r.callbacks,
                          fmi2False, fmi2False),
            nullptr);
  EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2Instantiate", "empty instance name"));
  EXPECT_EQ(f.Instantiate("x", fmi2CoSimulation, nullptr, loc.c_str(), &r.callbacks, fmi2False,
                          fmi2False),
            nullptr);
  EXPECT_TRUE(r.log.contains(fmi2Error, "fmi2Instantiate", "(null)"));
  EXPECT_EQ(f.Instantiate("x", fmi2CoSimulation, guid.c_str(), loc.c_str(), nullptr, fmi2False,
                          fmi2False),
            nullptr);
}

// ---- Instantiate/free cycles (leaks show under ASan, see the top) ----

TEST(FmuCallMatrix, ThousandInstantiateFreeCycles) {
  const auto& f = fmu().functions();
  Log log;
  const fmi2CallbackFunctions cb{&record, nullptr, nullptr, nullptr, &log};
  const std::string guid = fmu().description().guid, loc = fmu().resource_location();
  auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 1000; ++i) {
    fmi2Component c = f.Instantiate("cycle", fmi2CoSimulation, guid.c_str(), loc.c_str(), &cb,
                                    fmi2False, fmi2False);
    ASSERT_NE(c, nullptr) << "cycle " << i << "\n" << log.all();
    f.FreeInstance(c);
  }
  const double bare = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Fewer through initialization: each builds the model (about 0.1 s in Release, see the report).
  constexpr int kInitialized = 10;
  t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kInitialized; ++i) {
    fmi2Component c = f.Instantiate("cycle", fmi2CoSimulation, guid.c_str(), loc.c_str(), &cb,
                                    fmi2False, fmi2False);
    ASSERT_NE(c, nullptr) << "cycle " << i << "\n" << log.all();
    EXPECT_EQ(f.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0), fmi2OK);
    EXPECT_EQ(f.EnterInitializationMode(c), fmi2OK);
    EXPECT_EQ(f.ExitInitializationMode(c), fmi2OK) << log.all();
    EXPECT_EQ(f.Terminate(c), fmi2OK);
    f.FreeInstance(c);
  }
  const double full = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(log.size(), 0u) << log.all();
  std::printf("1000 instantiate/free: %.3f s; %d through initialization/terminate: %.3f s\n", bare,
              kInitialized, full);
}

}  // namespace
