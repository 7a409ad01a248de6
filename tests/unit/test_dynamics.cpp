// Identities across the algorithms (ABA, RNEA, CRBA), kinematics against finite differences,
// hand-computed loads, and input checking.
#include <gtest/gtest.h>

#include <random>

#include <Eigen/Eigenvalues>

#include "../common/trees.hpp"
#include "hbm/multibody/algorithms.hpp"

using namespace hbm;

namespace {

struct State {
  VectorXd q, v, qdd, tau;
};

// Random q (unit quaternions, angles in [-pi, pi], translations in [-0.1, 0.1] m), v and qdd in
// [-2, 2], tau in [-10, 10].
State random_state(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s;
  s.q = m.neutral_configuration();
  for (int i = 0; i < m.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const int iq = m.q_index[k];
    auto set_quat = [&](int j) {
      Eigen::Vector4d x(u(rng), u(rng), u(rng), u(rng));
      s.q.segment<4>(j) = x.normalized();
    };
    switch (m.joint_type[k]) {
      case JointType::Fixed:
        break;
      case JointType::Revolute:
        s.q[iq] = 3.14159 * u(rng);
        break;
      case JointType::Prismatic:
        s.q[iq] = 0.1 * u(rng);
        break;
      case JointType::Spherical:
        set_quat(iq);
        break;
      case JointType::Free:
        for (int c = 0; c < 3; ++c) s.q[iq + c] = 0.1 * u(rng);
        set_quat(iq + 3);
        break;
    }
  }
  s.v = 2.0 * VectorXd::NullaryExpr(m.nv, [&] { return u(rng); });
  s.qdd = 2.0 * VectorXd::NullaryExpr(m.nv, [&] { return u(rng); });
  s.tau = 10.0 * VectorXd::NullaryExpr(m.nv, [&] { return u(rng); });
  return s;
}

double rel_err(const VectorXd& a, const VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

const Vec3 kGravity(0.0, 0.0, -9.81);

}  // namespace

TEST(RandomTree, UsesEveryJointTypeAndIsLarge) {
  const Model m = fixtures::random_tree(60, 1);
  EXPECT_GE(m.nbodies, 50);
  for (JointType t : {JointType::Fixed, JointType::Revolute, JointType::Prismatic,
                      JointType::Spherical, JointType::Free}) {
    EXPECT_NE(std::find(m.joint_type.begin(), m.joint_type.end(), t), m.joint_type.end())
        << joint_type_name(t);
  }
  int branches = 0;
  for (const auto& c : m.children) branches += c.size() > 1;
  EXPECT_GT(branches, 3);
}

TEST(Dynamics, AbaInvertsRnea) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Model m = fixtures::random_tree(60, seed);
    Data d(m);
    std::mt19937 rng(seed);
    for (int trial = 0; trial < 10; ++trial) {
      State s = random_state(m, rng);
      const Vec3 a0 = base_acceleration(kGravity, Vec3(100.0 * trial, 0, 0));
      const VectorXd tau = rnea(m, d, s.q, s.v, s.qdd, a0);
      const VectorXd qdd = aba(m, d, s.q, s.v, tau, a0);
      // Round-off scales with the largest acceleration in the problem, the base's included.
      const double scale = std::max({1.0, s.qdd.lpNorm<Eigen::Infinity>(), a0.norm()});
      EXPECT_LT((qdd - s.qdd).lpNorm<Eigen::Infinity>() / scale, 1e-10)
          << "seed " << seed << " trial " << trial;
    }
  }
}

TEST(Dynamics, AbaInvertsRneaWithExternalForces) {
  const Model m = fixtures::random_tree(55, 7);
  Data d(m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s = random_state(m, rng);
  for (auto& f : d.f_ext) f = Force{Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng))};
  const Vec3 a0 = base_acceleration(kGravity);
  const VectorXd tau = rnea(m, d, s.q, s.v, s.qdd, a0);
  const std::vector<Force> f_rnea = d.f;
  const VectorXd qdd = aba(m, d, s.q, s.v, tau, a0);
  EXPECT_LT(rel_err(qdd, s.qdd), 1e-10);
  // The joint wrenches of ABA and RNEA agree.
  for (int i = 0; i < m.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    EXPECT_LT((d.f[k].vec() - f_rnea[k].vec()).norm(), 1e-8 * (1.0 + f_rnea[k].vec().norm()))
        << m.body_name[k];
  }
}

