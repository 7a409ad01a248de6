// The seated start (issue 23): the settling by implicit relaxation against the explicit one, the
// cache of seated starts, and the stiffness audit (label "loadcase": whole-body settlings).
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "hbm/multibody/algorithms.hpp"
#include "hbm/sim/occupant.hpp"

using namespace hbm;

namespace {

sim::OccupantConfig nbdl_seat() {
  sim::OccupantConfig c;
  c.environment.seat.enabled = true;
  c.environment.belts.system = sim::BeltSystem::NbdlHarness;
  c.environment.internal_contact = true;
  c.posture_maintenance.enabled = true;
  return c;
}

}  // namespace

TEST(SeatedStart, ImplicitRelaxationAgreesWithTheExplicitSettling) {
  // The 0.5 s of settling of the NBDL set-up both ways (the shipped settle_time is 2.5 s; the
  // explicit settling of 2.5 s takes a minute or more, of 0.5 s a fraction of it). The body
  // drops into the fitted seat and harness, the arms swing down: the most dynamic part.
  for (double T : {0.5}) {
    sim::OccupantConfig ci = nbdl_seat();
    ci.posture_maintenance.settle_time = T;
    sim::OccupantConfig ce = ci;
    ce.posture_maintenance.settle_method = sim::SettleMethod::Integrator;
    // The explicit integrator of the settling before issue 23 (the former default).
    ce.integrator.method = sim::Method::ArkodeErk;
    ce.integrator.rtol = 1e-6;
    ce.integrator.atol = 1e-8;
    sim::OccupantSimulation si(std::make_shared<const sim::OccupantModel>(ci));
    sim::OccupantSimulation se(std::make_shared<const sim::OccupantModel>(ce));
    const auto oi = si.outputs(), oe = se.outputs();
    const double dh = (oi.pelvis_position - oe.pelvis_position).norm();
    const double dhead = (oi.head_cg_position - oe.head_cg_position).norm();
    const double dt1 = (oi.t1_position - oe.t1_position).norm();
    std::printf(
        "settle %.1f s: implicit %ld steps, %ld evaluations, %ld Jacobians; explicit %ld steps, "
        "%ld evaluations; H-point %.3f mm, head CG %.3f mm, T1 %.3f mm apart; H-point moved "
        "%.2f (implicit) and %.2f mm (explicit)\n",
        T, si.settle_report().steps, si.settle_report().evaluations, si.settle_report().jacobians,
        se.settle_report().steps, se.settle_report().evaluations, dh * 1e3, dhead * 1e3, dt1 * 1e3,
        si.settle_report().h_point_move.norm() * 1e3, se.settle_report().h_point_move.norm() * 1e3);
    EXPECT_LT(dh, 1e-3);
    EXPECT_LT(dhead, 1e-3);
    EXPECT_LT(dt1, 1e-3);
    // The implicit relaxation does the work of the explicit one in a small share of the
    // evaluations (the explicit integrator is held at steps of about 1e-5 s).
    EXPECT_LT(si.settle_report().evaluations, se.settle_report().evaluations / 10);
    // Both start at rest, the held torques equal to within the settled states' difference.
    const auto& ti = si.state().posture.torque;
    const auto& te = se.state().posture.torque;
    ASSERT_EQ(ti.size(), te.size());
    for (size_t k = 0; k < ti.size(); ++k)
      EXPECT_LT((ti[k] - te[k]).norm(), 0.5 + 0.05 * te[k].norm())
          << si.model().posture().joints()[k];
  }
}

