// Joint resistance: the 1-D law (continuity, hysteresis energy, damping), the 3-D mapping, the
// shipped parameters against their source data (human/data/joint_resistance/), JSON round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "hbm/data_dir.hpp"
#include "hbm/forces/characteristic.hpp"
#include "hbm/forces/joint_resistance.hpp"
#include "hbm/forces/joint_resistance_io.hpp"
#include "hbm/forces/riener_edrich.hpp"
#include "hbm/multibody/model.hpp"

using namespace hbm;
using namespace hbm::forces;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A law with a stiffening loading curve, hysteresis and stops on both sides.
Characteristic sample_law(double eta, double damping) {
  Side p, n;
  p.loading = Curve({0.0, 0.05, 0.1, 0.2}, {0.0, 0.5, 2.0, 8.0});
  n.loading = Curve({0.0, 0.08, 0.15}, {0.0, 1.0, 3.0});
  p.energy_fraction = n.energy_fraction = eta;
  p.stop = {0.25, 500.0, 0.02};
  n.stop = {0.18, 300.0, 0.03};
  return Characteristic(p, n, damping, "sample");
}

// Largest |slope| of the law's elastic part anywhere in |x| <= xmax for any history: a Lipschitz
// bound used to turn "continuous" into a testable inequality |f(x+e) - f(x-e)| <= 2 e L.
double lipschitz(const Characteristic& c, double xmax) {
  double L = 0.0;
  for (const Side* s : {&c.positive(), &c.negative()})
    for (int i = 0; i <= 2000; ++i) {
      const double d = xmax * i / 2000.0;
      L = std::max(L, (s->loading.slope(d / (1.0 - s->energy_fraction)) +
                       s->stop.slope(d / (1.0 - s->energy_fraction))) /
                          (1.0 - s->energy_fraction));
    }
  return L;
}

// ---------------------------------------------------------------------------------------------
// Source tables (copies in the data directory), read here independently of derive_parameters.py.

std::vector<std::vector<std::string>> read_csv(const std::string& name) {
  std::ifstream in(data_file("joint_resistance/" + name));
  std::vector<std::vector<std::string>> out;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    out.push_back(f);
  }
  return out;
}

// Piecewise-linear y(x), x increasing.
double lerp(const std::vector<double>& x, const std::vector<double>& y, double v) {
  for (size_t k = 0; k + 1 < x.size(); ++k)
    if (x[k] <= v && v <= x[k + 1])
      return y[k] + (v - x[k]) / (x[k + 1] - x[k]) * (y[k + 1] - y[k]);
  ADD_FAILURE() << "value " << v << " outside the table [" << x.front() << ", " << x.back() << "]";
  return NAN;
}

struct SourceCurve {
  std::vector<double> M;      // N m magnitudes, increasing
  std::vector<double> theta;  // deg magnitudes
};

// Panjabi 2001: per (level, 'pos'|'neg') the NZ point (M = 0) and the loaded points, magnitudes.
std::map<std::string, SourceCurve> panjabi_fe() {
  std::map<std::string, std::vector<std::pair<double, double>>> raw;
  for (const auto& r : read_csv("panjabi_2001_cervical_moment_rotation.csv"))
    if (r[0] == "flexion-extension") raw[r[1]].push_back({std::stod(r[2]), std::stod(r[3])});
  std::map<std::string, SourceCurve> out;
  for (const auto& [lev, p] : raw) {
    // Source order: +1.0, +0.66, +0.33, 0 (+NZ), 0 (-NZ), -0.33, -0.66, -1.0 N m.
    out[lev + "+"] = {{0.0, p[2].first, p[1].first, p[0].first},
                      {p[3].second, p[2].second, p[1].second, p[0].second}};
    out[lev + "-"] = {{0.0, -p[5].first, -p[6].first, -p[7].first},
                      {-p[4].second, -p[5].second, -p[6].second, -p[7].second}};
  }
  return out;
}

// Nightingale 2007: per "segment mode curve" the magnitudes, |M| >= 0.1 N m.
std::map<std::string, SourceCurve> nightingale() {
  std::map<std::string, SourceCurve> out;
  for (const auto& r :
       read_csv("nightingale_2007_cervical_flexion_extension_moment_rotation.csv")) {
    const double M = std::abs(std::stod(r[3])), th = std::abs(std::stod(r[4]));
    if (M < 0.1) continue;
    auto& c = out[r[1] + " " + r[0] + " " + r[2]];
    c.M.push_back(M);
    c.theta.push_back(th);
  }
  return out;
}

// Nightingale's corridor at M: {average, stiff bound, compliant bound} rotation magnitudes, deg.
std::array<double, 3> corridor(const std::map<std::string, SourceCurve>& N, const std::string& seg,
                               const std::string& mode, double M) {
  auto at = [&](const std::string& c) {
    const auto& s = N.at(seg + " " + mode + " " + c);
    return lerp(s.M, s.theta, M);
  };
  const double a = at("average"), u = at("upper"), l = at("lower");
  return {a, std::min(u, l), std::max(u, l)};
}

const Characteristic& axis_law(const JointResistanceFile& f, const std::string& joint, int axis) {
  for (const auto& j : f.joints)
    if (j.joint == joint) return j.axes.at(axis).law;
  throw std::runtime_error("no joint " + joint);
}

constexpr int kRy6 = 4;  // index of phi_y in a six-DoF joint's laws (tx ty tz rx ry rz)

