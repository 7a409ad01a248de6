// The forward-dynamics stages of the seated occupant per evaluation of the ODE's right-hand side,
// at a state in the middle of a frontal impact (the 50M on the NBDL seat with the harness and
// body-part contact, 100 ms into a constant 15 g sled deceleration: seat, belts and contacts
// loaded). Issue 5's goal: the contact stage (all of the environment) no dearer than the
// articulated-body dynamics (aba) per evaluation.
//
//   BM_Kinematics        forward_kinematics with velocities (every stage needs it)
//   BM_Environment       all of Environment::apply: seat surfaces, belts, body-part contact
//   BM_SeatSurfaces      the skin contacts of cushion and back only
//   BM_Belts             the five harness belts only
//   BM_InternalContact   body-part contact only (broad, mid: separating axes then GJK, narrow)
//   BM_JointResistance   the lumped joint resistance of the 37 joints
//   BM_Aba               the articulated-body algorithm (loads given)
// Run: build/bin/hbm_bench_contact (--benchmark_filter=... as usual). Compare the figures of one
// run as ratios (shared machines are noisy).
#include <benchmark/benchmark.h>

#include <memory>

#include "hbm/multibody/algorithms.hpp"
#include "hbm/sim/occupant.hpp"

namespace {

using namespace hbm;

struct Scene {
  std::shared_ptr<const sim::OccupantModel> model;
  sim::OccupantState state;
  Eigen::VectorXd q, v, tau;
  Vec3 a0 = Vec3::Zero();
};

const Scene& scene() {
  static const Scene s = [] {
    sim::OccupantConfig c;
    c.environment.seat.enabled = true;
    c.environment.belts.system = sim::BeltSystem::NbdlHarness;
    c.environment.internal_contact = true;
    Scene sc;
    sc.model = std::make_shared<const sim::OccupantModel>(c);
    sim::OccupantSimulation sim(sc.model);
    const Vec3 acc(-15.0 * 9.81, 0.0, 0.0);  // J211: the sled decelerating
    sim.set_sled_acceleration(acc);
    sim.advance_to(0.1);
    sc.state = sim.state();
    const Model& m = sc.model->model();
    sc.q = Eigen::Map<const Eigen::VectorXd>(sc.state.y.data(), m.nq);
    normalize_configuration(m, sc.q);
    sc.v = Eigen::Map<const Eigen::VectorXd>(sc.state.y.data() + m.nq, m.nv);
    sc.tau = Eigen::VectorXd::Zero(m.nv);
    sc.a0 = sc.model->base_acceleration(acc);
    return sc;
  }();
  return s;
}

void BM_Kinematics(benchmark::State& st) {
  const Scene& s = scene();
  Data d(s.model->model());
  for (auto _ : st) {
    forward_kinematics(s.model->model(), d, s.q, s.v);
    benchmark::DoNotOptimize(d.p_base.data());
  }
}
BENCHMARK(BM_Kinematics)->Unit(benchmark::kMicrosecond);

void BM_Environment(benchmark::State& st) {
  const Scene& s = scene();
  Data d(s.model->model());
  forward_kinematics(s.model->model(), d, s.q, s.v);
  sim::EnvironmentLoads loads;
  for (auto _ : st) {
    clear_external_forces(d);
    s.model->environment().apply(d, s.state.environment, &loads, nullptr);
    benchmark::DoNotOptimize(d.f_ext.data());
  }
  st.counters["penetration_mm"] = 1e3 * loads.max_penetration;
  st.counters["cushion_N"] = -loads.cushion.z();
  st.counters["lap_N"] = loads.belt[2];
}
BENCHMARK(BM_Environment)->Unit(benchmark::kMicrosecond);

void BM_SeatSurfaces(benchmark::State& st) {
  const Scene& s = scene();
  const sim::Environment& e = s.model->environment();
  Data d(s.model->model());
  forward_kinematics(s.model->model(), d, s.q, s.v);
  int active = 0;
  for (auto _ : st) {
    clear_external_forces(d);
    active = 0;
    for (int i = 0; i < e.surface_count(); ++i)
      active += e.surface(i).apply(d, s.state.environment.surfaces[static_cast<size_t>(i)]).active;
    benchmark::DoNotOptimize(d.f_ext.data());
  }
  st.counters["nodes_active"] = active;
}
BENCHMARK(BM_SeatSurfaces)->Unit(benchmark::kMicrosecond);

void BM_Belts(benchmark::State& st) {
  const Scene& s = scene();
  const sim::Environment& e = s.model->environment();
  Data d(s.model->model());
  forward_kinematics(s.model->model(), d, s.q, s.v);
  for (auto _ : st) {
    clear_external_forces(d);
    for (size_t i = 0; i < e.belts().size(); ++i)
      benchmark::DoNotOptimize(e.belts()[i].apply(d, s.state.environment.belts[i]));
  }
}
BENCHMARK(BM_Belts)->Unit(benchmark::kMicrosecond);

void BM_InternalContact(benchmark::State& st) {
  const Scene& s = scene();
  const sim::Environment& e = s.model->environment();
  Data d(s.model->model());
  forward_kinematics(s.model->model(), d, s.q, s.v);
  contact::InternalStats stats;
  for (auto _ : st) {
    clear_external_forces(d);
    stats = e.internal()->apply(d, s.state.environment.internal);
    benchmark::DoNotOptimize(d.f_ext.data());
  }
  st.counters["pairs"] = static_cast<double>(e.internal()->pairs().size());
  st.counters["pairs_broad"] = stats.pairs_broad;
  st.counters["pairs_mid"] = stats.pairs_mid;
  st.counters["pairs_gjk"] = stats.pairs_gjk;
  st.counters["nodes_tested"] = stats.nodes_tested;
  st.counters["nodes_active"] = stats.nodes_active;
}
BENCHMARK(BM_InternalContact)->Unit(benchmark::kMicrosecond);

void BM_JointResistance(benchmark::State& st) {
  const Scene& s = scene();
  Eigen::VectorXd tau(s.model->model().nv);
  for (auto _ : st) {
    tau.setZero();
    s.model->resistance().add_generalized_forces(s.q, s.v, s.state.resistance, tau);
    benchmark::DoNotOptimize(tau.data());
  }
}
BENCHMARK(BM_JointResistance)->Unit(benchmark::kMicrosecond);

void BM_Aba(benchmark::State& st) {
  const Scene& s = scene();
  Data d(s.model->model());
  forward_kinematics(s.model->model(), d, s.q, s.v);
  clear_external_forces(d);
  s.model->environment().apply(d, s.state.environment, nullptr, nullptr);
  for (auto _ : st) benchmark::DoNotOptimize(aba(s.model->model(), d, s.q, s.v, s.tau, s.a0));
}
BENCHMARK(BM_Aba)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
