// Fuzz target (libFuzzer): the FMU's serialized state. One instance, built and initialized once,
// takes every input through fmi2DeSerializeFMUstate, then fmi2SetFMUstate and one fmi2DoStep of
// 1 ms where those succeed, then reads every output.
//
// Input: a mode byte, then the serialized state. Mode bit 0 set: the target reseals the state
// first (recomputes the FNV-1a checksums of the outer block and of the running criteria's and
// the occupant state's blocks inside it, found by their magic), so that the fuzzer reaches the
// checks of the contents, as a state corrupted with valid checksums would (issue 24's probe).
// Mode bit 1 set: one fmi2DoStep of 2 us, by rk4 (two steps of 1 us, 8 evaluations of the
// equations of motion at the restored state: the default ros2 would first rebuild its Jacobian
// from the state, 4 s per input under the sanitizers); clear: the outputs are read at the
// restored state only, so that the fuzzer explores the checks of the contents at speed (200
// inputs/s) and the step on a part.
//
// Findings: any crash, sanitizer report or leak; and a trap if the FMU answers fmi2OK with a
// non-finite output, or a status outside the FMI 2.0 set. The seed corpus is written by the
// target itself when run with HBM_FUZZ_WRITE_SEEDS=DIR (states at t = 0 and 20 us, both modes).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#define HBM_FMI2_EXPORT_FUNCTIONS
#include "fmi2.h"
#include "hbm/fmu/variables.hpp"

namespace {

void logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...) {}

const fmi2CallbackFunctions kCallbacks{&logger, nullptr, nullptr, nullptr, nullptr};

std::uint64_t fnv1a64(const std::uint8_t* p, size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::uint64_t get_u64(const std::vector<std::uint8_t>& b, size_t at) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(b[at + i]) << (8 * i);
  return v;
}

void put_u64(std::vector<std::uint8_t>& b, size_t at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xffu);
}

// Recomputes the checksum of the block (magic 8, version 4, payload size 8, payload, FNV-1a 64)
// at `at`, if its announced size fits the buffer.
void reseal(std::vector<std::uint8_t>& b, size_t at) {
  if (at + 20 > b.size()) return;
  const std::uint64_t n = get_u64(b, at + 12);
  if (n > b.size() - at - 20 || b.size() - at - 20 - n < 8) return;
  put_u64(b, at + 20 + n, fnv1a64(b.data() + at + 20, n));
}

void reseal_all(std::vector<std::uint8_t>& b) {
  const std::string_view all(reinterpret_cast<const char*>(b.data()), b.size());
  for (std::string_view magic : {"HBMRUNCR", "HBMOCCST"}) {
    for (size_t at = all.find(magic); at != std::string_view::npos; at = all.find(magic, at + 1))
      reseal(b, at);
  }
  reseal(b, 0);  // the outer block last: it covers the inner ones
}

struct Fixture {
  fmi2Component c = nullptr;
  std::vector<fmi2ValueReference> outputs;
};

Fixture& fixture() {
  static Fixture f = [] {
    Fixture x;
    const std::string resources = std::string("file://") + HBM_FUZZ_RESOURCES;
    x.c = fmi2Instantiate("fuzz", fmi2CoSimulation, hbm::fmu::table().guid.c_str(),
                          resources.c_str(), &kCallbacks, fmi2False, fmi2False);
    const fmi2ValueReference method = hbm::fmu::table().find("integrator.method")->vr;
    const fmi2String rk4 = "rk4";
    if (!x.c || fmi2SetString(x.c, &method, 1, &rk4) != fmi2OK ||
        fmi2SetupExperiment(x.c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
        fmi2EnterInitializationMode(x.c) != fmi2OK ||
        fmi2ExitInitializationMode(x.c) > fmi2Warning) {
      std::fprintf(stderr, "fuzz_state: the FMU does not initialize\n");
      std::abort();
    }
    for (const auto& v : hbm::fmu::table().variables)
      if (v.causality == hbm::fmu::Causality::Output) x.outputs.push_back(v.vr);
    return x;
  }();
  return f;
}

// HBM_FUZZ_WRITE_SEEDS=DIR: the seed corpus, states of the fixture at t = 0 and 20 us.
void write_seeds(Fixture& f, const char* dir) {
  double t = 0.0;
  for (int seed = 0; seed < 2; ++seed) {
    fmi2FMUstate s = nullptr;
    size_t n = 0;
    if (fmi2GetFMUstate(f.c, &s) != fmi2OK || fmi2SerializedFMUstateSize(f.c, s, &n) != fmi2OK)
      std::abort();
    std::vector<char> b(n + 1);
    if (fmi2SerializeFMUstate(f.c, s, b.data() + 1, n) != fmi2OK) std::abort();
    fmi2FreeFMUstate(f.c, &s);
    for (char mode : {1, 3}) {  // resealed, without and with the step
      b[0] = mode;
      std::ofstream(std::string(dir) + "/state_t" + std::to_string(seed * 20) + "us_mode" +
                        std::to_string(mode),
                    std::ios::binary)
          .write(b.data(), static_cast<std::streamsize>(b.size()));
    }
    for (int k = 0; k < 2; ++k, t += 1e-5)
      if (fmi2DoStep(f.c, t, 1e-5, fmi2True) != fmi2OK) std::abort();
  }
  std::fprintf(stderr, "fuzz_state: wrote 4 seeds to %s\n", dir);
  std::exit(0);
}

}  // namespace

// Before any input: HBM_FUZZ_WRITE_SEEDS=DIR writes the seeds and ends the process.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* seeds = std::getenv("HBM_FUZZ_WRITE_SEEDS")) write_seeds(fixture(), seeds);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  Fixture& f = fixture();
  if (size < 1) return 0;
  std::vector<std::uint8_t> bytes(data + 1, data + size);
  if (data[0] & 1u) reseal_all(bytes);
  fmi2FMUstate s = nullptr;
  const fmi2Status ds = fmi2DeSerializeFMUstate(
      f.c, reinterpret_cast<const fmi2Byte*>(bytes.data()), bytes.size(), &s);
  if (ds != fmi2OK && ds != fmi2Error) __builtin_trap();
  if (ds == fmi2OK) {
    const fmi2Status ss = fmi2SetFMUstate(f.c, s);
    if (ss != fmi2OK && ss != fmi2Error) __builtin_trap();
    double t = 0.0;
    if (ss == fmi2OK && fmi2GetRealStatus(f.c, fmi2LastSuccessfulTime, &t) == fmi2OK) {
      if (data[0] & 2u) {
        const fmi2Status step = fmi2DoStep(f.c, t, 2e-6, fmi2True);
        if (step != fmi2OK && step != fmi2Discard && step != fmi2Error) __builtin_trap();
      }
      std::vector<double> out(f.outputs.size());
      const fmi2Status gs = fmi2GetReal(f.c, f.outputs.data(), f.outputs.size(), out.data());
      if (gs == fmi2OK)
        for (double x : out)
          if (!std::isfinite(x)) __builtin_trap();  // fmi2OK with a non-finite output
    }
    fmi2FreeFMUstate(f.c, &s);
  }
  return 0;
}