TEST(Dynamics, AbaAfterKinematicsIsAbaBitForBit) {
  // The kinematics of forward_kinematics(q, v), then external forces set: the same accelerations
  // and joint wrenches as aba's own kinematics give.
  const Model m = fixtures::random_tree(55, 11);
  Data d1(m), d2(m);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const State s = random_state(m, rng);
  std::vector<Force> f(static_cast<size_t>(m.nbodies));
  for (auto& x : f) x = Force{Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng))};
  const Vec3 a0 = base_acceleration(kGravity);
  d1.f_ext = f;
  const VectorXd qdd1 = aba(m, d1, s.q, s.v, s.tau, a0);
  forward_kinematics(m, d2, s.q, s.v);
  d2.f_ext = f;
  const VectorXd qdd2 = aba_after_kinematics(m, d2, s.tau, a0);
  EXPECT_TRUE(qdd1 == qdd2);
  for (size_t k = 0; k < f.size(); ++k) EXPECT_TRUE(d1.f[k].vec() == d2.f[k].vec()) << k;
}

TEST(Dynamics, CrbaMatchesAbaAndIsSymmetricPositiveDefinite) {
  for (unsigned seed = 11; seed <= 14; ++seed) {
    const Model m = fixtures::random_tree(55, seed);
    Data d(m);
    std::mt19937 rng(seed);
    State s = random_state(m, rng);
    const Vec3 a0 = base_acceleration(kGravity);
    const VectorXd qdd = aba(m, d, s.q, s.v, s.tau, a0);
    const VectorXd h = nonlinear_effects(m, d, s.q, s.v, a0);
    const MatrixXd M = crba(m, d, s.q);
    EXPECT_LT(rel_err(M * qdd + h, s.tau), 1e-10);
    EXPECT_LT((M - M.transpose()).lpNorm<Eigen::Infinity>(), 1e-12 * M.lpNorm<Eigen::Infinity>());
    Eigen::LLT<MatrixXd> llt(M);
    EXPECT_EQ(llt.info(), Eigen::Success);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(M).eigenvalues().minCoeff(), 0.0);
    // Kinetic energy = 0.5 v^T M v.
    forward_kinematics(m, d, s.q, s.v);
    EXPECT_NEAR(kinetic_energy(m, d), 0.5 * s.v.dot(M * s.v), 1e-10 * (1.0 + kinetic_energy(m, d)));
  }
}

TEST(Kinematics, PointVelocityMatchesJacobianAndFiniteDifference) {
  const Model m = fixtures::random_tree(55, 21);
  Data d(m);
  std::mt19937 rng(21);
  State s = random_state(m, rng);
  const int body = m.nbodies - 1;
  const Vec3 p(0.1, -0.05, 0.2);
  forward_kinematics(m, d, s.q, s.v);
  const Vec3 v = point_velocity(d, body, p);
  const MatrixXd J = point_jacobian(m, d, body, p);
  EXPECT_LT((J * s.v - v).norm(), 1e-12 * (1.0 + v.norm()));
  // Central difference of the position along the configuration manifold.
  const double h = 1e-6;
  Data dp(m), dm(m);
  forward_kinematics(m, dp, integrate_configuration(m, s.q, s.v, h));
  forward_kinematics(m, dm, integrate_configuration(m, s.q, s.v, -h));
  const Vec3 fd = (point_position(dp, body, p) - point_position(dm, body, p)) / (2 * h);
  EXPECT_LT((fd - v).norm(), 1e-7 * (1.0 + v.norm()));
}

