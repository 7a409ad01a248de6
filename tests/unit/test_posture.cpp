// Posture maintenance (hbm/forces/posture.hpp): the Hill factor and the actuators' torque against
// the joint's velocity, concentric and eccentric.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hbm/forces/posture.hpp"
#include "hbm/multibody/algorithms.hpp"
#include "hbm/sim/occupant.hpp"

using namespace hbm;
using forces::HillCurve;

TEST(HillFactor, IsometricConcentricAndEccentricBranches) {
  const HillCurve c;  // k 0.25, f_e 2.3, w_max 10 rad/s
  EXPECT_DOUBLE_EQ(forces::hill_factor(0.0, c), 1.0);
  // Concentric: Hill's hyperbola, (1 - w) / (1 + 4 w): 0.5 -> 1/6, 0 at and beyond w = 1.
  EXPECT_NEAR(forces::hill_factor(0.5, c), 0.5 / 3.0, 1e-15);
  EXPECT_EQ(forces::hill_factor(1.0, c), 0.0);
  EXPECT_EQ(forces::hill_factor(3.0, c), 0.0);
  // Eccentric: rising monotonically, below 2.3 and approaching it.
  double prev = 1.0;
  for (double w = -0.05; w > -100.0; w *= 2.0) {
    const double f = forces::hill_factor(w, c);
    EXPECT_GT(f, prev) << w;
    EXPECT_LT(f, 2.3) << w;
    prev = f;
  }
  EXPECT_GT(prev, 2.29);
  // The slope is continuous at w = 0: -(1 + 1/k) = -5 on both sides.
  const double h = 1e-7;
  EXPECT_NEAR((forces::hill_factor(h, c) - 1.0) / h, -5.0, 1e-4);
  EXPECT_NEAR((1.0 - forces::hill_factor(-h, c)) / h, -5.0, 1e-4);
}

namespace {

// One spherical joint on a fixed base.
Model one_joint() {
  ModelBuilder b;
  BodySpec s;
  s.name = "head";
  s.joint = JointType::Spherical;
  s.joint_name = "neck";
  s.inertia = Inertia::from_com(4.5, Vec3(0, 0, 0.1), Mat3::Identity() * 0.02);
  b.add_body(s);
  return b.build();
}

}  // namespace

TEST(PostureActuators, DrivenAgainstItsTorqueTheActuatorRisesTowards23TimesIsometric) {
  // The joint held at 5 N m about y (extension, holding a head forward of its joint) is driven
  // the other way (flexion) at increasing speed: eccentric, the torque rises towards 2.3 x 5 N m;
  // driven with it (concentric), the torque falls to zero at w_max.
  const Model m = one_joint();
  const forces::PostureActuators act(m, {"neck"}, HillCurve{}, 300.0, 3.0);
  const Eigen::VectorXd q = m.neutral_configuration();
  forces::PostureState s = act.locked_state(q);
  s.phase = forces::PosturePhase::Active;
  s.torque = {Eigen::Vector3d(0.0, 5.0, 0.0)};
  const Data d(m);  // not read: s.gravity is empty (held torques constant)
  double prev = 0.0;
  for (double w : {0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0, 1000.0}) {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv), tau = Eigen::VectorXd::Zero(m.nv);
    v[1] = -w;  // rad/s, against the torque
    act.add_generalized_forces(m, d, q, v, s, tau);
    EXPECT_NEAR(tau[0], 0.0, 1e-15);
    EXPECT_NEAR(tau[2], 0.0, 1e-15);
    if (w == 0.0) {
      EXPECT_DOUBLE_EQ(tau[1], 5.0);
    } else {
      EXPECT_GT(tau[1], prev) << w;
    }
    EXPECT_LT(tau[1], 2.3 * 5.0);
    prev = tau[1];
  }
  EXPECT_GT(prev, 0.99 * 2.3 * 5.0);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv), tau = Eigen::VectorXd::Zero(m.nv);
  v[1] = 5.0;  // with the torque at half of w_max
  act.add_generalized_forces(m, d, q, v, s, tau);
  EXPECT_NEAR(tau[1], 5.0 * (0.5 / 3.0), 1e-12);
}

TEST(PostureActuators, LocksHoldTheInitialRotationAndRefuseBadJoints) {
  const Model m = one_joint();
  const forces::PostureActuators act(m, {"neck"}, HillCurve{}, 300.0, 3.0);
  Eigen::VectorXd q = m.neutral_configuration();
  const forces::PostureState s = act.locked_state(q);
  // Turned 0.01 rad about y: the lock pulls back with 300 N m/rad.
  const Quat r(Eigen::AngleAxisd(0.01, Vec3::UnitY()));
  q.segment<4>(0) << r.w(), r.x(), r.y(), r.z();
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.nv);
  act.add_generalized_forces(m, Data(m), q, Eigen::VectorXd::Zero(m.nv), s, tau);
  EXPECT_NEAR(tau[1], -3.0, 1e-9);
  EXPECT_THROW(forces::PostureActuators(m, {"knee"}, HillCurve{}, 300.0, 3.0),
               std::invalid_argument);
  HillCurve bad;
  bad.eccentric_max = 0.9;
  EXPECT_THROW(forces::PostureActuators(m, {"neck"}, bad, 300.0, 3.0), std::invalid_argument);
}