TEST(SeatedStart, TheCacheGivesTheSettledStateBitForBit) {
  sim::OccupantConfig c = nbdl_seat();
  c.posture_maintenance.settle_time = 0.3;
  c.gravity = 9.80665;  // a key no other test of this process uses
  sim::clear_seated_start_cache();
  sim::OccupantSimulation a(std::make_shared<const sim::OccupantModel>(c));
  EXPECT_FALSE(a.settle_report().cached);
  // Another model of the same config, as another FMU instance builds: taken from the cache.
  sim::OccupantSimulation b(std::make_shared<const sim::OccupantModel>(c));
  EXPECT_TRUE(b.settle_report().cached);
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.settle_report().h_point_move, b.settle_report().h_point_move);
  // Computed afresh, the settling gives the same bits: the cache hands out what it would.
  sim::clear_seated_start_cache();
  sim::OccupantSimulation d(std::make_shared<const sim::OccupantModel>(c));
  EXPECT_FALSE(d.settle_report().cached);
  EXPECT_EQ(a.state(), d.state());
  // Another integrator does not change the implicit seated start: still a hit, the state's key
  // that of its own model.
  sim::OccupantConfig c2 = c;
  c2.integrator.rtol = 1e-5;
  auto m2 = std::make_shared<const sim::OccupantModel>(c2);
  sim::OccupantSimulation e(m2);
  EXPECT_TRUE(e.settle_report().cached);
  EXPECT_EQ(e.state().model_key, m2->key());
  EXPECT_EQ(e.state().y, a.state().y);
  // Another set-up is another seated start.
  sim::OccupantConfig c3 = c;
  c3.environment.belts.pretension = 20.0;
  sim::OccupantSimulation f(std::make_shared<const sim::OccupantModel>(c3));
  EXPECT_FALSE(f.settle_report().cached);
  EXPECT_NE(f.state().y, a.state().y);
}

