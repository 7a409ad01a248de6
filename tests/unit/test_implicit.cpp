// The implicit stepping and the linearisation of hbm/sim/implicit.hpp on systems with closed
// forms: a damped spring-mass chain with an auxiliary first-order state.
#include <gtest/gtest.h>

#include <cmath>

#include "hbm/sim/implicit.hpp"

using namespace hbm::sim;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Two masses (m1, m2) on springs in a chain under gravity g, dampers c1, c2, and one auxiliary
// state u with du/dt = (q1 - u) / tau (a first-order lag of q1) that pushes on mass 2 with
// stiffness ku:  a1 = (-k1 q1 + k2 (q2 - q1) - c1 v1) / m1 - g
//                a2 = (-k2 (q2 - q1) - c2 v2 + ku (u - q2)) / m2 - g
// Flat configuration space: q (+) dq = q + dq.
struct Chain : MechanicalSystem {
  double m1 = 1.0, m2 = 0.5, k1 = 100.0, k2 = 50.0, c1 = 1.0, c2 = 0.5, g = 9.81;
  double ku = 20.0, tau = 0.1;
  bool fail = false;  // rates() reports a non-finite value
  int nq() const override { return 2; }
  int nv() const override { return 2; }
  int na() const override { return 1; }
  void retract(const VectorXd& q, const VectorXd& dq, VectorXd& out) override { out = q + dq; }
  bool rates(double, const VectorXd& q, const VectorXd& v, const VectorXd& u, VectorXd& a,
             VectorXd& w) override {
    if (fail) return false;
    a.resize(2);
    w.resize(1);
    a[0] = (-k1 * q[0] + k2 * (q[1] - q[0]) - c1 * v[0]) / m1 - g;
    a[1] = (-k2 * (q[1] - q[0]) - c2 * v[1] + ku * (u[0] - q[1])) / m2 - g;
    w[0] = (q[0] - u[0]) / tau;
    return true;
  }
  // The exact Jacobian d(a, w)/d(q, v, u).
  MatrixXd exact() const {
    MatrixXd J = MatrixXd::Zero(3, 5);
    J(0, 0) = -(k1 + k2) / m1;
    J(0, 1) = k2 / m1;
    J(0, 2) = -c1 / m1;
    J(1, 0) = k2 / m2;
    J(1, 1) = -(k2 + ku) / m2;
    J(1, 3) = -c2 / m2;
    J(1, 4) = ku / m2;
    J(2, 0) = 1.0 / tau;
    J(2, 4) = -1.0 / tau;
    return J;
  }
};

// The chain with stiff springs and dampers: |lambda| up to about 2e6 1/s.
Chain stiff_chain() {
  Chain s;
  s.k1 = 1e6;
  s.k2 = 5e5;
  s.c1 = 2e3;
  s.c2 = 1e3;
  return s;
}

MechanicalState start() {
  MechanicalState x;
  x.q = Eigen::Vector2d(0.02, -0.01);
  x.v = Eigen::Vector2d(0.3, -0.2);
  x.u = VectorXd::Constant(1, 0.005);
  return x;
}

}  // namespace

TEST(Implicit, JacobianMatchesTheClosedForm) {
  Chain s;
  MatrixXd J;
  ASSERT_TRUE(jacobian(s, 0.0, start(), J));
  ASSERT_EQ(J.rows(), 3);
  ASSERT_EQ(J.cols(), 5);
  // A linear system: forward differences are exact up to rounding (about 1e-7 relative).
  EXPECT_LT((J - s.exact()).cwiseAbs().maxCoeff(), 1e-5 * s.exact().cwiseAbs().maxCoeff());
}

TEST(Implicit, JacobianReportsANonFiniteEvaluation) {
  Chain s;
  s.fail = true;
  MatrixXd J;
  EXPECT_FALSE(jacobian(s, 0.0, start(), J));
}

TEST(Implicit, JacobianSharedBetweenThreadsIsTheSameBitForBit) {
  // The columns split among 1, 2 and 4 systems (the caller's thread and helpers): the same J.
  Chain s;
  MatrixXd J1;
  ASSERT_TRUE(jacobian(s, 0.0, start(), J1));
  for (int helpers : {1, 3}) {
    std::vector<Chain> copies(static_cast<size_t>(helpers));
    std::vector<MechanicalSystem*> h;
    for (Chain& c : copies) h.push_back(&c);
    MatrixXd J;
    ASSERT_TRUE(jacobian(s, h, 0.0, start(), J));
    EXPECT_TRUE(J == J1) << helpers << " helpers";
  }
  // A helper's failure is the Jacobian's.
  Chain bad;
  bad.fail = true;
  std::vector<MechanicalSystem*> h{&bad};
  MatrixXd J;
  EXPECT_FALSE(jacobian(s, h, 0.0, start(), J));
}

TEST(Implicit, BackwardEulerIsFirstOrder) {
  // The error at t = 0.5 s against a fine reference halves with the step.
  Chain s;
  const auto run = [&](double h) {
    ImplicitEuler ie(s);
    MechanicalState x = start();
    const int n = static_cast<int>(std::lround(0.5 / h));
    for (int i = 0; i < n; ++i) EXPECT_TRUE(ie.step(i * h, h, x));
    return x;
  };
  const MechanicalState ref = run(1e-5);
  const double e1 = (run(2e-3).q - ref.q).norm();
  const double e2 = (run(1e-3).q - ref.q).norm();
  EXPECT_GT(e1, 0.0);
  EXPECT_NEAR(e1 / e2, 2.0, 0.2);
}

