// The occupant simulation core (hbm/sim/occupant.hpp): config validation, frames and sign
// conventions of the outputs (quasi-static neck and lumbar loads derived from SAE J211), the
// momentum balance under gravity, sled acceleration and a port force, save/restore and
// serialization (bit-identical continuation, corruption refused), the dependence on the
// communication step, and numerical failure.
#include "hbm/sim/occupant.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "hbm/body/model_data.hpp"
#include "hbm/multibody/algorithms.hpp"

using namespace hbm;
using namespace hbm::sim;

namespace {

constexpr double kG = 9.81;

// One 50M model for the whole file (building it takes a few seconds).
std::shared_ptr<const OccupantModel> model50() {
  static const auto m = std::make_shared<const OccupantModel>(OccupantConfig{});
  return m;
}

// The mass of the subtree of body b (b and all its descendants), kg.
double subtree_mass(const Model& m, int b) {
  double s = m.inertia[static_cast<size_t>(b)].m;
  for (int c : m.children[static_cast<size_t>(b)]) s += subtree_mass(m, c);
  return s;
}

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

// Linear momentum (kg m/s) of the whole body relative to the sled, J211 sled frame.
Vec3 momentum_sled(const OccupantModel& om, const OccupantState& s) {
  const Model& m = om.model();
  Data d(m);
  VectorXd q = Eigen::Map<const VectorXd>(s.y.data(), m.nq);
  normalize_configuration(m, q);
  const VectorXd v = Eigen::Map<const VectorXd>(s.y.data() + m.nq, m.nv);
  forward_kinematics(m, d, q, v);
  return model_to_sled(spatial_momentum(m, d).lin);
}

}  // namespace