// The model's rotation magnitude (deg) at moment magnitude M, flexion (+) or extension (-).
double model_theta(const Characteristic& c, bool flexion, double M) {
  return std::abs(c.loading_inverse(flexion ? M : -M)) / kDeg;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// 1-D law

TEST(Characteristic, CurveInterpolatesMonotonicallyAndInverts) {
  const Curve c({0.0, 0.05, 0.1, 0.2}, {0.0, 0.5, 2.0, 8.0});
  EXPECT_EQ(c.value(0.1), 2.0);
  double prev = 0.0;
  for (int i = 1; i <= 300; ++i) {
    const double d = 0.3 * i / 300.0, g = c.value(d);
    EXPECT_GT(g, prev) << "not strictly increasing at d = " << d;
    EXPECT_NEAR(c.inverse(g), d, 1e-12);
    prev = g;
  }
  // Energy: the exact integral of the cubic pieces against a fine midpoint rule (error bounded by
  // (h^2 / 24) max|g''| * d, below 1e-9 here for h = 1e-5).
  double e = 0.0;
  const int n = 30000;
  for (int i = 0; i < n; ++i) e += c.value(0.3 * (i + 0.5) / n) * 0.3 / n;
  EXPECT_NEAR(c.energy(0.3), e, 1e-8);
  EXPECT_THROW(Curve({0.0, 0.1}, {0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(Curve({0.1, 0.2}, {0.0, 1.0}), std::invalid_argument);
}

TEST(Characteristic, ContinuousAtBranchSwitchesAndStops) {
  const Characteristic c = sample_law(0.4, 0.0);
  const double L = lipschitz(c, 0.4);
  const double e = 1e-9;
  auto jump = [&](double x, const HysteresisState& h) {
    return std::abs(c.elastic(x + e, h) - c.elastic(x - e, h));
  };
  HysteresisState h;
  c.update_history(0.15, h);  // turning point on the positive side
  ASSERT_EQ(h.max_pos, 0.15);
  EXPECT_LE(jump(0.15, h), 2 * e * L) << "jump at the turning point (loading/unloading switch)";
  EXPECT_LE(jump(0.4 * 0.15, h), 2 * e * L) << "jump where the unloading curve reaches zero";
  EXPECT_LE(jump(0.0, h), 2 * e * L) << "jump through neutral";
  EXPECT_EQ(c.elastic(0.03, h), 0.0);            // below the residual deflection eta d_m: no load
  EXPECT_LT(c.elastic(0.1, h), c.loading(0.1));  // unloading curve lies below the loading curve
  EXPECT_LE(jump(0.25, {}), 2 * e * L) << "jump at the positive stop onset";
  EXPECT_LE(jump(-0.18, {}), 2 * e * L) << "jump at the negative stop onset";
  // The history update leaves the load at the accepted state unchanged (the switch is continuous
  // in time too): raising the turning point, and crossing neutral.
  for (double x : {0.18, 0.1, -0.05, -0.12, 0.02}) {
    const double before = c.elastic(x, h);
    c.update_history(x, h);
    EXPECT_EQ(c.elastic(x, h), before) << "history update changed the load at x = " << x;
  }
  // Stop: steep beyond the onset, linear continuation far out stays finite.
  EXPECT_GT(c.loading_stiffness(0.25 + 0.02), 500.0 * (std::exp(1.0) - 1.0) * 0.999);
  EXPECT_TRUE(std::isfinite(c.loading(5.0)));
}

// The energy under a stop from its onset to the deflection d: the integral of k w (e^u - 1 - u) dd
// = k w^2 (e^U - 1 - U - U^2 / 2), U = (d - onset) / w (below the linear continuation, U <= 30).
double stop_energy(const Stop& s, double d) {
  if (d <= s.onset) return 0.0;
  const double U = (d - s.onset) / s.width;
  return s.stiffness * s.width * s.width * (std::expm1(U) - U - 0.5 * U * U);
}

TEST(Characteristic, EnergyPerCyclePositiveWithHysteresisZeroWithout) {
  // A = 0.17 rad: below both stop onsets, beyond the negative table's end; A = 0.27 rad: on both
  // stops (1 width into the positive one, 3 into the negative one), whose energy the hysteresis
  // dissipates too (issue 22).
  for (const double A : {0.17, 0.27})
    for (double eta : {0.0, 0.3, 0.6}) {
      const Characteristic c = sample_law(eta, 0.0);
      HysteresisState h;
      const int N = 20000;  // steps per cycle
      double W = 0.0, Rmax = 0.0, dxmax = 0.0;
      double xprev = 0.0, Rprev = 0.0;
      for (int cyc = 0; cyc < 3; ++cyc) {
        double Wc = 0.0;
        for (int i = 1; i <= N; ++i) {
          const double x = A * std::sin(2 * std::numbers::pi * i / N);
          const double R = c.resistance(x, 0.0, h);
          Wc += 0.5 * (R + Rprev) * (x - xprev);  // work done on the joint, trapezoid
          Rmax = std::max(Rmax, std::abs(R));
          dxmax = std::max(dxmax, std::abs(x - xprev));
          xprev = x;
          Rprev = R;
          c.update_history(x, h);  // after the accepted step
        }
        if (cyc > 0) W = Wc;  // cycles after the first start from the same state
      }
      const Side& p = c.positive();
      const Side& n = c.negative();
      // Each half cycle 0 -> A -> 0 dissipates eta times the energy under its loading function,
      // curve and stop.
      const double expected = eta * (p.loading.energy(A) + stop_energy(p.stop, A) +
                                     n.loading.energy(A) + stop_energy(n.stop, A));
      if (A > 0.25) {  // the stops hold a good part of the loading energy
        const double stops = stop_energy(p.stop, A) + stop_energy(n.stop, A);
        ASSERT_GT(stops, 0.3 * (p.loading.energy(A) + n.loading.energy(A)));
      }
      // Error bound: the history lags one step (<= dxmax) at each of the 2 turning points per
      // cycle, each worth at most Rmax dxmax / (1 - eta); plus the trapezoid error at the 2 kinks
      // where the unloading load reaches zero, at most Rmax dxmax each.
      const double bound = 4.0 * Rmax * dxmax / (1.0 - eta) + 1e-12;
      if (eta == 0.0) {
        EXPECT_NEAR(W, 0.0, 1e-12) << "an elastic law dissipated energy";
      } else {
        EXPECT_GT(W, 0.0);
        EXPECT_NEAR(W, expected, bound) << "eta = " << eta << ", amplitude " << A;
      }
    }
}

TEST(Characteristic, DampingOpposesTheRate) {
  const Characteristic c = sample_law(0.3, 2.5);
  HysteresisState h;
  c.update_history(0.12, h);
  for (double x : {-0.2, -0.05, 0.0, 0.07, 0.12, 0.3})
    for (double v : {-3.0, -0.1, 0.1, 4.0}) {
      const double Rd = c.resistance(x, v, h) - c.resistance(x, 0.0, h);
      EXPECT_GT(Rd * v, 0.0) << "damping resistance not along the rate";
      EXPECT_NEAR(Rd, 2.5 * v, 1e-12);
      EXPECT_LT(-Rd * v, 0.0) << "damping power on the joint not negative";
    }
  EXPECT_THROW(Characteristic(c.positive(), c.negative(), -1.0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// 3-D decomposition and mapping

TEST(JointResistance3D, SmallRotationAboutEachAxisGivesThatMoment) {
  JointResistance jr;
  jr.joint = "j";
  jr.kind = ResistanceKind::Spherical;
  for (double k : {10.0, 20.0, 40.0}) jr.axes.push_back({Characteristic::linear(k, 0.0), 0.0, ""});
  const JointHistory h(3);
  for (int i = 0; i < 3; ++i)
    for (double a : {1e-3, -2e-3, 0.05}) {
      const Quat q(Eigen::AngleAxisd(a, Vec3::Unit(i)));
      Eigen::VectorXd qj(4), v = Eigen::VectorXd::Zero(3), tau(3);
      qj << q.w(), q.x(), q.y(), q.z();
      jr.generalized_force(qj, v, h, tau);
      const double k = std::array{10.0, 20.0, 40.0}[i];
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(tau[j], j == i ? -k * a : 0.0, 1e-12 * k) << "axis " << i << " component " << j;
    }
}

TEST(JointResistance3D, RotationVectorAndJacobian) {
  const Vec3 phi(0.3, -0.5, 0.8);
  const Quat q(Eigen::AngleAxisd(phi.norm(), phi.normalized()));
  EXPECT_LT((rotation_vector(q) - phi).norm(), 1e-14);
  // phidot = Jr^-1 omega: compare with the finite-difference rate of log(q exp(omega dt)).
  const Vec3 w(0.7, 0.2, -0.4);
  const double dt = 1e-6;
  const Quat q2 = q * Quat(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
  const Quat q0 = q * Quat(Eigen::AngleAxisd(-w.norm() * dt, w.normalized()));
  const Vec3 fd = (rotation_vector(q2) - rotation_vector(q0)) / (2 * dt);
  EXPECT_LT((fd - inverse_right_jacobian(phi) * w).norm(), 1e-8);
}

TEST(JointResistance3D, RotationVectorAcrossItsBranchesAndOfAnyNorm) {
  // The log map takes the series for atan below 11.4 deg (s <= w / 10) and std::atan2 above, the
  // small-angle form below |v| = 1e-8 w; each agrees with the angle-axis it was made from, and a
  // quaternion of another norm (or of the opposite sign) gives the same vector.
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  const double limit = 4.0 * std::atan(0.1);  // rad, where s = w / 10
  for (double a : {1e-10, 1e-6, 1e-3, 0.05, 0.9 * limit, limit * (1.0 - 1e-12),
                   limit * (1.0 + 1e-12), 1.1 * limit, 1.0, 3.0, 3.14}) {
    const Quat q(Eigen::AngleAxisd(a, axis));
    const Vec3 phi = rotation_vector(q);
    EXPECT_LT((phi - a * axis).norm(), 4e-16 * a) << "angle " << a;
    for (double scale : {2.5, 1e-3, -1.0}) {
      Quat qs = q;
      qs.coeffs() *= scale;
      EXPECT_LT((rotation_vector(qs) - phi).norm(), 4e-16 * a) << "angle " << a << " x" << scale;
    }
  }
}

TEST(JointResistance3D, TheMomentIsTheJacobianTransposeOfTheLawsAtTheRate) {
  // generalized_force applies Jr^-1 and Jr^-T as cross products: it must equal
  // -Jr^-T m(phi, Jr^-1 omega) built with inverse_right_jacobian's matrix, for large and small
  // rotations (both branches of the coefficient b).
  JointResistance jr;
  jr.joint = "j";
  jr.kind = ResistanceKind::Spherical;
  const double k[3] = {12.0, 20.0, 7.0}, c[3] = {0.5, 0.2, 0.9};
  for (int i = 0; i < 3; ++i)
    jr.axes.push_back({Characteristic::linear(k[i], c[i]), 0.02 * (i - 1), ""});
  const Vec3 w(0.7, -1.3, 0.4);  // rad/s, body frame
  for (double a : {1e-4, 0.005, 0.02, 0.3, 1.7}) {
    const Vec3 phi = a * Vec3(0.3, -0.5, 0.8).normalized();
    const Quat q(Eigen::AngleAxisd(a, phi.normalized()));
    Eigen::VectorXd qj(4), tau(3);
    qj << q.w(), q.x(), q.y(), q.z();
    JointHistory h(3);
    jr.generalized_force(qj, w, h, tau);
    const Mat3 Jinv = inverse_right_jacobian(phi);
    const Vec3 phidot = Jinv * w;
    Vec3 m;
    for (int i = 0; i < 3; ++i) m[i] = k[i] * (phi[i] - jr.axes[i].offset) + c[i] * phidot[i];
    const Vec3 expected = -(Jinv.transpose() * m);
    EXPECT_LT((Vec3(tau) - expected).norm(), 1e-13 * expected.norm()) << "angle " << a;
  }
}

namespace {

// Work done on a spherical joint by its resistance along the closed path
// phi(t) = (0.4 sin t, 0.3 sin 2t, 0.25 (cos t - 1)), t in [0, 2 pi]; also returns int |P| dt.
std::pair<double, double> closed_path_work(const JointResistance& jr) {
  const int N = 8000;
  JointHistory h(3);
  double W = 0.0, Wabs = 0.0, Pprev = 0.0;
  for (int i = 0; i <= N; ++i) {
    const double t = 2 * std::numbers::pi * i / N;
    const Vec3 phi(0.4 * std::sin(t), 0.3 * std::sin(2 * t), 0.25 * (std::cos(t) - 1.0));
    const Vec3 phidot(0.4 * std::cos(t), 0.6 * std::cos(2 * t), -0.25 * std::sin(t));
    // omega_body = Jr(phi) phidot = (Jr^-1)^-1 phidot
    const Vec3 w = inverse_right_jacobian(phi).inverse() * phidot;
    const Quat q(Eigen::AngleAxisd(phi.norm(), phi.norm() > 0 ? phi.normalized() : Vec3::UnitX()));
    Eigen::VectorXd qj(4), tau(3);
    qj << q.w(), q.x(), q.y(), q.z();
    jr.generalized_force(qj, w, h, tau);
    const double P = tau.dot(w);
    if (i > 0) {
      W += 0.5 * (P + Pprev) * (2 * std::numbers::pi / N);
      Wabs += 0.5 * (std::abs(P) + std::abs(Pprev)) * (2 * std::numbers::pi / N);
    }
    Pprev = P;
  }
  return {W, Wabs};
}

}  // namespace

TEST(JointResistance3D, SphericalTauDoesNegativeWorkWhenDampedAndNoneWhenElastic) {
  const JointResistanceFile limbs =
      load_joint_resistances(data_file("joint_resistance/limbs.json"));
  JointResistance elastic, damped;
  for (const auto& j : limbs.joints)
    if (j.joint == "shoulder_l") damped = j;
  ASSERT_EQ(damped.axes.size(), 3u);
  elastic = damped;
  for (auto& a : elastic.axes) {  // the same curves without hysteresis and damping
    Side p = a.law.positive(), n = a.law.negative();
    p.energy_fraction = n.energy_fraction = 0.0;
    a.law = Characteristic(p, n, 0.0);
  }
  const auto [We, We_abs] = closed_path_work(elastic);
  const auto [Wd, Wd_abs] = closed_path_work(damped);
  EXPECT_LT(Wd, 0.0) << "damped joint resistance did positive work over a closed path";
  // Elastic: tau = -Jr^-T grad U(phi) is a gradient in body velocity, so the closed-path work is
  // zero up to the trapezoid error, O(h^2) of the C1 integrand: (2 pi / 8000)^2 ~ 6e-7 relative.
  EXPECT_LT(std::abs(We), 1e-4 * We_abs) << "elastic joint resistance not conservative in 3-D";
  // Instantaneous damping power is negative for any non-zero velocity.
  Eigen::VectorXd qj(4), tau0(3), tau1(3);
  const Quat q(Eigen::AngleAxisd(0.6, Vec3(0.2, 1.0, -0.3).normalized()));
  qj << q.w(), q.x(), q.y(), q.z();
  const JointHistory h(3);
  for (const Vec3& w : {Vec3(1, 0, 0), Vec3(0, -2, 0.5), Vec3(0.3, 0.3, 3)}) {
    damped.generalized_force(qj, w, h, tau1);
    damped.generalized_force(qj, Vec3::Zero(), h, tau0);
    EXPECT_LT((tau1 - tau0).dot(w), 0.0);
  }
}

TEST(ResistanceSet, FillsTauForAModelAndChecksJointKinds) {
  ModelBuilder b;
  BodySpec s1{"pelvis",
              "",
              JointType::Free,
              "root",
              Transform::Identity(),
              Vec3::UnitZ(),
              Inertia::from_com(10.0, Vec3::Zero(), Mat3::Identity() * 0.1)};
  BodySpec s2{"l5",
              "pelvis",
              JointType::Free,
              "L5S1",
              Transform::translation(Vec3(0, 0, 0.1)),
              Vec3::UnitZ(),
              Inertia::from_com(2.0, Vec3(0, 0, 0.02), Mat3::Identity() * 0.01)};
  BodySpec s3{"thigh",
              "pelvis",
              JointType::Spherical,
              "hip_l",
              Transform::translation(Vec3(0, 0.1, -0.05)),
              Vec3::UnitZ(),
              Inertia::from_com(8.0, Vec3(0, 0, -0.2), Mat3::Identity() * 0.1)};
  b.add_body(s1);
  b.add_body(s2);
  b.add_body(s3);
  const Model m = b.build();
  const auto spine = load_joint_resistances(data_file("joint_resistance/spine.json"));
  const auto limbs = load_joint_resistances(data_file("joint_resistance/limbs.json"));
  std::vector<JointResistance> rs;
  for (const auto& j : spine.joints)
    if (j.joint == "L5S1") rs.push_back(j);
  for (const auto& j : limbs.joints)
    if (j.joint == "hip_l") rs.push_back(j);
  const ResistanceSet set(m, rs);
  ResistanceState st = set.initial_state();
  Eigen::VectorXd q = m.neutral_configuration(), v = Eigen::VectorXd::Zero(m.nv);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.nv);
  // L5S1: 1 mm compression and 2 deg flexion; hip: 10 deg flexion (phi_y = -10 deg).
  const int qi = m.q_index[1], vi = m.v_index[1];
  q[qi + 2] = -1e-3;
  const Quat qf(Eigen::AngleAxisd(2 * kDeg, Vec3::UnitY()));
  q.segment<4>(qi + 3) << qf.w(), qf.x(), qf.y(), qf.z();
  const Quat qh(Eigen::AngleAxisd(-10 * kDeg, Vec3::UnitY()));
  q.segment<4>(m.q_index[2]) << qh.w(), qh.x(), qh.y(), qh.z();
  set.add_generalized_forces(q, v, st, tau);
  EXPECT_TRUE(tau.segment<6>(m.v_index[0]).isZero()) << "root joint has no resistance";
  EXPECT_GT(tau[vi + 2], 0.0) << "compression must be resisted by an upward force";
  EXPECT_LT(tau[vi + 4], 0.0) << "flexion must be resisted by an extending moment";
  const Characteristic& hip_y = rs[1].axes[1].law;
  EXPECT_NEAR(tau[m.v_index[2] + 1], -hip_y.resistance(-10 * kDeg - rs[1].axes[1].offset, 0, {}),
              1e-12);
  set.update_history(q, st);
  EXPECT_GT(st.joints[0][kRy6].max_pos, 0.0);
  // Wrong kind / unknown joint.
  JointResistance wrong = rs[1];
  wrong.joint = "L5S1";
  EXPECT_THROW(ResistanceSet(m, {wrong}), std::invalid_argument);
  wrong.joint = "nonexistent";
  EXPECT_THROW(ResistanceSet(m, {wrong}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Parameters against their sources

namespace {

// The Panjabi-level corridor uses the relative half-widths of Nightingale's corridor of the
// reference segment (SOURCE.md, "Corridors"): Panjabi (2001) gives means only.
const std::map<std::string, std::string> kRefSeg = {
    {"C0C1", "OC2"}, {"C1C2", "OC2"}, {"C2C3", "C45"}, {"C3C4", "C45"},
    {"C4C5", "C45"}, {"C5C6", "C67"}, {"C6C7", "C67"}};

}  // namespace

TEST(Parameters, CervicalLevelsInsidePanjabiCorridor) {
  const auto spine = load_joint_resistances(data_file("joint_resistance/spine.json"));
  const auto P = panjabi_fe();
  const auto N = nightingale();
  std::cout << "Panjabi 2001 corridor, z = (model - source) / corridor half-width at "
               "M = 0.2 .. 1.0 x max:\n";
  for (const auto& [lev, seg] : kRefSeg)
    for (bool flex : {true, false}) {
      const SourceCurve& s = P.at(lev + (flex ? "+" : "-"));
      const Characteristic& c = axis_law(spine, lev, kRy6);
      std::cout << "  " << lev << (flex ? " flexion  " : " extension") << "  z:";
      for (double f : {0.2, 0.4, 0.6, 0.8, 1.0}) {
        const double M = f * s.M.back();
        const double src = lerp(s.M, s.theta, M);
        const auto cor = corridor(N, seg, flex ? "FLEX" : "EXT", std::max(M, 0.55));
        const double lo = src * (1.0 - (cor[0] - cor[1]) / cor[0]);
        const double hi = src * (1.0 + (cor[2] - cor[0]) / cor[0]);
        const double mod = model_theta(c, flex, M);
        std::cout << " " << (mod > src ? (mod - src) / (hi - src) : (mod - src) / (src - lo));
        EXPECT_GE(mod, lo) << lev << (flex ? " flexion" : " extension") << " at " << M << " N m";
        EXPECT_LE(mod, hi) << lev << (flex ? " flexion" : " extension") << " at " << M << " N m";
      }
      std::cout << "\n";
    }
}

TEST(Parameters, CervicalSegmentsInsideNightingaleCorridor) {
  const auto spine = load_joint_resistances(data_file("joint_resistance/spine.json"));
  const auto N = nightingale();
  const std::map<std::string, std::vector<std::string>> segs = {
      {"OC2", {"C0C1", "C1C2"}}, {"C45", {"C4C5"}}, {"C67", {"C6C7"}}};
  std::cout << "Nightingale 2007 corridor (upper/lower), z at M = 0.55, 1, 1.5, 2.5, 3.4 N m:\n";
  for (const auto& [seg, levs] : segs)
    for (bool flex : {true, false}) {
      std::cout << "  " << seg << (flex ? " flexion  " : " extension") << "  z:";
      for (double M : {0.55, 1.0, 1.5, 2.5, 3.4}) {
        const auto cor = corridor(N, seg, flex ? "FLEX" : "EXT", M);
        double mod = 0.0;  // levels in series: their rotations add at the same moment
        for (const auto& l : levs) mod += model_theta(axis_law(spine, l, kRy6), flex, M);
        std::cout << " "
                  << (mod > cor[0] ? (mod - cor[0]) / (cor[2] - cor[0])
                                   : (mod - cor[0]) / (cor[0] - cor[1]));
        EXPECT_GE(mod, cor[1]) << seg << (flex ? " flexion" : " extension") << " at " << M;
        EXPECT_LE(mod, cor[2]) << seg << (flex ? " flexion" : " extension") << " at " << M;
      }
      std::cout << "\n";
    }
}

TEST(Parameters, LumbarLevelsInsideYamamotoCorridor) {
  const auto spine = load_joint_resistances(data_file("joint_resistance/spine.json"));
  // Corridor +-1 SD with SD = 0.332 x mean: the coefficient of variation of rotation at 4 N m
  // across the distinct T12-L5 specimens of Demetropoulos et al. (1998), flexion (SOURCE.md,
  // "Corridors"); Yamamoto (1990) reports means only in the data used here.
  constexpr double kCv = 0.332;
  std::map<std::string, SourceCurve> Y;
  for (const auto& r : read_csv("yamamoto_1990_lumbar_fsu_moment_rotation.csv")) {
    auto& c = Y[r[0] + " " + r[1]];
    c.M.push_back(std::stod(r[3]));
    c.theta.push_back(std::abs(std::stod(r[2])));
  }
  const std::map<std::string, std::string> lev = {
      {"L12", "L1L2"}, {"L23", "L2L3"}, {"L34", "L3L4"}, {"L45", "L4L5"}, {"L5S1", "L5S1"}};
  std::cout << "Yamamoto 1990 corridor (+-" << kCv << " x mean), z at M = 2, 4, 6, 8, 10 N m:\n";
  for (const auto& [src_name, joint] : lev)
    for (bool flex : {true, false}) {
      const SourceCurve& s = Y.at(src_name + (flex ? " flexion" : " extension"));
      const Characteristic& c = axis_law(spine, joint, kRy6);
      std::cout << "  " << joint << (flex ? " flexion  " : " extension") << "  z:";
      for (double M : {2.0, 4.0, 6.0, 8.0, 10.0}) {
        const double src = lerp(s.M, s.theta, M);
        const double mod = model_theta(c, flex, M);
        std::cout << " " << (mod - src) / (kCv * src);
        EXPECT_GE(mod, src * (1 - kCv)) << joint << (flex ? " flexion" : " extension") << " " << M;
        EXPECT_LE(mod, src * (1 + kCv)) << joint << (flex ? " flexion" : " extension") << " " << M;
      }
      std::cout << "\n";
    }
}

TEST(Parameters, RienerEdrichReproducedAtSampleAngles) {
  // The formulas as printed in the data README (deg, N m), evaluated here independently.
  EXPECT_NEAR(riener_edrich::hip_moment(0, 0), std::exp(1.4655) - std::exp(1.3403) + 8.072, 1e-12);
  EXPECT_NEAR(riener_edrich::knee_moment(10, 30, 45),
              std::exp(1.800 + 0.46 - 1.056 + 0.9765) - std::exp(-3.971 + 0.004 + 1.485 - 0.576) -
                  4.820 + std::exp(2.220 - 4.5),
              1e-12);
  EXPECT_NEAR(riener_edrich::ankle_moment(-20, 60),
              std::exp(-7.9763 + 3.898 + 0.048) - std::exp(2.1016 - 1.686 - 1.056) + 1.792, 1e-12);
  // The shipped 1-D laws (limbs.json, reduced at hip 90, knee 90, ankle 0 deg) against the
  // formula: exact at the 1-degree sample angles (the table knots), and between knots within the
  // change of the formula over that degree (both are monotone and the interpolant has no
  // overshoot, so neither can leave the band between the two knot values).
  const auto limbs = load_joint_resistances(data_file("joint_resistance/limbs.json"));
  struct Case {
    std::string joint;
    double sign;  // phi_y = sign * theta
    std::function<double(double)> M;
    std::vector<double> angles;  // deg
  };
  const std::vector<Case> cases = {{"hip_l",
                                    -1.0,
                                    [](double H) { return riener_edrich::hip_moment(H, 90); },
                                    {-25, -10, 0, 20, 45, 70, 100, 115}},
                                   {"knee_r",
                                    1.0,
                                    [](double K) { return riener_edrich::knee_moment(0, K, 90); },
                                    {0, 10, 30, 60, 90, 120, 135}},
                                   {"ankle_l",
                                    -1.0,
                                    [](double A) { return riener_edrich::ankle_moment(A, 90); },
                                    {-45, -30, -15, 0, 10, 18}}};
  for (const auto& cs : cases) {
    const AxisLaw* a = nullptr;
    for (const auto& j : limbs.joints)
      if (j.joint == cs.joint) a = &j.axes[1];
    ASSERT_NE(a, nullptr);
    const double eq = a->offset / (cs.sign * kDeg);
    EXPECT_NEAR(cs.M(eq), 0.0, 1e-6) << cs.joint << ": offset is not the equilibrium angle";
    for (double th : cs.angles) {
      // the nearest sample knots are eq + k degrees
      for (double frac : {0.0, 0.37}) {
        const double k = std::round(th - eq) + frac;
        const double theta = eq + k;
        const double x = cs.sign * theta * kDeg - a->offset;
        const double model = -a->law.loading(x) * cs.sign;  // generalized force along +theta
        const double tol = frac == 0.0 ? 1e-9 * (1.0 + std::abs(cs.M(theta)))
                                       : std::abs(cs.M(eq + k - frac + 1.0) - cs.M(eq + k - frac));
        EXPECT_NEAR(model, cs.M(theta), tol) << cs.joint << " at " << theta << " deg";
      }
    }
  }
  // The C++ reduction gives the same equilibrium and loads as the shipped table.
  const auto r = riener_edrich::reduce([](double H) { return riener_edrich::hip_moment(H, 90); },
                                       -1.0, -30.0, 120.0, 1.0, 0.3, 0.0, 1000.0, 5 * kDeg);
  for (const auto& j : limbs.joints)
    if (j.joint == "hip_l") {
      EXPECT_NEAR(r.offset, j.axes[1].offset, 1e-10);
      for (double x : {-0.5, -0.1, 0.2, 0.9})
        EXPECT_NEAR(r.law.loading(x), j.axes[1].law.loading(x),
                    1e-8 * (1 + std::abs(r.law.loading(x))));
    }
}

// ---------------------------------------------------------------------------------------------
// JSON

TEST(JointResistanceJson, RoundTripIsIdentical) {
  for (const char* name : {"joint_resistance/spine.json", "joint_resistance/limbs.json"}) {
    const JointResistanceFile f = load_joint_resistances(data_file(name));
    const std::string once = write_joint_resistances(f);
    const std::string twice = write_joint_resistances(read_joint_resistances(once));
    EXPECT_EQ(once, twice) << name;
    EXPECT_GT(f.joints.size(), 10u);
    // The shipped file (written by derive_parameters.py) is already in the writer's form.
    std::ifstream in(data_file(name));
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), once) << name << " is not in canonical form";
  }
  const auto spine = load_joint_resistances(data_file("joint_resistance/spine.json"));
  EXPECT_EQ(spine.joints.size(), 25u) << "the paper's 25 spine joints";
}

TEST(JointResistanceJson, RejectsUnknownKeysNamingThem) {
  const auto f = load_joint_resistances(data_file("joint_resistance/limbs.json"));
  auto j = to_json(f);
  j["joints"][0]["axes"][1]["positive"]["stifness"] = 3.0;
  try {
    joint_resistance_from_json(j);
    FAIL() << "unknown key accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'stifness'"), std::string::npos) << e.what();
  }
  auto k = to_json(f);
  k["joints"][0]["axes"][0]["units"]["load"] = "lbf in";
  EXPECT_THROW(joint_resistance_from_json(k), std::invalid_argument);
  auto l = to_json(f);
  l["joints"][0]["extra"] = 1;
  EXPECT_THROW(joint_resistance_from_json(l), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Reference (frame C, reference S): R_anat = C R(q) C^-1 S

namespace {

Eigen::VectorXd quat_q(const Quat& q) {
  Eigen::VectorXd v(4);
  v << q.w(), q.x(), q.y(), q.z();
  return v;
}

// A spherical resistance with linear laws of distinct stiffness and the given frame / reference.
JointResistance linear_spherical(const Quat& C, const Quat& S, double damping = 0.0) {
  JointResistance jr{.joint = "j",
                     .kind = ResistanceKind::Spherical,
                     .source = "",
                     .frame = C,
                     .reference = S,
                     .axes = {}};
  const double k[3] = {10.0, 25.0, 40.0}, o[3] = {0.05, -0.2, 0.1};
  for (int i = 0; i < 3; ++i) jr.axes.push_back({Characteristic::linear(k[i], damping), o[i], ""});
  return jr;
}

}  // namespace

TEST(JointResistanceReference, NeutralSeesTheReferenceAndAnAxisRotationAddsExactly) {
  const Quat C(Eigen::AngleAxisd(0.4, Vec3(1, 2, -0.5).normalized()));
  for (const Vec3& u : {Vec3::UnitY().eval(), Vec3(0.3, -1.0, 0.2).normalized()}) {
    const double b = 0.7;  // rad, the reference angle about u
    const JointResistance jr = linear_spherical(C, Quat(Eigen::AngleAxisd(b, u)));
    // q = neutral: the laws see log(S).
    EXPECT_LT((jr.law_coordinates(quat_q(Quat::Identity())) - b * u).norm(), 1e-15);
    // A rotation by a about the P axis u from neutral, i.e. q = C^-1 exp(a u) C in J: phi = (b + a)
    // u.
    for (double a : {-0.5, 0.1, 0.9}) {
      const Quat q = C.conjugate() * Quat(Eigen::AngleAxisd(a, u)) * C;
      EXPECT_LT((jr.law_coordinates(quat_q(q)) - (b + a) * u).norm(), 1e-14) << "a = " << a;
      const Eigen::VectorXd x = jr.deflections(quat_q(q));
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(x[i], (b + a) * u[i] - jr.axes[i].offset, 1e-14);
    }
    // The same rotation about J's own u axis is NOT the anatomical one (C is not the identity).
    const Quat qj(Eigen::AngleAxisd(0.3, u));
    EXPECT_GT((jr.law_coordinates(quat_q(qj)) - (b + 0.3) * u).norm(), 1e-2);
  }
  // Identity frame and reference: the plain log map, bit for bit.
  const Quat q(Eigen::AngleAxisd(0.8, Vec3(0.2, 0.5, -1).normalized()));
  const JointResistance plain = linear_spherical(Quat::Identity(), Quat::Identity());
  EXPECT_EQ(Vec3(plain.law_coordinates(quat_q(q))), rotation_vector(q));
}

TEST(JointResistanceReference, ForcesAreMinusTheGradientAndDampingDissipates) {
  // A six-DoF joint with linear elastic laws, non-identity frame and reference: the generalized
  // force must be -dU/d(coordinate) for U = sum 1/2 k_i x_i^2, where a coordinate increment is
  // dp (translation, joint frame) or a body rotation q exp(dtheta) -- central differences.
  JointResistance jr;
  jr.joint = "j";
  jr.kind = ResistanceKind::SixDof;
  jr.frame = Quat(Eigen::AngleAxisd(0.6, Vec3(0.1, 1.0, 0.3).normalized()));
  jr.reference = Quat(Eigen::AngleAxisd(1.1, Vec3(-0.4, -1.0, 0.2).normalized()));
  const double k[6] = {3e4, 5e4, 8e4, 12.0, 20.0, 7.0};
  for (int i = 0; i < 6; ++i)
    jr.axes.push_back({Characteristic::linear(k[i], 0.0), 0.01 * (i - 2.5), ""});
  auto energy = [&](const Eigen::VectorXd& qj) {
    const Eigen::VectorXd x = jr.deflections(qj);
    double U = 0.0;
    for (int i = 0; i < 6; ++i) U += 0.5 * k[i] * x[i] * x[i];
    return U;
  };
  const Quat q0(Eigen::AngleAxisd(0.5, Vec3(0.7, -0.2, 0.4).normalized()));
  Eigen::VectorXd qj(7);
  qj << 0.004, -0.002, 0.003, q0.w(), q0.x(), q0.y(), q0.z();
  Eigen::VectorXd tau(6);
  const JointHistory h(6);
  jr.generalized_force(qj, Eigen::VectorXd::Zero(6), h, tau);
  const double e = 1e-6;
  for (int c = 0; c < 6; ++c) {
    Eigen::VectorXd qp = qj, qm = qj;
    if (c < 3) {
      qp[c] += e;
      qm[c] -= e;
    } else {
      const Quat rp = q0 * Quat(Eigen::AngleAxisd(e, Vec3::Unit(c - 3)));
      const Quat rm = q0 * Quat(Eigen::AngleAxisd(-e, Vec3::Unit(c - 3)));
      qp.tail<4>() << rp.w(), rp.x(), rp.y(), rp.z();
      qm.tail<4>() << rm.w(), rm.x(), rm.y(), rm.z();
    }
    const double grad = (energy(qp) - energy(qm)) / (2 * e);
    // Central-difference error O(e^2 U''') plus rounding O(eps U / e): far below 1e-5 here.
    EXPECT_NEAR(tau[c], -grad, 1e-5 * (1.0 + std::abs(grad))) << "coordinate " << c;
  }
  // Damping: with damped laws the rate-dependent part does negative work for any velocity.
  JointResistance damped = jr;
  for (auto& a : damped.axes) a.law = Characteristic::linear(5.0, 2.0);
  Eigen::VectorXd t0(6), t1(6), v(6);
  damped.generalized_force(qj, Eigen::VectorXd::Zero(6), h, t0);
  for (const auto& vv :
       {std::array{1.0, 0.0, 0.0, 0.0, 0.0, 0.0}, std::array{0.0, 0.0, 0.0, 0.3, -1.0, 2.0},
        std::array{0.2, -0.1, 0.4, 1.0, 1.0, -0.5}}) {
    for (int i = 0; i < 6; ++i) v[i] = vv[static_cast<size_t>(i)];
    damped.generalized_force(qj, v, h, t1);
    EXPECT_LT((t1 - t0).dot(v), 0.0);
  }
}

TEST(JointResistanceReference, JsonCarriesFrameAndReferenceAndChecksThem) {
  JointResistanceFile f = load_joint_resistances(data_file("joint_resistance/limbs.json"));
  f.joints[3].frame = Quat(Eigen::AngleAxisd(0.35, Vec3::UnitY()));
  f.joints[3].reference = Quat(Eigen::AngleAxisd(1.3, Vec3(0.02, -1.0, 0.07).normalized()));
  f.joints[5].reference = Quat(Eigen::AngleAxisd(-0.2, Vec3::UnitX()));
  const std::string once = write_joint_resistances(f);
  const JointResistanceFile back = read_joint_resistances(once);
  EXPECT_EQ(write_joint_resistances(back), once);
  for (size_t i = 0; i < f.joints.size(); ++i) {
    EXPECT_EQ(back.joints[i].frame.coeffs(), f.joints[i].frame.coeffs()) << i;
    EXPECT_EQ(back.joints[i].reference.coeffs(), f.joints[i].reference.coeffs()) << i;
  }
  EXPECT_NE(once.find("\"reference\""), std::string::npos);
  auto expect_error = [](const nlohmann::ordered_json& j, const std::string& needle) {
    try {
      joint_resistance_from_json(j);
      FAIL() << "accepted; expected an error containing " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto typo = to_json(f);
  typo["joints"][3]["refrence"] = typo["joints"][3]["reference"];
  typo["joints"][3].erase("reference");
  expect_error(typo, "unknown key 'refrence'");
  auto not_unit = to_json(f);
  not_unit["joints"][5]["reference"] = {1.0, 0.1, 0.0, 0.0};
  expect_error(not_unit, "reference is not a unit quaternion");
  auto short_q = to_json(f);
  short_q["joints"][5]["frame"] = {1.0, 0.0, 0.0};
  expect_error(short_q, "'frame' must be an array of 4 numbers");
  // Revolute joints have no reference.
  JointResistance rev;
  rev.joint = "hinge";
  rev.kind = ResistanceKind::Revolute;
  rev.axes.push_back({Characteristic::linear(1.0, 0.0), 0.0, ""});
  rev.reference = Quat(Eigen::AngleAxisd(0.1, Vec3::UnitZ()));
  EXPECT_THROW(rev.validate(), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Scaling (Mertz 1984 dimensional analysis at equal density and modulus)

TEST(JointResistanceScaling, MomentsCubeForcesSquareAnglesKeep) {
  const auto spine = load_joint_resistances(data_file("joint_resistance/spine.json"));
  JointResistance r;
  for (const auto& j : spine.joints)
    if (j.joint == "L3L4") r = j;
  ASSERT_EQ(r.axes.size(), 6u);
  r.axes[2].offset = 0.001;  // m, to see the translational offset scale
  r.axes[4].offset = 0.05;   // rad, an angle: unscaled
  // lambda = 1: unchanged, bit for bit.
  EXPECT_EQ(write_joint_resistances({"", {scaled(r, 1.0)}}), write_joint_resistances({"", {r}}));
  const double L = 1.2;
  const JointResistance s = scaled(r, L);
  for (int i = 0; i < 6; ++i) {
    const Characteristic& a = r.axes[static_cast<size_t>(i)].law;
    const Characteristic& b = s.axes[static_cast<size_t>(i)].law;
    const bool lin = i < 3;
    const double kd = lin ? L : 1.0, kg = lin ? L * L : L * L * L;
    EXPECT_NEAR(b.damping(), a.damping() * (lin ? L * L : L * L * L * L), 1e-12 * a.damping());
    EXPECT_NEAR(s.axes[static_cast<size_t>(i)].offset, r.axes[static_cast<size_t>(i)].offset * kd,
                1e-15);
    for (const Side* sd : {&a.positive(), &a.negative()}) {
      const double end = sd->loading.deflection().back();
      for (double f : {-1.6, -0.7, -0.2, 0.1, 0.5, 0.9, 1.4}) {  // past the end: stops included
        const double x = f * end;
        EXPECT_NEAR(b.loading(kd * x), kg * a.loading(x), 1e-12 * kg * std::abs(a.loading(x)))
            << "law " << i << " at " << x;
      }
    }
    EXPECT_EQ(b.positive().energy_fraction, a.positive().energy_fraction);
  }
  EXPECT_THROW(scaled(r, 0.0), std::invalid_argument);
  EXPECT_THROW(scaled(r, NAN), std::invalid_argument);
}

// A region's scale (forces::scale_axis_law): the loads (curve and stop) times the stiffness factor
// at every deflection, the damping times its own, the rest (deflections, hysteresis) unchanged.
TEST(JointResistanceScaling, AxisLawScalesLoadsAndDampingOnly) {
  JointResistance r;
  r.joint = "test";
  r.kind = ResistanceKind::Revolute;
  r.axes = {AxisLaw{sample_law(0.3, 2.0), 0.0, ""}};
  JointResistance s = r;
  scale_axis_law(s, 0, 3.0, 0.5);
  const Characteristic& a = r.axes[0].law;
  const Characteristic& b = s.axes[0].law;
  for (double x : {-0.25, -0.1, 0.05, 0.15, 0.22, 0.3})
    EXPECT_NEAR(b.loading(x), 3.0 * a.loading(x), 1e-9 * (1.0 + std::abs(a.loading(x)))) << x;
  EXPECT_NEAR(b.damping(), 1.0, 1e-12);
  EXPECT_EQ(b.positive().energy_fraction, a.positive().energy_fraction);
  EXPECT_EQ(b.positive().stop.onset, a.positive().stop.onset);
  EXPECT_THROW(scale_axis_law(s, 0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(scale_axis_law(s, 1, 1.0, 1.0), std::invalid_argument);
}

// The hysteresis override (scale_axis_law's energy_fraction): both sides' eta set, the loading
// curve untouched; the unloading branch follows the new eta (E = g(max(0, x - eta x_m) / (1 -
// eta)) below the largest deflection x_m); out-of-range values refused.
TEST(JointResistanceScaling, AxisLawHysteresisOverrideSetsBothSides) {
  JointResistance r;
  r.joint = "test";
  r.kind = ResistanceKind::Revolute;
  r.axes = {AxisLaw{sample_law(0.3, 2.0), 0.0, ""}};
  JointResistance s = r;
  scale_axis_law(s, 0, 1.0, 1.0, 0.7);
  const Characteristic& a = r.axes[0].law;
  const Characteristic& b = s.axes[0].law;
  EXPECT_EQ(b.positive().energy_fraction, 0.7);
  EXPECT_EQ(b.negative().energy_fraction, 0.7);
  for (double x : {-0.25, -0.1, 0.05, 0.15, 0.22}) EXPECT_EQ(b.loading(x), a.loading(x)) << x;
  // Unloading from 0.2 to 0.1: with eta 0.7 the load left is g((0.1 - 0.14) ...) = 0, with eta
  // 0.3 it is positive: the larger eta gives back less.
  HysteresisState h;
  a.update_history(0.2, h);
  EXPECT_GT(a.elastic(0.1, h), 0.0);
  EXPECT_EQ(b.elastic(0.1, h), 0.0);
  JointResistance u = r;
  scale_axis_law(u, 0, 1.0, 1.0, -1.0);  // negative: unchanged
  EXPECT_EQ(u.axes[0].law.positive().energy_fraction, a.positive().energy_fraction);
  EXPECT_THROW(scale_axis_law(u, 0, 1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(scale_axis_law(u, 0, 1.0, 1.0, NAN), std::invalid_argument);
}
