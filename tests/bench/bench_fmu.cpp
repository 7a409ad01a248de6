// Benchmarks of the HumanBody FMU through the master, as an importer sees it, and of the model's
// construction stages (the figures: instantiate plus initialize, one communication step,
// the default load case's real-time factor is printed by `hbm run`).
//
//   BM_LoadModelData         body::load_model_data of the shipped data (the skin template with
//                            assimp, the tables): what one FMU instance reads once.
//   BM_BuildHuman/<preset>   body::build_human from loaded data (shape fit, skin, skeleton,
//                            volume integration, joint resistance).
//   BM_FmuInstantiateInitialize  fmi2Instantiate, SetupExperiment, Enter/ExitInitializationMode,
//                            fmi2FreeInstance (a fresh instance each iteration: reads the
//                            resources and builds the 50M model).
//   BM_FmuDoStep1ms          one 1 ms fmi2DoStep of the 50M model under a 10 g frontal sled
//                            acceleration (the wall time per simulated ms: real time is 1 ms).
//   BM_Initialize_50M_Posture/cold  fmi2Instantiate to fmi2ExitInitializationMode of the 50M in
//                            the NBDL set-up (rigid seat, harness, body-part contact, posture
//                            maintenance spine_hips): the model built and the seated start read
//                            from the FMU's resources/seated_starts, as a new process (`hbm run`)
//                            starts the shipped NBDL case. One iteration, the first of the
//                            process with these parameters (run it alone or first:
//                            --benchmark_filter=Initialize).
//   BM_Initialize_50M_Posture/settle  the same with seated_start.reuse off: the model from the
//                            process's cache, the seated start settled afresh (what a set-up
//                            with no stored start costs beyond the model's construction).
//   BM_Initialize_50M_Posture/cached  the same again: the process's caches of model data, models
//                            and seated starts (hbm/sim/occupant.hpp) serve it.
//   BM_NBDL_0p3s             validation/cases/nbdl_15g_frontal.json through the master as
//                            `hbm run` runs it (0.3 s, 1 ms steps, every output recorded), the
//                            instance's start from the caches; counters: initialize_s and
//                            simulate_s of the last iteration.
// Run: build/bin/hbm_bench_fmu (HBM_FMU_FILE compiled in; --benchmark_filter=... as usual).
#include <benchmark/benchmark.h>

#include <string>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/body/human.hpp"
#include "hbm/body/model_data.hpp"
#include "hbm/data_dir.hpp"
#include "hbm/master/fmu.hpp"
#include "hbm/master/load_case.hpp"
#include "hbm/master/simulation.hpp"

namespace {

const hbm::master::Fmu& fmu() {
  static const hbm::master::Fmu f(HBM_FMU_FILE);
  return f;
}

void BM_LoadModelData(benchmark::State& st) {
  for (auto _ : st) benchmark::DoNotOptimize(hbm::body::load_model_data(hbm::data_dir()));
}
BENCHMARK(BM_LoadModelData)->Unit(benchmark::kMillisecond);

void BM_BuildHuman(benchmark::State& st, const char* preset) {
  const auto data = hbm::body::load_model_data(hbm::data_dir());
  const auto size = hbm::anthropometry::preset(preset);
  for (auto _ : st) benchmark::DoNotOptimize(hbm::body::build_human(size, *data));
}
BENCHMARK_CAPTURE(BM_BuildHuman, 50M, "50M")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_BuildHuman, 95M, "95M")->Unit(benchmark::kMillisecond);

void BM_FmuInstantiateInitialize(benchmark::State& st) {
  const auto& f = fmu();
  for (auto _ : st) {
    hbm::master::Instance in(f, "bench");
    in.setup_experiment(0.0);
    in.enter_initialization_mode();
    in.exit_initialization_mode();
  }
}
BENCHMARK(BM_FmuInstantiateInitialize)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

void BM_FmuDoStep1ms(benchmark::State& st) {
  hbm::master::Instance in(fmu(), "bench");
  in.setup_experiment(0.0);
  in.enter_initialization_mode();
  in.exit_initialization_mode();
  in.set("sled.acc.x", -98.1);  // 10 g deceleration (J211 x forward)
  double t = 0.0;
  for (auto _ : st) {
    in.do_step(t, 1e-3);
    t += 1e-3;
  }
  st.counters["real_time_factor"] =
      benchmark::Counter(1e-3 * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FmuDoStep1ms)->Unit(benchmark::kMillisecond)->Iterations(50)->UseRealTime();

// The NBDL set-up's parameters (validation/cases/nbdl_15g_frontal.json without the pulse).
void initialize_nbdl_setup(bool reuse) {
  hbm::master::Instance in(fmu(), "bench");
  in.setup_experiment(0.0);
  in.set("seated_start.reuse", std::string(reuse ? "on" : "off"));
  in.set("seat", std::string("rigid"));
  in.set("belts", std::string("nbdl_harness"));
  in.set("contact.internal", std::string("on"));
  in.set("posture_maintenance", std::string("spine_hips"));
  in.set("floor", std::string("plane"));
  in.set("limbs.hands", std::string("on_thighs"));
  in.enter_initialization_mode();
  in.exit_initialization_mode();
}

void BM_Initialize_50M_Posture(benchmark::State& st, bool reuse) {
  for (auto _ : st) initialize_nbdl_setup(reuse);
}
BENCHMARK_CAPTURE(BM_Initialize_50M_Posture, cold, true)
    ->Name("BM_Initialize_50M_Posture/cold")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Initialize_50M_Posture, settle, false)
    ->Name("BM_Initialize_50M_Posture/settle")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_Initialize_50M_Posture, cached, true)
    ->Name("BM_Initialize_50M_Posture/cached")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();

void BM_NBDL_0p3s(benchmark::State& st) {
  const hbm::master::LoadCase lc = hbm::master::read_load_case(
      std::string(HBM_SOURCE_DIR) + "/validation/cases/nbdl_15g_frontal.json", HBM_FMU_FILE);
  const hbm::master::RunOptions opt = hbm::master::prepare_run(lc, fmu().description());
  hbm::master::Recording rec;
  for (auto _ : st) rec = hbm::master::simulate(fmu(), opt);
  st.counters["initialize_s"] = rec.wall_time_initialize;
  st.counters["simulate_s"] = rec.wall_time_simulate;
  st.counters["real_time_factor"] = 0.3 / rec.wall_time_simulate;
}
BENCHMARK(BM_NBDL_0p3s)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