TEST(Kinematics, LandmarksFollowTheirBodies) {
  // A body 1 m along x from a revolute z joint, a landmark 0.2 m further out: at 90 degrees the
  // landmark is at (0, 1.2, 0); spinning at 2 rad/s it moves at 2.4 m/s along -x.
  ModelBuilder b;
  BodySpec s;
  s.name = "arm";
  s.joint = JointType::Revolute;
  s.axis = Vec3::UnitZ();
  s.inertia = Inertia::from_com(1.0, Vec3(0.5, 0, 0), Mat3::Identity() * 0.01);
  b.add_body(s);
  b.add_landmark("tip", "arm", Vec3(1.2, 0, 0));
  const Model m = b.build();
  Data d(m);
  VectorXd q(1), v(1), qdd(1);
  q << 0.5 * 3.14159265358979323846;
  v << 2.0;
  qdd << 0.0;
  forward_kinematics(m, d, q, v, qdd, Vec3::Zero());
  const int tip = m.landmark_index("tip");
  EXPECT_LT((landmark_position(m, d, tip) - Vec3(0, 1.2, 0)).norm(), 1e-15);
  EXPECT_LT((landmark_velocity(m, d, tip) - Vec3(-2.4, 0, 0)).norm(), 1e-14);
  // Centripetal acceleration w^2 r = 4.8 m/s^2 towards the axis.
  EXPECT_LT((landmark_acceleration(m, d, tip, Vec3::Zero()) - Vec3(0, -4.8, 0)).norm(), 1e-14);
  EXPECT_THROW(landmark_position(m, d, 1), std::invalid_argument);
  EXPECT_THROW(m.landmark_index("nose"), std::invalid_argument);
}

TEST(Kinematics, PointAccelerationMatchesFiniteDifference) {
  const Model m = fixtures::random_tree(40, 22);
  Data d(m);
  std::mt19937 rng(22);
  State s = random_state(m, rng);
  const Vec3 a0 = base_acceleration(kGravity);
  const int body = m.nbodies - 2;
  const Vec3 p(-0.1, 0.05, 0.1);
  forward_kinematics(m, d, s.q, s.v, s.qdd, a0);
  const Vec3 a = point_acceleration(d, body, p, a0);
  // Velocity at (q, v) advanced by +-h along (v, qdd).
  const double h = 1e-6;
  auto vel_at = [&](double dt) {
    Data dd(m);
    forward_kinematics(m, dd, integrate_configuration(m, s.q, s.v, dt), s.v + s.qdd * dt);
    return point_velocity(dd, body, p);
  };
  const Vec3 fd = (vel_at(h) - vel_at(-h)) / (2 * h);
  EXPECT_LT((fd - a).norm(), 1e-6 * (1.0 + a.norm()));
}

TEST(Dynamics, FreeFallingBodyAcceleratesWithGravity) {
  const Model m = fixtures::random_tree(1, 3);  // one body on a Free joint
  Data d(m);
  std::mt19937 rng(3);
  State s = random_state(m, rng);
  s.v.setZero();
  const Vec3 a0 = base_acceleration(kGravity);
  aba(m, d, s.q, s.v, VectorXd::Zero(m.nv), a0);
  // Translation coordinates are in the joint frame J: p'' = g in J coordinates; no angular
  // acceleration.
  const Vec3 gJ = m.joint_placement[0].E * kGravity;
  EXPECT_LT((d.qdd.head<3>() - gJ).norm(), 1e-12);
  EXPECT_LT(d.qdd.tail<3>().norm(), 1e-12);
}