TEST(Occupant, FramesConvertOnceAndBack) {
  const Vec3 v(1.0, 2.0, 3.0);
  EXPECT_EQ(model_to_sled(v), Vec3(1.0, -2.0, -3.0));
  EXPECT_EQ(sled_to_model(model_to_sled(v)), v);
  // Gravity along the sled's down axis: a0 = a_sled - g = (0, 0, +9.81) in the model frame at
  // rest; a forward sled pulse (+x J211) is +x in the model too.
  const auto& om = *model50();
  EXPECT_NEAR((om.base_acceleration(Vec3::Zero()) - Vec3(0, 0, kG)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((om.base_acceleration(Vec3(100, 0, 0)) - Vec3(100, 0, kG)).norm(), 0.0, 1e-13);
  EXPECT_NEAR((om.base_acceleration(Vec3(0, 5, 0)) - Vec3(0, -5, kG)).norm(), 0.0, 1e-13);
}

// The lumped in-vivo factors (joint_resistance/in_vivo.json): read with their keys checked, and
// applied on top of the user's scale only when OccupantConfig::in_vivo_laws.
TEST(Occupant, InVivoFactorsReadCheckedAndApplied) {
  const nlohmann::json good = nlohmann::json::parse(R"({"format": "hbm.in_vivo_factors",
      "version": 1, "regions": {"cervical_rotation": {"stiffness": 2, "damping": 10,
      "hysteresis": 0.5}, "lumbar_translation": {"stiffness": 1, "damping": 3}}})");
  const auto f = body::in_vivo_factors_from_json(good, "test.json");
  ASSERT_EQ(f.size(), 2U);
  EXPECT_EQ(f[0].region, "cervical_rotation");
  EXPECT_EQ(f[0].damping, 10.0);
  EXPECT_EQ(f[1].hysteresis, -1.0);
  for (
      const auto& [text, expect] :
      {std::pair{
           R"({"format": "hbm.in_vivo_factors", "version": 1, "regions": {"cervical_rotation": {"stifness": 2, "damping": 1}}})",
           "key 'stifness'"},
       std::pair{
           R"({"format": "hbm.in_vivo_factors", "version": 1, "regions": {"cervical_rotation": {"stiffness": 0, "damping": 1}}})",
           "stiffness = 0"},
       std::pair{
           R"({"format": "hbm.in_vivo_factors", "version": 1, "regions": {"cervical_rotation": {"stiffness": 1, "damping": 1, "hysteresis": 0.99}}})",
           "hysteresis"},
       std::pair{R"({"format": "hbm.in_vivo_factors", "version": 2, "regions": {}})", "'version'"},
       std::pair{R"({"format": "hbm.in_vivo_factors", "version": 1, "regions": {}, "extra": 1})",
                 "'extra'"}}) {
    const std::string m = message_of(
        [&] { (void)body::in_vivo_factors_from_json(nlohmann::json::parse(text), "test.json"); });
    EXPECT_NE(m.find("test.json"), std::string::npos) << m;
    EXPECT_NE(m.find(expect), std::string::npos) << m;
  }

  body::ModelData data;
  data.in_vivo = f;
  OccupantConfig c;
  const auto cr = static_cast<size_t>(ResistanceRegion::CervicalRotation);
  const auto lt = static_cast<size_t>(ResistanceRegion::LumbarTranslation);
  c.resistance_scale.damping[cr] = 2.0;
  c.resistance_scale.hysteresis[lt] = 0.4;
  ResistanceScale s = effective_resistance_scale(c, data);
  EXPECT_EQ(s.stiffness[cr], 2.0);
  EXPECT_EQ(s.damping[cr], 20.0);    // the user's 2 times the in-vivo 10
  EXPECT_EQ(s.hysteresis[cr], 0.5);  // the in-vivo eta
  EXPECT_EQ(s.damping[lt], 3.0);
  EXPECT_EQ(s.hysteresis[lt], 0.4);  // the user's eta wins
  c.in_vivo_laws = false;
  EXPECT_EQ(effective_resistance_scale(c, data), c.resistance_scale);
  c.in_vivo_laws = true;
  data.in_vivo[1].region = "lumbar_twist";
  const std::string m = message_of([&] { (void)effective_resistance_scale(c, data); });
  EXPECT_NE(m.find("'lumbar_twist'"), std::string::npos) << m;
  EXPECT_NE(m.find("cervical_rotation"), std::string::npos) << m;
  // The shipped data's regions are all known.
  EXPECT_NO_THROW((void)effective_resistance_scale(OccupantConfig{}, *body::default_model_data()));
}

TEST(Occupant, InvalidConfigRefusedNamingTheField) {
  auto refused = [](const OccupantConfig& c) { return message_of([&] { validate(c); }); };
  OccupantConfig c;
  EXPECT_NO_THROW(validate(c));
  c.gravity = -1.0;
  EXPECT_NE(refused(c).find("OccupantConfig.gravity = -1"), std::string::npos) << refused(c);
  c = {};
  c.gravity = std::nan("");
  EXPECT_NE(refused(c).find("OccupantConfig.gravity"), std::string::npos);
  c = {};
  c.integrator.rtol = 0.0;
  EXPECT_NE(refused(c).find("OccupantConfig.integrator.rtol = 0"), std::string::npos);
  c = {};
  c.integrator.atol = -1e-9;
  EXPECT_NE(refused(c).find("OccupantConfig.integrator.atol"), std::string::npos);
  c = {};
  c.integrator.max_step = 2.0;
  EXPECT_NE(refused(c).find("OccupantConfig.integrator.max_step = 2"), std::string::npos);
  c = {};
  c.h_point = Vec3(0.0, std::numeric_limits<double>::infinity(), 0.0);
  EXPECT_NE(refused(c).find("OccupantConfig.h_point"), std::string::npos);
  c = {};
  c.body_size.stature = 3.0;
  EXPECT_NE(refused(c).find("OccupantConfig.body_size"), std::string::npos);
  EXPECT_NE(refused(c).find("stature"), std::string::npos) << refused(c);
  c = {};
  c.posture = {{"C0C1", Vec3(0.0, 4.0, 0.0)}};
  EXPECT_NE(refused(c).find("OccupantConfig.posture[0].rotation"), std::string::npos);
  c.posture = {{"C0C1", Vec3(0.0, 0.1, 0.0)}, {"C0C1", Vec3::Zero()}};
  EXPECT_NE(refused(c).find("OccupantConfig.posture[1].joint = 'C0C1'"), std::string::npos);
  c = {};
  c.resistance_scale.damping[static_cast<size_t>(ResistanceRegion::CervicalRotation)] = 0.0;
  EXPECT_NE(refused(c).find("OccupantConfig.resistance_scale.damping (cervical rotation) = 0"),
            std::string::npos)
      << refused(c);
  c = {};
  c.resistance_scale.hysteresis[static_cast<size_t>(ResistanceRegion::LumbarTranslation)] = 0.96;
  EXPECT_NE(refused(c).find("OccupantConfig.resistance_scale.hysteresis (lumbar translation)"),
            std::string::npos)
      << refused(c);
  c.resistance_scale.hysteresis[static_cast<size_t>(ResistanceRegion::LumbarTranslation)] = 0.95;
  EXPECT_NO_THROW(validate(c));
  // Refused by the model constructor too, before anything is built.
  c.gravity = -2.0;
  EXPECT_THROW(OccupantModel{c}, std::invalid_argument);
}

TEST(Occupant, PortsAndInitialOutputs) {
  const auto& om = *model50();
  EXPECT_EQ(port_index("knee_right"), 7);
  EXPECT_EQ(port_index("chest_left"), 8);
  EXPECT_EQ(port_index("chest_right"), 9);
  EXPECT_EQ(kPortCount, 10);
  EXPECT_EQ(port_name(0), "sternum");
  EXPECT_NE(message_of([] { port_index("elbow"); }).find("unknown port 'elbow'"),
            std::string::npos);
  const Model& m = om.model();
  EXPECT_EQ(m.body_name[static_cast<size_t>(om.ports()[5].body)], "head");
  EXPECT_EQ(m.body_name[static_cast<size_t>(om.ports()[0].body)], "thorax_sternum_mid");
  EXPECT_EQ(m.body_name[static_cast<size_t>(om.ports()[7].body)], "right_shank");
  EXPECT_TRUE(m.body_name[static_cast<size_t>(om.ports()[8].body)].starts_with("thorax_"));
  EXPECT_EQ(om.ports()[9].landmark, "belt_chest_right");

  OccupantSimulation sim(model50());
  const auto o = sim.outputs();
  // At t = 0 the pelvis point is the H-point: at the config's h_point (origin here).
  EXPECT_NEAR(o.pelvis_position.norm(), 0.0, 1e-12);
  // The head is above (z J211 negative) and the knees forward of the H-point; the left
  // shoulder port is on the left (y J211 negative).
  EXPECT_LT(o.head_cg_position.z(), -0.5);
  EXPECT_GT(o.ports[6].position.x(), 0.4);
  EXPECT_LT(o.ports[1].position.y(), -0.05);
  EXPECT_GT(o.ports[2].position.y(), 0.05);
  EXPECT_EQ(o.head_angle_y, 0.0);
  EXPECT_EQ(o.ports[0].velocity, Vec3::Zero());
}

// Held still under gravity (qdd = 0): each load cell carries the weight of everything above it.
// By J211 (loads on the upper body from the lower, z down) the neck pushes the head UP: Fz =
// -m g, compression; the head CG ahead of the condyles gives a flexion moment My = +m g dx.
TEST(Occupant, QuasiStaticLoadsAreTheWeightAboveInCompression) {
  const auto& om = *model50();
  const Model& m = om.model();
  OccupantSimulation sim(model50());
  const NeckLumbarLoads l = sim.held_loads();
  const double m_head = subtree_mass(m, om.head());
  const double m_c7 = subtree_mass(m, om.c7());
  const double m_l5 = subtree_mass(m, om.l5());
  std::printf("head %.3f kg, above C7T1 %.3f kg, above L5S1 %.3f kg\n", m_head, m_c7, m_l5);
  EXPECT_GT(m_head, 3.0);
  EXPECT_GT(m_c7, m_head);
  EXPECT_GT(m_l5, m_c7);
  EXPECT_NEAR((l.upper_neck.force - Vec3(0, 0, -m_head * kG)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((l.lower_neck.force - Vec3(0, 0, -m_c7 * kG)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((l.lumbar.force - Vec3(0, 0, -m_l5 * kG)).norm(), 0.0, 1e-8);
  // The moment about the condyles (the head body's origin) of the head's weight at its centre of
  // mass (the mass distribution's, not the head_cg landmark): the neck balances it.
  Data d(m);
  forward_kinematics(m, d, m.neutral_configuration());
  const auto h = static_cast<size_t>(om.head());
  const Vec3 r = d.R_base[h] * m.inertia[h].com();  // model frame, joint centre -> CG
  const Vec3 moment = model_to_sled(r.cross(Vec3(0, 0, m_head * kG)));
  std::printf("head CG %.1f mm ahead of C0C1; My = %.4f N m\n", r.x() * 1e3,
              l.upper_neck.moment.y());
  EXPECT_GT(r.x(), 0.0);
  EXPECT_NEAR((l.upper_neck.moment - moment).norm(), 0.0, 1e-9);
  EXPECT_NEAR(l.upper_neck.moment.y(), m_head * kG * r.x(), 1e-9);  // flexion: positive
  EXPECT_GT(l.upper_neck.moment.y(), 0.0);
}

// Whatever the internal loads (joint resistance, restraints: action and reaction), the body's
// momentum relative to the sled changes at (F_port + m g_down - m a_sled): one port force,
// gravity, and a lateral sled pulse with a slope. Integrated over 20 ms.
TEST(Occupant, MomentumBalanceAndAPortForcePushesTheBodyItsWay) {
  const auto& om = *model50();
  const double M = om.model().total_mass();
  OccupantSimulation sim(model50());
  const Vec3 F(400.0, 0.0, 0.0);  // N, forward, at the sternum
  const Vec3 a(0.0, 20.0, 0.0), da(0.0, 1000.0, 0.0);
  sim.set_port_force("sternum", F);
  sim.set_sled_acceleration(a, da);
  const double T = 0.02;
  for (int k = 1; k <= 20; ++k) sim.advance_to(k * 1e-3);
  ASSERT_EQ(sim.time(), T);
  // integral of a(t) = a T + da T^2 / 2
  const Vec3 expected = (F + M * Vec3(0, 0, kG)) * T - M * (a * T + da * T * T / 2.0);
  const Vec3 p = momentum_sled(om, sim.state());
  std::printf(
      "momentum %s expected %s\n",
      (std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z())).c_str(),
      (std::to_string(expected.x()) + " " + std::to_string(expected.y()) + " " +
       std::to_string(expected.z()))
          .c_str());
  EXPECT_NEAR((p - expected).norm(), 0.0, 1e-4 * expected.norm());
  // The sternum moves forward, the body falls (+z J211) and is left behind by the sled pulse to
  // the right (-y).
  const auto o = sim.outputs();
  EXPECT_GT(o.ports[0].velocity.x(), 0.0);
  EXPECT_GT(o.pelvis_position.z(), 0.0);
  EXPECT_LT(o.pelvis_position.y(), 0.0);
}

TEST(Occupant, SaveRestoreAndSerializedStatesContinueBitIdentically) {
  OccupantSimulation a(model50());
  a.set_sled_acceleration(Vec3(-50.0, 0.0, 0.0), Vec3(-2000.0, 0.0, 0.0));
  a.set_port_force("head", Vec3(0.0, 30.0, 0.0), Vec3(0.0, 0.0, 500.0));
  for (int k = 1; k <= 5; ++k) a.advance_to(k * 1e-3);
  const OccupantState saved = a.save();
  const auto bytes = saved.serialize();
  const OccupantState back = OccupantState::deserialize(bytes);
  EXPECT_TRUE(back == saved);
  a.set_port_force("knee_left", Vec3(-100.0, 0.0, 0.0));
  for (int k = 6; k <= 15; ++k) a.advance_to(k * 1e-3);

  // In a new simulation from the bytes, and in the same one after restore().
  OccupantSimulation b(model50());
  b.restore(back);
  b.set_port_force("knee_left", Vec3(-100.0, 0.0, 0.0));
  for (int k = 6; k <= 15; ++k) b.advance_to(k * 1e-3);
  EXPECT_TRUE(b.state() == a.state());
  const OccupantState end = a.save();
  a.restore(saved);
  a.set_port_force("knee_left", Vec3(-100.0, 0.0, 0.0));
  for (int k = 6; k <= 15; ++k) a.advance_to(k * 1e-3);
  EXPECT_TRUE(a.state() == end);
  EXPECT_NE(end.y, saved.y);  // something happened
  EXPECT_NE(end.resistance, saved.resistance);
}

TEST(Occupant, CorruptedOrForeignStatesAreRefused) {
  OccupantSimulation sim(model50());
  sim.advance_to(1e-3);
  const auto good = sim.save().serialize();
  auto refused = [](std::vector<std::uint8_t> b) {
    return message_of([&] { (void)OccupantState::deserialize(b); });
  };
  auto b = good;
  b[b.size() / 2] ^= 0x10;  // one bit in the payload
  EXPECT_NE(refused(b).find("checksum mismatch"), std::string::npos) << refused(b);
  b = good;
  b[0] = 'X';
  EXPECT_NE(refused(b).find("magic"), std::string::npos);
  b = good;
  b[8] = 1;  // version 1: the format before the environment's histories
  EXPECT_NE(refused(b).find("unsupported format version 1"), std::string::npos);
  b = good;
  b.resize(b.size() - 1);
  EXPECT_NE(refused(b).find("size mismatch"), std::string::npos);
  EXPECT_NE(refused({1, 2, 3}).find("too short"), std::string::npos);
  b = good;
  b.back() ^= 1;  // the checksum itself
  EXPECT_NE(refused(b).find("checksum mismatch"), std::string::npos);

  OccupantState s = sim.save();
  s.model_key ^= 1;
  EXPECT_NE(message_of([&] { sim.restore(s); }).find("another model"), std::string::npos);
  s = sim.save();
  s.y.pop_back();
  EXPECT_NE(message_of([&] { sim.restore(s); }).find("y has"), std::string::npos);
  EXPECT_EQ(sim.time(), 1e-3);  // unchanged by the refused restores
}

TEST(Occupant, InputsAreRefusedWhenNotFinite) {
  OccupantSimulation sim(model50());
  const double nan = std::nan("");
  EXPECT_NE(message_of([&] { sim.set_sled_acceleration(Vec3(nan, 0, 0)); }).find("sled.acc"),
            std::string::npos);
  EXPECT_NE(message_of([&] {
              sim.set_port_force(3, Vec3::Zero(), Vec3(0, 0, nan));
            }).find("port.pelvis_left.force"),
            std::string::npos);
  EXPECT_THROW(sim.advance_to(-1.0), std::invalid_argument);
}

// The integrator restarts at every communication point (integrator.hpp), so the steps depend on
// the communication step h; the results at 50 ms for h = 1e-4, 1e-3 and a mix must agree within
// the integration tolerance: the global error, bounded here by 10 (rtol x + atol) with x = 1 m
// (the positions are below 1 m), i.e. 1.01e-5 m, and 10 (rtol + atol) rad for the angle. Inputs
// that every h represents exactly: a 10 g forward sled pulse (a step at t = 0) and a constant
// lateral force at the head.
TEST(Occupant, CommunicationStepsAgreeWithinTheTolerance) {
  const auto& opt = model50()->config().integrator;
  auto run = [](const std::vector<double>& steps) {
    OccupantSimulation sim(model50());
    sim.set_sled_acceleration(Vec3(-98.1, 0, 0));
    sim.set_port_force("head", Vec3(0, 20.0, 0));
    const auto t0 = std::chrono::steady_clock::now();
    double t = 0.0;
    size_t i = 0;
    while (t < 0.05) {
      t = std::min(0.05, t + steps[i++ % steps.size()]);
      sim.advance_to(t);
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("communication steps %zu, internal steps %ld, rhs %ld, wall %.3f s\n", i,
                sim.stats().steps, sim.stats().rhs_evals, wall);
    return sim.outputs();
  };
  const auto a = run({1e-4});
  const auto b = run({1e-3});
  const auto c = run({1e-4, 7e-4, 2.3e-3, 3e-4});
  const double tol_x = 10.0 * (opt.rtol * 1.0 + opt.atol);
  const double tol_a = 10.0 * (opt.rtol + opt.atol);
  for (const auto* o : {&b, &c}) {
    const double dh = (o->head_cg_position - a.head_cg_position).norm();
    const double dp = (o->pelvis_position - a.pelvis_position).norm();
    const double da = std::abs(o->head_angle_y - a.head_angle_y);
    std::printf("differences: head CG %.3e m, pelvis %.3e m, head angle %.3e rad\n", dh, dp, da);
    EXPECT_LT(dh, tol_x);
    EXPECT_LT(dp, tol_x);
    EXPECT_LT(da, tol_a);
  }
  std::printf("pelvis displacement %.4f m, head angle %.4f rad\n", a.pelvis_position.norm(),
              a.head_angle_y);
  EXPECT_GT(a.pelvis_position.norm(), 0.01);  // the body moved
}

// (Its wall time is measured by the benchmark, not here.)
TEST(Occupant, AdvanceReachesExactlyTheRequestedTime) {
  OccupantSimulation sim(model50());
  sim.set_sled_acceleration(Vec3(-98.1, 0, 0));
  sim.advance_to(1e-3);
  sim.advance_to(2e-3);
  EXPECT_EQ(sim.time(), 2e-3);
  EXPECT_GT(sim.stats().rhs_evals, 0);
}

// A numerical failure: an absurd port force blows the state up; the error names the stage and
// the state stays at the last good point.
TEST(Occupant, NumericalFailureNamesTheStageAndKeepsTheState) {
  OccupantSimulation sim(model50());
  sim.advance_to(1e-3);
  const OccupantState before = sim.save();
  sim.set_port_force("head", Vec3(1e300, 0, 0), Vec3(1e308, 0, 0));
  const std::string msg = message_of([&] { sim.advance_to(2e-3); });
  std::printf("%s\n", msg.c_str());
  EXPECT_NE(msg.find("stage"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the state stays at t = 0.001"), std::string::npos) << msg;
  sim.set_port_force("head", Vec3::Zero());
  OccupantState now = sim.save();
  now.port_force = before.port_force;
  EXPECT_TRUE(now == before);
}

// A posture offset: the head flexed 0.1 rad at C0C1 reads head.angle.y = +0.1 (flexion positive);
// an unknown joint is refused naming the field.
TEST(Occupant, PostureOffsetsSetTheInitialPosture) {
  OccupantConfig c;
  c.posture = {{"C0C1", Vec3(0.0, 0.1, 0.0)}};
  OccupantSimulation sim(std::make_shared<const OccupantModel>(c));
  const auto o = sim.outputs();
  EXPECT_NEAR(o.head_angle_y, 0.1, 1e-12);
  EXPECT_NEAR(o.t1_angle_y, 0.0, 1e-15);
  c.posture = {{"no_such_joint", Vec3::Zero()}};
  EXPECT_NE(message_of([&] {
              OccupantModel m(c);
            }).find("OccupantConfig.posture[0].joint = 'no_such_joint'"),
            std::string::npos);
}

TEST(Occupant, PostureTextParsesAndRoundTrips) {
  const auto p = parse_posture(" C0C1=0, 0.1 ,0;knee_l=0,0.3,-1e-3 ");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].joint, "C0C1");
  EXPECT_EQ(p[0].rotation, Vec3(0, 0.1, 0));
  EXPECT_EQ(p[1].joint, "knee_l");
  EXPECT_EQ(p[1].rotation, Vec3(0, 0.3, -1e-3));
  const auto q = parse_posture(posture_text(p));
  ASSERT_EQ(q.size(), 2u);
  EXPECT_EQ(q[1].rotation, p[1].rotation);
  EXPECT_EQ(q[0].joint, p[0].joint);
  EXPECT_TRUE(parse_posture("").empty());
  EXPECT_EQ(posture_text({}), "");
  auto refused = [](const char* text, const char* what) {
    try {
      (void)parse_posture(text);
      ADD_FAILURE() << text << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused("C0C1", "OccupantConfig.posture[0] = 'C0C1': needs the form joint=rx,ry,rz");
  refused("C0C1=0,0.1,0; knee_l=0,0.3", "OccupantConfig.posture[1] = 'knee_l=0,0.3'");
  refused("knee_l=0,0.3,0,1", "three finite numbers");
  refused("knee_l=0,x,0", "three finite numbers");
  refused("knee_l=0,nan,0", "three finite numbers");
  refused("knee_l=0,,0", "three finite numbers");
  // Empty entries are refused (issue 24: ";;;" was accepted silently); blanks alone are none.
  EXPECT_TRUE(parse_posture("  ").empty());
  refused(";;;", "OccupantConfig.posture[0] = '': an empty entry");
  refused("C0C1=0,0.1,0;;", "OccupantConfig.posture[1] = '': an empty entry");
  // An unknown joint is the model's to refuse, naming the entry.
  OccupantConfig c;
  c.posture = parse_posture("no_such_joint=0,0.1,0");
  try {
    OccupantModel m(c);
    ADD_FAILURE() << "unknown joint accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("OccupantConfig.posture[0].joint = 'no_such_joint'"),
              std::string::npos)
        << e.what();
  }
}

// The diagnostics' scene: a body in free flight (no seat), pushed at the sternum by kPush and
// pulsed by kSled, integrated closely (ERK at rtol), 5 ms on.
const Vec3 kPush(400.0, 0.0, -150.0);  // N, J211 sled frame
const Vec3 kSled(-60.0, 20.0, 0.0);    // m/s^2, J211 sled frame
void push_and_pulse(OccupantSimulation& sim) {
  sim.set_port_force("sternum", kPush);
  sim.set_sled_acceleration(kSled, Vec3::Zero());
  for (int k = 1; k <= 5; ++k) sim.advance_to(k * 1e-3);
}
OccupantConfig close_erk(double rtol) {
  OccupantConfig cfg;
  cfg.integrator.method = Method::ArkodeErk;
  cfg.integrator.rtol = rtol;
  cfg.integrator.atol = 1e-2 * rtol;
  return cfg;
}

// The energy flows (OccupantSimulation::energy): the load groups' powers add up to the rate of
// the kinetic energy relative to the sled (integrated over 5 ms of a pushed, pulsed body, the
// work matches the change of kinetic energy), the joint resistance's regions add up to its
// power, and each power is the group's alone (a zero port force has zero power).
TEST(Occupant, EnergyPowersSumToTheRateOfTheKineticEnergy) {
  const auto om = std::make_shared<const OccupantModel>(close_erk(1e-8));
  OccupantSimulation sim(om);
  push_and_pulse(sim);
  const double h = 1e-4;  // s, the quadrature's step
  OccupantEnergy e = sim.energy();
  const double T0 = e.kinetic;
  auto total = [](const OccupantEnergy& x) {
    double s = 0.0;
    for (double p : x.power) s += p;
    return s;
  };
  double W = 0.0, P_prev = total(e), P_abs = 0.0;
  for (int k = 1; k <= 50; ++k) {
    sim.advance_to(0.005 + k * h);
    e = sim.energy();
    const double P = total(e);
    W += 0.5 * (P + P_prev) * h;
    P_prev = P;
    for (double p : e.power) P_abs = std::max(P_abs, std::abs(p));
    double regions = 0.0;
    for (double p : e.resistance_power) regions += p;
    ASSERT_NEAR(regions, e.power[static_cast<size_t>(LoadGroup::JointResistance)],
                1e-9 * (1.0 + std::abs(regions)));
    double parts = 0.0;
    for (double x : e.kinetic_region) parts += x;
    ASSERT_NEAR(parts, e.kinetic, 1e-9 * e.kinetic);
  }
  const double dT = e.kinetic - T0;
  std::printf("kinetic energy %.6f -> %.6f J, work %.6f J, largest |P| %.1f W\n", T0, e.kinetic, W,
              P_abs);
  ASSERT_GT(dT, 1.0);  // a real change (J) to compare
  EXPECT_NEAR(W, dT, 1e-3 * dT);
  EXPECT_GT(e.power[static_cast<size_t>(LoadGroup::Ports)], 0.0);  // the push drives the body
  EXPECT_LT(e.power[static_cast<size_t>(LoadGroup::JointResistance)], 0.0);
  // outputs() carries the same figures; outputs(false) skips them.
  const OccupantOutputs with = sim.outputs();
  ASSERT_TRUE(with.has_energy);
  EXPECT_EQ(with.energy.kinetic, e.kinetic);
  EXPECT_EQ(with.energy.power, e.power);
  EXPECT_FALSE(sim.outputs(false).has_energy);
  sim.set_port_force("sternum", Vec3::Zero());
  EXPECT_EQ(sim.energy().power[static_cast<size_t>(LoadGroup::Ports)], 0.0);
}

// The momentum balance by region (the impulse diagnostics): the regions' momentum rates are the
// derivative of their momentum; over the whole body the joints' forces cancel (the pelvis's joint
// to the sled is free), so the load groups' forces on the regions sum to the whole body's rate;
// gravity's is -m_r a0 of each region, the ports' the force applied; the joint-space groups have
// none.
TEST(Occupant, RegionForcesBalanceTheRegionsMomentum) {
  const OccupantConfig cfg = close_erk(1e-9);
  const auto om = std::make_shared<const OccupantModel>(cfg);
  ASSERT_EQ(om->model().joint_type[0], JointType::Free);
  OccupantSimulation sim(om);
  push_and_pulse(sim);
  const Vec3& push = kPush;
  const Vec3& sled = kSled;
  const double h = 2e-5;  // s
  const OccupantOutputs o0 = sim.outputs();
  sim.advance_to(0.005 + h);
  const OccupantOutputs o1 = sim.outputs();
  sim.advance_to(0.005 + 2 * h);
  const OccupantOutputs o2 = sim.outputs();
  const Model& m = om->model();
  double total_mass = 0.0;
  for (const Inertia& in : m.inertia) total_mass += in.m;
  const double head_mass = m.inertia[static_cast<size_t>(m.body_index("head"))].m;
  // |g - a_sled| (m/s^2): the base acceleration's magnitude.
  const double a0 = std::hypot(sled.x(), sled.y(), cfg.gravity - sled.z());
  const OccupantEnergy& e = o1.energy;
  ASSERT_TRUE(o1.has_energy);
  Vec3 rate = Vec3::Zero(), forces = Vec3::Zero(), gravity = Vec3::Zero(), ports = Vec3::Zero();
  double scale = 0.0;
  for (int r = 0; r < kBodyRegionCount; ++r) {
    const auto k = static_cast<size_t>(r);
    // The rate is the momentum's derivative (central difference over 2 h).
    const Vec3 dP = (o2.momentum[k] - o0.momentum[k]) / (2.0 * h);
    EXPECT_LT((dP - o1.momentum_rate[k]).norm(), 1e-4 * (1.0 + o1.momentum_rate[k].norm()))
        << body_region_name(static_cast<BodyRegion>(r)) << ": " << dP.transpose() << " against "
        << o1.momentum_rate[k].transpose();
    rate += o1.momentum_rate[k];
    for (int g = 0; g < kLoadGroupCount; ++g) forces += e.force[static_cast<size_t>(g)][k];
    gravity += e.force[static_cast<size_t>(LoadGroup::Gravity)][k];
    ports += e.force[static_cast<size_t>(LoadGroup::Ports)][k];
    for (LoadGroup g : {LoadGroup::JointResistance, LoadGroup::Posture})
      EXPECT_EQ(e.force[static_cast<size_t>(g)][k], Vec3::Zero());
    scale = std::max(scale, o1.momentum_rate[k].norm());
  }
  ASSERT_GT(scale, 10.0);  // N: a real acceleration to balance
  EXPECT_LT((rate - forces).norm(), 1e-6 * scale)
      << rate.transpose() << " / " << forces.transpose();
  // Gravity and the sled's inertial load: -M a0 on the whole body, -m_head a0 on the head.
  EXPECT_NEAR(gravity.norm(), total_mass * a0, 1e-9 * total_mass * a0);
  EXPECT_NEAR(e.force[static_cast<size_t>(LoadGroup::Gravity)][0].norm(), head_mass * a0,
              1e-9 * head_mass * a0);
  EXPECT_LT((ports - push).norm(), 1e-9 * push.norm()) << ports.transpose();
}