TEST(Implicit, LargeStepsOnAStiffSystemRelaxToTheEquilibrium) {
  // Stiff springs and dampers (|lambda| up to 2e6 1/s): steps of 10 ms, 20000 times the explicit
  // stability limit, stay stable and end at the static equilibrium, where u = q1.
  Chain s = stiff_chain();
  ImplicitEuler ie(s);
  MechanicalState x = start();
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(ie.step(0.01 * i, 0.01, x)) << "step " << i;
  Eigen::Matrix3d K;  // the equilibrium including u = q1: [k1 + k2, -k2; -k2, k2 + ku] q = ...
  K << s.k1 + s.k2, -s.k2, 0.0, -s.k2, s.k2 + s.ku, -s.ku, -1.0, 0.0, 1.0;
  const Eigen::Vector3d eq = K.partialPivLu().solve(Eigen::Vector3d(-s.m1 * s.g, -s.m2 * s.g, 0));
  EXPECT_NEAR(x.q[0], eq[0], 1e-9);
  EXPECT_NEAR(x.q[1], eq[1], 1e-9);
  EXPECT_NEAR(x.u[0], eq[2], 1e-9);
  EXPECT_LT(x.v.norm(), 1e-6);
  // The Jacobian is kept over steps: far fewer Jacobians than steps.
  EXPECT_EQ(ie.stats().steps, 200);
  EXPECT_LT(ie.stats().jacobians, 20);
}

TEST(Implicit, AFailedStepLeavesTheStateUnchanged) {
  Chain s;
  ImplicitEuler ie(s);
  MechanicalState x = start();
  ASSERT_TRUE(ie.step(0.0, 1e-3, x));
  const MechanicalState before = x;
  s.fail = true;
  EXPECT_FALSE(ie.step(1e-3, 1e-3, x));
  EXPECT_EQ(x.q, before.q);
  EXPECT_EQ(x.v, before.v);
  EXPECT_EQ(x.u, before.u);
  EXPECT_GE(ie.stats().failures, 1);
  s.fail = false;
  EXPECT_TRUE(ie.step(1e-3, 1e-3, x));  // and it goes on once the system is sound again
}

TEST(Implicit, DeterministicBitForBit) {
  Chain s;
  const auto run = [&] {
    ImplicitEuler ie(s);
    MechanicalState x = start();
    for (int i = 0; i < 50; ++i) ie.step(i * 2e-3, 2e-3, x);
    return x;
  };
  const MechanicalState a = run(), b = run();
  EXPECT_EQ(a.q, b.q);
  EXPECT_EQ(a.v, b.v);
  EXPECT_EQ(a.u, b.u);
}

namespace {

// Integrates the chain over [0, T] with ROS2 in n equal steps, the Jacobian J kept throughout.
MechanicalState ros2_run(Chain& s, const MatrixXd& J, double T, int n) {
  Ros2 ros(s);
  ros.set_jacobian(J);
  MechanicalState x = start(), out;
  const double h = T / n;
  for (int i = 0; i < n; ++i) {
    double err = 0.0;
    EXPECT_TRUE(ros.step(i * h, h, x, out, 1e-6, 1e-9, err));
    x = out;
  }
  return x;
}

}  // namespace

TEST(Implicit, Ros2IsSecondOrderWithTheExactJacobian) {
  Chain s;
  const MatrixXd J = s.exact();
  const MechanicalState ref = ros2_run(s, J, 0.5, 20000);
  const double e1 = (ros2_run(s, J, 0.5, 100).q - ref.q).norm();
  const double e2 = (ros2_run(s, J, 0.5, 200).q - ref.q).norm();
  EXPECT_GT(e1, 0.0);
  EXPECT_NEAR(e1 / e2, 4.0, 0.4);
}

TEST(Implicit, Ros2IsSecondOrderWithAnyJacobian) {
  // A W-method: the order does not depend on the matrix (here the Jacobian of a system with
  // other constants, and zero).
  Chain s, other;
  other.k1 = 300.0;
  other.c2 = 5.0;
  other.tau = 0.02;
  for (const MatrixXd& J : {other.exact(), MatrixXd(MatrixXd::Zero(3, 5))}) {
    const MechanicalState ref = ros2_run(s, J, 0.5, 20000);
    const double e1 = (ros2_run(s, J, 0.5, 200).q - ref.q).norm();
    const double e2 = (ros2_run(s, J, 0.5, 400).q - ref.q).norm();
    EXPECT_NEAR(e1 / e2, 4.0, 0.5);
  }
}

TEST(Implicit, Ros2IsStableFarBeyondTheExplicitLimit) {
  // The stiff chain (|lambda| up to 2e6 1/s) in steps of 10 ms with its exact Jacobian: it ends
  // at rest at the static equilibrium.
  Chain s = stiff_chain();
  const MechanicalState x = ros2_run(s, s.exact(), 2.0, 200);
  EXPECT_LT(x.v.norm(), 1e-6);
  EXPECT_NEAR(x.u[0], x.q[0], 1e-9);
}

TEST(Implicit, Ros2ErrorEstimateFollowsTheStep) {
  // The estimate is of the first-order solution's local error, O(h^2): halving h quarters it.
  Chain s;
  Ros2 ros(s);
  ros.set_jacobian(s.exact());
  MechanicalState out;
  double e1 = 0.0, e2 = 0.0;
  ASSERT_TRUE(ros.step(0.0, 2e-3, start(), out, 0.0, 1.0, e1));
  ASSERT_TRUE(ros.step(0.0, 1e-3, start(), out, 0.0, 1.0, e2));
  EXPECT_NEAR(e1 / e2, 4.0, 0.4);
}