TEST(SeatedStart, AStoreGivesTheSettledStateBitForBitAndPassesOverABadFile) {
  sim::OccupantConfig c = nbdl_seat();
  c.posture_maintenance.settle_time = 0.2;
  c.gravity = 9.79;  // a key no other test of this process uses, and no shipped start has
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("hbm_store_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  sim::clear_seated_start_cache();
  sim::SeatedStartOptions write;
  write.write = dir;
  sim::OccupantSimulation a(std::make_shared<const sim::OccupantModel>(c), write);
  EXPECT_FALSE(a.settle_report().cached);
  EXPECT_TRUE(a.settle_report().store_note.empty()) << a.settle_report().store_note;
  const std::filesystem::path file = dir / sim::seated_start_file_name(a.seated_start_key());
  ASSERT_TRUE(std::filesystem::is_regular_file(file));
  // Another process (here: the cache emptied) reads it: the same bits, no settling.
  sim::clear_seated_start_cache();
  sim::SeatedStartOptions read;
  read.read.push_back(dir);
  sim::OccupantSimulation b(std::make_shared<const sim::OccupantModel>(c), read);
  EXPECT_TRUE(b.settle_report().cached);
  EXPECT_EQ(b.settle_report().file, file.string());
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(a.settle_report().evaluations, b.settle_report().evaluations);
  EXPECT_EQ(a.settle_report().fastest, b.settle_report().fastest);
  // reuse off settles afresh, whatever is stored: the same bits again.
  sim::SeatedStartOptions fresh = read;
  fresh.reuse = false;
  sim::OccupantSimulation e(std::make_shared<const sim::OccupantModel>(c), fresh);
  EXPECT_FALSE(e.settle_report().cached);
  EXPECT_EQ(a.state(), e.state());
  // A corrupted file (one byte of a value changed, the checksum no longer fits) is passed over,
  // with the reason; the simulation settles instead.
  std::vector<char> bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 200u);
  bytes[100] = static_cast<char>(bytes[100] ^ 0x40);
  {
    std::ofstream out(file, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  sim::clear_seated_start_cache();
  sim::OccupantSimulation d(std::make_shared<const sim::OccupantModel>(c), read);
  EXPECT_FALSE(d.settle_report().cached);
  EXPECT_NE(d.settle_report().store_note.find("checksum"), std::string::npos)
      << d.settle_report().store_note;
  EXPECT_EQ(a.state(), d.state());
  // A start stored under another set-up's name is refused by its key.
  sim::OccupantConfig c2 = c;
  c2.environment.belts.pretension = 25.0;
  const auto m2 = std::make_shared<const sim::OccupantModel>(c2);
  sim::SeatedStartOptions w2;
  w2.write = dir / "other";
  sim::OccupantSimulation f(m2, w2);
  std::filesystem::copy_file(dir / "other" / sim::seated_start_file_name(f.seated_start_key()),
                             file, std::filesystem::copy_options::overwrite_existing);
  sim::clear_seated_start_cache();
  sim::OccupantSimulation g(std::make_shared<const sim::OccupantModel>(c), read);
  EXPECT_FALSE(g.settle_report().cached);
  EXPECT_NE(g.settle_report().store_note.find("key"), std::string::npos)
      << g.settle_report().store_note;
  std::filesystem::remove_all(dir);
}

TEST(SeatedStart, TheModelDataFingerprintLeavesTheStoreOut) {
  // The shipped starts are keyed by the fingerprint of the data they sit in: adding one must not
  // change it.
  const auto& data = body::default_model_data();
  const std::filesystem::path copy =
      std::filesystem::temp_directory_path() / ("hbm_data_copy_" + std::to_string(::getpid()));
  std::filesystem::remove_all(copy);
  std::filesystem::copy(data->root, copy, std::filesystem::copy_options::recursive);
  const std::uint64_t before = body::load_model_data(copy)->fingerprint;
  std::filesystem::create_directories(copy / "seated_starts");
  { std::ofstream(copy / "seated_starts" / "0000000000000000.hbmseat") << "x"; }
  EXPECT_EQ(body::load_model_data(copy)->fingerprint, before);
  // Documentation is left out too; a data file is not.
  { std::ofstream(copy / "README.md", std::ios::app) << " "; }
  EXPECT_EQ(body::load_model_data(copy)->fingerprint, before);
  { std::ofstream(copy / "contact" / "skin.json", std::ios::app) << " "; }
  EXPECT_NE(body::load_model_data(copy)->fingerprint, before);
  std::filesystem::remove_all(copy);
}

TEST(SeatedStart, StiffnessAuditNamesTheStiffestModes) {
  sim::OccupantConfig c = nbdl_seat();
  c.posture_maintenance.settle_time = 0.3;
  sim::OccupantSimulation s(std::make_shared<const sim::OccupantModel>(c));
  const auto full = s.modes(10);
  const auto springs = s.modes(10, true);
  ASSERT_EQ(full.size(), 10u);
  ASSERT_EQ(springs.size(), 10u);
  for (const auto* modes : {&full, &springs})
    for (size_t i = 0; i < modes->size(); ++i) {
      const sim::LinearMode& m = (*modes)[i];
      EXPECT_TRUE(std::isfinite(m.magnitude));
      if (i > 0) {
        EXPECT_LE(m.magnitude, (*modes)[i - 1].magnitude);
      }
      EXPECT_NEAR(m.frequency, m.magnitude / (2.0 * M_PI), 1e-9 * m.magnitude);
      EXPECT_FALSE(m.coordinate.empty());
      EXPECT_GT(m.coordinate_share, 0.0);
      EXPECT_LE(m.coordinate_share, 1.0);
      EXPECT_GT(m.group_share, 0.0);
      EXPECT_LE(m.group_share, 1.0);
    }
  // The body at rest is stable: no mode grows faster than rounding allows.
  for (const auto& m : full) EXPECT_LT(m.re, 1e-6 * m.magnitude) << m.coordinate;
  // Without the loads' velocity dependence the modes are undamped oscillations (real part 0 to
  // the differences' accuracy) and slower than the damped spectrum's fastest.
  for (const auto& m : springs) EXPECT_LT(std::abs(m.re), 1e-3 * m.magnitude) << m.coordinate;
  EXPECT_LT(springs.front().magnitude, full.front().magnitude);
}

TEST(SeatedStart, OneModelPerConfigAndData) {
  sim::OccupantConfig c;
  c.gravity = 9.80665;  // a key no other test of this process uses
  sim::clear_model_cache();
  const auto a = sim::shared_occupant_model(c, nullptr);
  const auto b = sim::shared_occupant_model(c, nullptr);
  EXPECT_EQ(a.get(), b.get());  // the same constant model, shared
  sim::OccupantConfig d = c;
  d.environment.seat.enabled = true;
  const auto e = sim::shared_occupant_model(d, nullptr);
  EXPECT_NE(e.get(), a.get());
  EXPECT_NE(e->key(), a->key());
  // A refused config throws as the constructor does, and caches nothing.
  sim::OccupantConfig bad = c;
  bad.gravity = -1.0;
  EXPECT_THROW(sim::shared_occupant_model(bad, nullptr), std::invalid_argument);
  sim::clear_model_cache();
  EXPECT_NE(sim::shared_occupant_model(c, nullptr).get(), a.get());  // built afresh
}

TEST(SeatedStart, ASettlingByRos2LeavesNoJacobianOfTheLockedBody) {
  // settle_method integrator with the default ros2: its Jacobian was built on the locked body
  // before t = 0; the seated start drops it, so the crash builds its own at t = 0.
  sim::OccupantConfig c = nbdl_seat();
  c.posture_maintenance.settle_time = 0.1;
  c.posture_maintenance.settle_method = sim::SettleMethod::Integrator;
  ASSERT_EQ(c.integrator.method, sim::Method::Ros2);
  sim::OccupantSimulation s(std::make_shared<const sim::OccupantModel>(c));
  EXPECT_EQ(s.time(), 0.0);
  EXPECT_TRUE(s.state().jacobian_base.empty());
  s.advance_to(1e-3);
  ASSERT_FALSE(s.state().jacobian_base.empty());
  EXPECT_EQ(sim::OccupantState::deserialize(s.state().jacobian_base).time, 0.0);
}

// The belts taken in after the settling (BeltConfig::snug): with it no harness segment is slack at
// t = 0 and the body stays at rest (no belt pulls harder than the settling left it); without it
// the settled body has moved away from some segment fitted to the reference posture.
TEST(SeatedStart, TheHarnessIsSnugOnTheSettledBody) {
  double slackest[2] = {0.0, 0.0};  // 1, the most negative segment strain at t = 0: snug, off
  for (const bool snug : {true, false}) {
    sim::OccupantConfig c = nbdl_seat();
    c.posture_maintenance.settle_time = 0.5;
    c.environment.belts.snug = snug;
    const auto om = std::make_shared<const sim::OccupantModel>(c);
    sim::OccupantSimulation sim(om);
    const Model& m = om->model();
    Data d(m);
    Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(sim.state().y.data(), m.nq);
    normalize_configuration(m, q);
    forward_kinematics(m, d, q, Eigen::VectorXd::Zero(m.nv));
    double& worst = slackest[snug ? 0 : 1];
    for (size_t i = 0; i < om->environment().belts().size(); ++i) {
      const auto r = om->environment().belts()[i].apply(d, sim.state().environment.belts[i]);
      for (double e : r.strain) worst = std::min(worst, e);
    }
    if (snug) {
      // At rest: a snug harness adds no pull, so the first millisecond moves the H-point by
      // under 0.1 mm.
      const Vec3 h0 = sim.outputs().pelvis_position;
      sim.advance_to(1e-3);
      EXPECT_LT((sim.outputs().pelvis_position - h0).norm(), 1e-4);
    }
  }
  std::printf("most negative segment strain at t = 0: snug %.5f, not snug %.5f\n", slackest[0],
              slackest[1]);
  EXPECT_GT(slackest[0], -1e-9);
  EXPECT_LT(slackest[1], -1e-3);
}