TEST(Dynamics, HangingBodyJointCarriesItsWeight) {
  // A 3 kg body hanging 0.5 m below a revolute joint, at rest: the joint transmits m g upwards
  // and no moment about the joint (the centre of mass is below it).
  ModelBuilder b;
  BodySpec s;
  s.name = "bob";
  s.joint = JointType::Revolute;
  s.axis = Vec3::UnitY();
  s.inertia = Inertia::from_com(3.0, Vec3(0, 0, -0.5), Mat3::Identity() * 0.01);
  b.add_body(s);
  const Model m = b.build();
  Data d(m);
  const VectorXd q = VectorXd::Zero(1), v = VectorXd::Zero(1);
  const Vec3 a0 = base_acceleration(kGravity);
  const VectorXd tau = rnea(m, d, q, v, VectorXd::Zero(1), a0);
  EXPECT_NEAR(tau[0], 0.0, 1e-12);
  EXPECT_NEAR(d.f[0].lin.z(), 3.0 * 9.81, 1e-12);
  EXPECT_NEAR(d.f[0].lin.head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(d.f[0].ang.norm(), 0.0, 1e-12);
  // Rotated by 90 degrees the weight has a lever arm 0.5 m: |tau| = 3 * 9.81 * 0.5.
  VectorXd q90(1);
  q90[0] = 0.5 * 3.14159265358979323846;
  const VectorXd tau90 = rnea(m, d, q90, v, VectorXd::Zero(1), a0);
  EXPECT_NEAR(std::abs(tau90[0]), 3.0 * 9.81 * 0.5, 1e-10);
  // ABA: held by that torque, it does not move.
  aba(m, d, q90, v, tau90, a0);
  EXPECT_NEAR(d.qdd[0], 0.0, 1e-12);
}

TEST(Dynamics, HumanSizedTreeHasTheAdvertisedSize) {
  const Model m = fixtures::human_sized_tree();
  EXPECT_GE(m.nbodies, 50);
  EXPECT_GE(m.nv, 180);
  EXPECT_EQ(std::count(m.joint_type.begin(), m.joint_type.end(), JointType::Free), 26);
  EXPECT_NEAR(m.total_mass(), 75.0, 5.0);
  Data d(m);
  std::mt19937 rng(5);
  State s = random_state(m, rng);
  const Vec3 a0 = base_acceleration(kGravity);
  const VectorXd tau = rnea(m, d, s.q, s.v, s.qdd, a0);
  EXPECT_LT(rel_err(aba(m, d, s.q, s.v, tau, a0), s.qdd), 1e-10);
}

TEST(Checks, WrongSizesAndBadQuaternionsAreNamed) {
  const Model m = fixtures::random_tree(10, 4);
  Data d(m);
  const VectorXd q = m.neutral_configuration();
  const VectorXd v = VectorXd::Zero(m.nv);
  const Vec3 a0 = Vec3::Zero();
  try {
    aba(m, d, q, VectorXd::Zero(m.nv + 1), v, a0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("v (velocity) has size"), std::string::npos) << e.what();
  }
  VectorXd bad = q;
  bad[3] = 2.0;  // body 0 is Free: its quaternion starts at q[3]
  try {
    rnea(m, d, bad, v, v, a0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("quaternion of joint 'b0'"), std::string::npos)
        << e.what();
  }
  VectorXd nan = v;
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(aba(m, d, q, v, nan, a0), std::invalid_argument);
  try {
    m.body_index("nose");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'nose'"), std::string::npos);
  }
}

TEST(Checks, BuilderRejectsBadBodies) {
  ModelBuilder b;
  BodySpec s;
  s.name = "a";
  s.joint = JointType::Revolute;
  s.inertia = Inertia::from_com(1.0, Vec3::Zero(), Mat3::Identity() * 0.1);
  b.add_body(s);
  EXPECT_THROW(b.add_body(s), std::invalid_argument);  // duplicate
  BodySpec t = s;
  t.name = "b";
  t.parent = "nobody";
  EXPECT_THROW(b.add_body(t), std::invalid_argument);
  t.parent = "a";
  t.axis = Vec3::Zero();
  EXPECT_THROW(b.add_body(t), std::invalid_argument);
  t.axis = Vec3::UnitX();
  t.inertia.m = -1.0;
  EXPECT_THROW(b.add_body(t), std::invalid_argument);
  t.inertia = Inertia::from_com(1.0, Vec3::Zero(), Vec3(1.0, 0.1, 0.1).asDiagonal());
  EXPECT_THROW(b.add_body(t), std::invalid_argument);  // triangle inequality
  t.inertia = s.inertia;
  t.placement.E = 2.0 * Mat3::Identity();
  EXPECT_THROW(b.add_body(t), std::invalid_argument);
  EXPECT_THROW(b.add_landmark("x", "nobody", Vec3::Zero()), std::invalid_argument);
  b.add_landmark("x", "a", Vec3::Zero());
  EXPECT_THROW(b.add_landmark("x", "a", Vec3::Zero()), std::invalid_argument);
}