// Held torques that follow gravity (forces/posture.hpp): a head (4.5 kg, centre 0.1 m above its
// joint) held upright carries no gravity torque; pitched forward by 0.3 rad the torque that holds
// it is m g 0.1 sin(0.3) about the joint's y (extension: negative about y left, whose positive
// rotation is flexion), and the actuator's held torque has changed by exactly that from the
// settled one; without follow_gravity it stays the settled one.
TEST(PostureActuators, HeldTorqueFollowsGravityOnTheCurrentPosture) {
  const Model m = one_joint();
  const forces::PostureActuators act(m, {"neck"}, HillCurve{}, 300.0, 3.0);
  const double g = 9.81;
  Eigen::VectorXd q = m.neutral_configuration();
  forces::PostureState follow = act.locked_state(q), fixed = act.locked_state(q);
  act.activate(m, q, g, follow, true);
  act.activate(m, q, g, fixed, false);
  ASSERT_EQ(follow.gravity.size(), 1U);
  EXPECT_NEAR(follow.gravity[0].norm(), 0.0, 1e-12);  // upright: no gravity torque
  EXPECT_TRUE(fixed.gravity.empty());
  follow.stiffness = fixed.stiffness = {0.0};  // the held torque alone
  const Quat r(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  q.segment<4>(0) << r.w(), r.x(), r.y(), r.z();
  Data d(m);
  forward_kinematics(m, d, q);
  const auto G = act.gravity_torques(m, d, g);
  EXPECT_NEAR(G[0].y(), -4.5 * g * 0.1 * std::sin(0.3), 1e-9);
  EXPECT_NEAR(G[0].x(), 0.0, 1e-12);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  Eigen::VectorXd t1 = Eigen::VectorXd::Zero(m.nv), t2 = Eigen::VectorXd::Zero(m.nv);
  act.add_generalized_forces(m, d, q, v, follow, t1);
  act.add_generalized_forces(m, d, q, v, fixed, t2);
  EXPECT_NEAR(t1[1] - t2[1], G[0].y(), 1e-9);
  EXPECT_LT(t1[1], t2[1] - 1.0);  // N m: it holds the pitched head back
}

// The postural stiffness of the 50M's trunk (forces/posture.hpp, alpha): the driving-point
// stiffness at T8 with the pelvis held, from the series stiffness of the actuated joints between
// T8 and S1 over the square of T8's height above the L5S1 joint, against Gardner-Morse & Stokes
// (2001, J Biomech 34:457): 14.5 N/mm (20 % of maximum extension effort as preload, standing,
// pelvis held; 19.8 N/mm at 40 %). A relaxed sitter's should be lower, but of that order, not a
// hundredth of it.
TEST(PostureActuators, TrunkStiffnessIsBelowTheActiveTrunk) {
  sim::OccupantConfig c;
  c.posture_maintenance.enabled = true;
  const sim::OccupantModel om(c);
  const Model& m = om.model();
  const Eigen::VectorXd q = om.initial_configuration();
  const auto K = om.posture().postural_stiffness(m, q, c.gravity);
  const auto& joints = om.posture().joints();
  ASSERT_EQ(K.size(), joints.size());
  double compliance = 0.0;  // rad/(N m)
  int n = 0;
  for (const char* j :
       {"T8T9", "T9T10", "T10T11", "T11T12", "T12L1", "L1L2", "L2L3", "L3L4", "L4L5", "L5S1"}) {
    const auto it = std::find(joints.begin(), joints.end(), j);
    ASSERT_NE(it, joints.end()) << j;
    const double k = K[static_cast<size_t>(it - joints.begin())];
    ASSERT_GT(k, 0.0) << j;
    compliance += 1.0 / k;
    ++n;
  }
  Data d(m);
  forward_kinematics(m, d, q);
  const Landmark& t8 = m.landmarks[static_cast<size_t>(m.landmark_index("T8"))];
  const Vec3 p_t8 = point_position(d, t8.body, t8.point);
  const Vec3 p_s1 = d.p_base[static_cast<size_t>(m.body_index("L5"))];  // the L5S1 joint centre
  const double h = p_t8.z() - p_s1.z();                                 // m
  ASSERT_GT(h, 0.2);
  const double k_point = 1.0 / compliance / (h * h);  // N/m
  std::printf(
      "trunk: %d joints T8..S1, series stiffness %.0f N m/rad, T8 %.3f m above L5S1: "
      "driving-point stiffness %.2f N/mm\n",
      n, 1.0 / compliance, h, k_point * 1e-3);
  EXPECT_LT(k_point, 14.5e3);
  EXPECT_GT(k_point, 0.1 * 14.5e3);
  // Every hip carries the trunk above it (the complement of its leg): it has a stiffness.
  for (const char* j : {"hip_l", "hip_r"}) {
    const auto it = std::find(joints.begin(), joints.end(), j);
    ASSERT_NE(it, joints.end()) << j;
    EXPECT_GT(K[static_cast<size_t>(it - joints.begin())], 100.0) << j;
  }
}
