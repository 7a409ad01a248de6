// Unit tests of the node-based penalty contact (hbm/contact/penalty.hpp): shape queries against
// hand-computed depths and normals, the law's energy balance, and rigid blocks resting, bouncing,
// sliding and struck under the integrators (equilibrium, energy, friction, momentum).
#include "hbm/contact/penalty.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hbm/data_dir.hpp"
#include "hbm/multibody/algorithms.hpp"
#include "hbm/sim/integrator.hpp"
#include "hbm/sim/multibody_system.hpp"

using namespace hbm;
using namespace hbm::contact;
using ::testing::HasSubstr;

namespace {

constexpr double kG = 9.81;  // m/s^2

// Expects a query to report contact with the given depth (m) and normal.
void expect_contact(const Surface& s, const Vec3& p, double depth, const Vec3& normal,
                    double max_depth = 0.05) {
  SurfacePoint sp;
  ASSERT_TRUE(s.query(p, max_depth, sp)) << "p = " << p.transpose();
  EXPECT_NEAR(sp.depth, depth, 1e-12) << "p = " << p.transpose();
  EXPECT_NEAR((sp.normal - normal).norm(), 0.0, 1e-12)
      << "p = " << p.transpose() << ", normal " << sp.normal.transpose();
  // The nearest point is the node pushed out along the normal by the depth.
  EXPECT_NEAR((sp.point - (p + sp.depth * sp.normal)).norm(), 0.0, 1e-12);
}

void expect_no_contact(const Surface& s, const Vec3& p, double max_depth = 0.05) {
  SurfacePoint sp;
  EXPECT_FALSE(s.query(p, max_depth, sp)) << "p = " << p.transpose() << " depth " << sp.depth;
}

// Every point a query accepts lies inside the surface's bounds.
void expect_bounds_contain_contacts(const Surface& s, const Vec3& centre, double half,
                                    double max_depth) {
  Vec3 lo, hi;
  s.bounds(max_depth, lo, hi);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-half, half);
  int hits = 0;
  for (int i = 0; i < 200000; ++i) {
    const Vec3 p = centre + Vec3(u(rng), u(rng), u(rng));
    SurfacePoint sp;
    if (!s.query(p, max_depth, sp)) continue;
    ++hits;
    ASSERT_TRUE((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())
        << "p = " << p.transpose() << " outside [" << lo.transpose() << "], [" << hi.transpose()
        << "]";
  }
  EXPECT_GT(hits, 100);
}

Mat3 rotation_xyz(double ax, double ay, double az) {
  return (Eigen::AngleAxisd(az, Vec3::UnitZ()) * Eigen::AngleAxisd(ay, Vec3::UnitY()) *
          Eigen::AngleAxisd(ax, Vec3::UnitX()))
      .toRotationMatrix();
}

// ----------------------------------------------------------------------------------------------
// Test models.

// A cube of side 0.2 m and 10 kg on a free joint from the base (body 0), with n x n contact nodes
// on its face at local coordinate `axis` = -0.1 (areas summing to the face area, 0.04 m^2).
struct Block {
  static constexpr double kMass = 10.0;  // kg
  static constexpr double kHalf = 0.1;   // m, half side
  static constexpr double kFace = 0.04;  // m^2
  Model model;
  NodeSet nodes;
};

BodySpec cube_spec(const std::string& name, double mass, double half) {
  BodySpec b;
  b.name = name;
  b.joint = JointType::Free;
  const double I = mass * (2.0 * half) * (2.0 * half) / 6.0;  // m (a^2 + a^2) / 12, a = 2 half
  b.inertia = Inertia::from_com(mass, Vec3::Zero(), I * Mat3::Identity());
  return b;
}

// Nodes on the face of body `body` whose outward normal is -e_axis (local coordinate -half).
void add_face_nodes(NodeSet& set, int body, int axis, double half, int n) {
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  const double area = (2.0 * half) * (2.0 * half) / (n * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Vec3 x = Vec3::Zero();
      x[axis] = -half;
      x[a1] = -half + 2.0 * half * i / (n - 1);
      x[a2] = -half + 2.0 * half * j / (n - 1);
      set.nodes.push_back({{body}, {1.0}, {x}, area});
    }
}

Block make_block(int n = 5) {
  ModelBuilder mb;
  mb.add_body(cube_spec("block", Block::kMass, Block::kHalf));
  Block b{mb.build(), {}};
  add_face_nodes(b.nodes, 0, 2, Block::kHalf, n);
  return b;
}

// A ground plane z = 0 (base-fixed), 2 m x 2 m.
std::shared_ptr<const Surface> ground() {
  return std::make_shared<Plane>(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 1.0, 1.0, 0.01);
}

// A free cube "a" (2 kg, half side 0.1 m) and a cube "b" (1 kg) on it by a spherical joint 0.2 m
// above its centre: nodes carried by two bodies that move apart.
ModelBuilder two_cubes() {
  ModelBuilder mb;
  const BodySpec a = cube_spec("a", 2.0, 0.1);
  mb.add_body(a);
  BodySpec bs = cube_spec("b", 1.0, 0.05);
  bs.parent = a.name;
  bs.joint = JointType::Spherical;
  bs.placement = Transform::translation(Vec3(0.0, 0.0, 0.2));
  mb.add_body(bs);
  return mb;
}

// Runs `sys` with `contact` from y0 to t_end in communication steps dt, updating the history
// after each; calls observe(t, y) after each step.
template <typename Observe>
Eigen::VectorXd run(sim::MultibodySystem& sys, const SkinContact& contact, ContactHistory& hist,
                    const Eigen::VectorXd& y0, double t_end, double dt,
                    const sim::IntegratorOptions& opt, Observe observe) {
  sim::Integrator integ(sys, opt);
  integ.reset(0.0, y0);
  Data data(sys.model());
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int i = 1; i <= steps; ++i) {
    integ.advance_to(i * dt);
    const Eigen::VectorXd& y = integ.state();
    forward_kinematics(sys.model(), data, sys.q_of(y), sys.v_of(y));
    contact.update_history(data, hist);
    observe(integ.time(), y);
  }
  return integ.state();
}

sim::MultibodySystem::Loads contact_loads(const SkinContact& c, const ContactHistory& h) {
  return [&c, &h](double, const VectorXd&, const VectorXd&, VectorXd&, Data& data) {
    c.apply(data, h);
  };
}

// The contact resultant at state y.
ContactResult resultant(const Model& m, const SkinContact& c, const ContactHistory& h,
                        const sim::MultibodySystem& sys, const Eigen::VectorXd& y) {
  Data data(m);
  forward_kinematics(m, data, sys.q_of(y), sys.v_of(y));
  return c.apply(data, h);
}

}  // namespace

// ----------------------------------------------------------------------------------------------
// 1. Shape queries

TEST(ContactShapes, PlaneInteriorEdgeAndCorner) {
  const double r = 0.01;
  const Plane plane(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 0.5, 0.3, r);
  EXPECT_NEAR((plane.normal() - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  // Over the rectangle: depth = -z, normal n.
  expect_contact(plane, Vec3(0.1, 0.1, -0.004), 0.004, Vec3::UnitZ());
  expect_contact(plane, Vec3(-0.5, 0.3, -0.02), 0.02, Vec3::UnitZ());  // on the rim, inside
  // Beyond the side x = 0.5: from the edge cylinder's axis (0.5, y, -r).
  {
    const Vec3 e(0.005, 0.0, 0.008);  // p - axis
    expect_contact(plane, Vec3(0.505, 0.0, -0.002), r - e.norm(), e.normalized());
  }
  // Beyond a corner: from the corner's sphere centre (0.5, 0.3, -r).
  {
    const Vec3 e(0.005, 0.005, 0.005);
    expect_contact(plane, Vec3(0.505, 0.305, -0.005), r - e.norm(), e.normalized());
  }
  // The edge is continuous with the flat part just inside the side.
  {
    SurfacePoint in, out;
    ASSERT_TRUE(plane.query(Vec3(0.5 - 1e-9, 0.0, -0.003), 0.05, in));
    ASSERT_TRUE(plane.query(Vec3(0.5 + 1e-9, 0.0, -0.003), 0.05, out));
    EXPECT_NEAR(in.depth, out.depth, 1e-8);
    EXPECT_NEAR((in.normal - out.normal).norm(), 0.0, 1e-6);
  }
  expect_no_contact(plane, Vec3(0.1, 0.1, 0.001));    // above
  expect_no_contact(plane, Vec3(0.52, 0.0, -0.005));  // beyond the edge cylinder
  expect_no_contact(plane, Vec3(0.0, 0.0, -0.06));    // deeper than max_depth 0.05
  expect_contact(plane, Vec3(0.0, 0.0, -0.06), 0.06, Vec3::UnitZ(), 0.1);

  // A tilted plane: the same point relative to the rotated frame.
  const Mat3 R = rotation_xyz(0.3, -0.2, 1.1);
  const Vec3 o(0.4, -0.2, 0.7);
  const Plane tilted(o, R.col(0), R.col(1), 0.5, 0.3, r);
  expect_contact(tilted, o + R * Vec3(0.1, 0.1, -0.004), 0.004, R.col(2));
  expect_bounds_contain_contacts(tilted, o, 0.6, 0.05);
  expect_bounds_contain_contacts(plane, Vec3::Zero(), 0.6, 0.05);
}

TEST(ContactShapes, EllipsoidSphereIsExact) {
  const Vec3 c(1.0, 2.0, 3.0);
  const Mat3 R = rotation_xyz(0.4, 0.1, -0.7);
  const Ellipsoid sphere(c, R, Vec3(0.1, 0.1, 0.1));
  const Vec3 dir = Vec3(0.3, -0.5, 0.8).normalized();
  expect_contact(sphere, c + 0.07 * dir, 0.03, dir);
  expect_contact(sphere, c + 0.099 * Vec3::UnitY(), 0.001, Vec3::UnitY());
  expect_no_contact(sphere, c + 0.1001 * dir);
  expect_no_contact(sphere, c + 0.04 * dir);  // 0.06 deep > max_depth 0.05
  expect_bounds_contain_contacts(sphere, c, 0.12, 0.1);
}

TEST(ContactShapes, FlattenedEllipsoidNearPole) {
  const Vec3 e(0.2, 0.15, 0.05);
  const Mat3 R = rotation_xyz(0.2, 0.5, -0.3);
  const Vec3 c(0.1, 0.0, -0.2);
  const Ellipsoid ell(c, R, e);
  // On the short axis under the pole: the pole is nearest (curvature radius there 0.15^2/0.05 =
  // 0.45 m >> depth).
  expect_contact(ell, c + R * Vec3(0.0, 0.0, 0.045), 0.005, R.col(2));
  expect_contact(ell, c + R * Vec3(0.0, 0.0, -0.045), 0.005, -R.col(2));
  // Off-axis near the pole: against a dense sampling of the surface.
  for (const Vec3& yl : {Vec3(0.01, 0.005, 0.045), Vec3(0.03, -0.02, 0.04), Vec3(0.15, 0.0, 0.0),
                         Vec3(0.0, 0.0, 0.0)}) {
    SurfacePoint sp;
    ASSERT_TRUE(ell.query(c + R * yl, 0.1, sp)) << yl.transpose();
    const Vec3 xl = R.transpose() * (sp.point - c);
    EXPECT_NEAR(xl.cwiseQuotient(e).squaredNorm(), 1.0, 1e-12);  // on the surface
    const Vec3 grad = R * xl.cwiseQuotient(e).cwiseQuotient(e);
    EXPECT_NEAR((sp.normal - grad.normalized()).norm(), 0.0, 1e-12);  // outward normal there
    EXPECT_NEAR((c + R * yl + sp.depth * sp.normal - sp.point).norm(), 0.0, 1e-12);
    double best = std::numeric_limits<double>::infinity();
    const int nt = 600, np = 1200;
    for (int i = 0; i <= nt; ++i)
      for (int j = 0; j < np; ++j) {
        const double th = std::numbers::pi * i / nt, ph = 2.0 * std::numbers::pi * j / np;
        const Vec3 s(e.x() * std::sin(th) * std::cos(ph), e.y() * std::sin(th) * std::sin(ph),
                     e.z() * std::cos(th));
        best = std::min(best, (s - yl).norm());
      }
    EXPECT_LE(sp.depth, best + 1e-12) << yl.transpose();
    EXPECT_GE(sp.depth, best - 5e-4) << yl.transpose();  // sampling spacing ~ 1 mm
  }
  // (0.15, 0, 0) lies nearer the flat top than the rim: the hand computation of Eberly's
  // y2 = 0 branch gives x0 = e0^2 y0 / (e0^2 - e2^2) = 0.16, x2 = e2 sqrt(1 - 0.8^2) = 0.03.
  {
    SurfacePoint sp;
    ASSERT_TRUE(ell.query(c + R * Vec3(0.15, 0.0, 0.0), 0.1, sp));
    EXPECT_NEAR(sp.depth, std::hypot(0.01, 0.03), 1e-12);
  }
  expect_no_contact(ell, c + R * Vec3(0.0, 0.0, 0.051));
  expect_bounds_contain_contacts(ell, c, 0.25, 0.1);
}

TEST(ContactShapes, CylinderLateralAndCaps) {
  const Mat3 R = rotation_xyz(0.0, 0.0, 0.0);
  const Cylinder cyl(Vec3::Zero(), Vec3::UnitZ(), 0.05, 0.2);
  expect_contact(cyl, Vec3(0.045, 0.0, 0.1), 0.005, Vec3::UnitX());
  expect_contact(cyl, Vec3(0.0, -0.048, 0.0), 0.002, -Vec3::UnitY());
  expect_contact(cyl, Vec3(0.01, 0.0, 0.195), 0.005, Vec3::UnitZ());
  expect_contact(cyl, Vec3(0.0, 0.01, -0.197), 0.003, -Vec3::UnitZ());
  expect_no_contact(cyl, Vec3(0.06, 0.0, 0.0));
  expect_no_contact(cyl, Vec3(0.0, 0.0, 0.201));
  expect_no_contact(cyl, Vec3(0.0, 0.0, 0.0), 0.03);  // 0.05 deep
  const Mat3 Q = rotation_xyz(0.5, 1.0, 0.2);
  const Vec3 c(0.3, 0.2, 0.1);
  const Cylinder tilted(c, Q.col(2), 0.05, 0.2);
  expect_contact(tilted, c + Q * Vec3(0.045, 0.0, 0.1), 0.005, Q.col(0));
  expect_bounds_contain_contacts(tilted, c, 0.25, 0.1);
  (void)R;
}

TEST(ContactShapes, DiskFaceTorusEdgeAndSide) {
  const double R = 0.0762, re = 0.0127;
  const Disk disk(Vec3::Zero(), Vec3::UnitX(), R, re, 0.2);
  // Flat face: depth -(p - c).n.
  expect_contact(disk, Vec3(-0.008, 0.02, 0.01), 0.008, Vec3::UnitX());
  expect_contact(disk, Vec3(-0.003, 0.0, R - re), 0.003, Vec3::UnitX());
  // Torus edge: from the core circle (radius R - re, re behind the face).
  {
    const double rho = 0.07, z = -0.002;
    const double dr = rho - (R - re), dz = z + re;
    const Vec3 er = Vec3(0.0, 0.6, 0.8);
    const Vec3 p = z * Vec3::UnitX() + rho * er;
    expect_contact(disk, p, re - std::hypot(dr, dz),
                   (dz * Vec3::UnitX() + dr * er) / std::hypot(dr, dz));
  }
  // Behind the core plane: the side of the cylinder.
  expect_contact(disk, Vec3(-0.05, 0.075, 0.0), R - 0.075, Vec3::UnitY());
  expect_no_contact(disk, Vec3(0.001, 0.0, 0.0));       // in front
  expect_no_contact(disk, Vec3(-0.005, 0.08, 0.0));     // beside
  expect_no_contact(disk, Vec3(-0.0005, 0.0755, 0.0));  // outside the rounded edge
  expect_no_contact(disk, Vec3(-0.06, 0.0, 0.0));       // 0.06 deep > 0.05
  const Mat3 Q = rotation_xyz(0.3, -0.6, 0.9);
  const Vec3 c(0.2, -0.1, 0.4);
  const Disk tilted(c, Q.col(0), R, re, 0.2);
  expect_contact(tilted, c + Q * Vec3(-0.008, 0.02, 0.01), 0.008, Q.col(0));
  expect_bounds_contain_contacts(tilted, c, 0.25, 0.05);
}

// ----------------------------------------------------------------------------------------------
// 2. The law

TEST(ContactLawTest, CycleDissipatesEtaTimesLoadingEnergy) {
  ContactLaw law;
  law.loading = forces::Curve({0.0, 0.005, 0.01, 0.02}, {0.0, 1e4, 5e4, 2e5});
  law.unloading = 0.6;
  law.damping = 0.0;
  law.validate("test");
  const double A = 0.01;  // m^2
  // 0 -> 15 mm -> 6 mm -> 15 mm -> 0, history updated every step as the integrator would.
  const std::vector<double> path{0.0, 0.015, 0.006, 0.015, 0.0};
  const int n = 20000;
  double dm = 0.0, work_in = 0.0, work_out = 0.0, stored_max = 0.0;
  double d = 0.0, sigma_prev = law.normal_stress(0.0, 0.0, 0.0);
  for (size_t leg = 0; leg + 1 < path.size(); ++leg) {
    for (int i = 1; i <= n; ++i) {
      const double d_new = path[leg] + (path[leg + 1] - path[leg]) * i / n;
      const double s = law.normal_stress(d_new, 0.0, dm);
      EXPECT_GE(s, 0.0);
      const double w = 0.5 * (sigma_prev + s) * A * (d_new - d);  // trapezoid, J
      (w > 0.0 ? work_in : work_out) += std::abs(w);
      stored_max = std::max(stored_max, work_in);
      // Never more returned than put in so far.
      ASSERT_LE(work_out, work_in + 1e-9) << "d = " << d_new;
      d = d_new;
      sigma_prev = s;
      dm = std::max(dm, d);  // update_history
    }
  }
  const double dmax = 0.015;
  // integral_0^dm g by the trapezoid rule on the curve itself (and Curve::energy agrees).
  double integral = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double a = dmax * (i - 1) / n, b = dmax * i / n;
    integral += 0.5 * (law.loading.value(a) + law.loading.value(b)) * (b - a);
  }
  EXPECT_NEAR(integral, law.loading.energy(dmax), 1e-6 * integral);
  const double dissipated = work_in - work_out;
  EXPECT_NEAR(dissipated, law.unloading * A * integral, 1e-4 * A * integral);
  EXPECT_LT(work_out, work_in);
}

TEST(ContactLawTest, NeverAdhesiveAndDampingRampsIn) {
  ContactLaw law = linear_law(1e6, 2e4);
  law.damping_depth = 1e-3;
  // Out of contact nothing, whatever the rate.
  EXPECT_EQ(law.normal_stress(0.0, 5.0, 0.0), 0.0);
  EXPECT_EQ(law.normal_stress(-1e-3, 5.0, 0.0), 0.0);
  // Withdrawing fast: damping would pull, the stress is clipped at zero.
  EXPECT_EQ(law.normal_stress(1e-3, -10.0, 0.0), 0.0);
  for (double dd : {-20.0, -1.0, 0.0, 1.0, 20.0})
    for (double d : {1e-6, 1e-4, 1e-3, 5e-3}) EXPECT_GE(law.normal_stress(d, dd, 0.0), 0.0);
  // Touching at 4 m/s: no jump (linear in d below d_c), full damping beyond d_c.
  EXPECT_NEAR(law.normal_stress(1e-9, 4.0, 0.0), 1e6 * 1e-9 + 2e4 * 4.0 * 1e-6, 1e-9);
  EXPECT_LT(law.normal_stress(1e-9, 4.0, 0.0), 1.0);  // Pa: continuous at touch
  EXPECT_NEAR(law.normal_stress(5e-4, 4.0, 0.0), 500.0 + 0.5 * 8e4, 1e-6);
  EXPECT_NEAR(law.normal_stress(2e-3, 4.0, 0.0), 2000.0 + 8e4, 1e-6);
  // Elastic part with history: the turning point and the residual penetration.
  law.unloading = 0.5;
  EXPECT_NEAR(law.elastic(0.01, 0.01), 1e4, 1e-9);
  EXPECT_EQ(law.elastic(0.005, 0.01), 0.0);
  EXPECT_NEAR(law.elastic(0.0075, 0.01), 1e6 * 0.0025 / 0.5, 1e-9);
  EXPECT_NEAR(law.elastic(0.012, 0.01), 1.2e4, 1e-9);  // beyond d_m: loading
}

// ----------------------------------------------------------------------------------------------
// 3. A block comes to rest on a plane: the contact carries its weight.

TEST(ContactDynamics, DroppedBlockComesToRestCarryingItsWeight) {
  Block b = make_block(5);
  const ContactLaw law = linear_law(1e6, 1e4);  // d_static = 98.1 / (1e6 * 0.04) = 2.45 mm
  const SkinContact contact("block.ground", b.nodes, {}, ground(), -1, law);
  ContactHistory hist = contact.initial_history();
  const Vec3 a0(0.0, 0.0, kG);
  sim::MultibodySystem sys(b.model, a0, contact_loads(contact, hist));
  Eigen::VectorXd q = b.model.neutral_configuration(), v = Eigen::VectorXd::Zero(b.model.nv);
  q[2] = Block::kHalf + 0.003;  // 3 mm above the plane
  sim::IntegratorOptions opt;
  opt.rtol = 1e-8;
  opt.atol = 1e-10;
  const Eigen::VectorXd y =
      run(sys, contact, hist, sys.pack(q, v), 1.5, 1e-3, opt, [](double, const auto&) {});
  const ContactResult res = resultant(b.model, contact, hist, sys, y);
  const double weight = Block::kMass * kG;
  EXPECT_NEAR(res.force.z(), weight, 0.01 * weight);
  EXPECT_NEAR(res.force.head<2>().norm(), 0.0, 1e-6 * weight);
  EXPECT_EQ(res.active, 25);
  EXPECT_NEAR(res.max_depth, weight / (1e6 * Block::kFace), 1e-5);
  EXPECT_LT(sys.v_of(y).norm(), 1e-3);  // at rest
  // The moment about the base origin of a centred, level block: zero.
  EXPECT_LT(res.moment.norm(), 1e-3);
}

// ----------------------------------------------------------------------------------------------
// 4. Energy: hysteresis only dissipates.

TEST(ContactDynamics, HysteresisNeverAddsEnergy) {
  Block b = make_block(5);
  ContactLaw law = linear_law(1e6, 0.0);
  law.unloading = 0.5;
  const SkinContact contact("block.ground", b.nodes, {}, ground(), -1, law);
  ContactHistory hist = contact.initial_history();
  const Vec3 a0(0.0, 0.0, kG);
  sim::MultibodySystem sys(b.model, a0, contact_loads(contact, hist));
  Eigen::VectorXd q = b.model.neutral_configuration(), v = Eigen::VectorXd::Zero(b.model.nv);
  q[2] = Block::kHalf + 0.005;  // 5 mm drop: 0.49 J at touch
  const Eigen::VectorXd y0 = sys.pack(q, v);
  const double E0 = sys.energy(y0);
  sim::IntegratorOptions opt;
  opt.rtol = 1e-9;
  opt.atol = 1e-12;
  double E_max = E0, E_end = E0;
  int contact_steps = 0;
  run(sys, contact, hist, y0, 0.5, 2e-4, opt, [&](double, const Eigen::VectorXd& y) {
    const double E = sys.energy(y);
    E_max = std::max(E_max, E);
    E_end = E;
    contact_steps += resultant(b.model, contact, hist, sys, y).active > 0;
  });
  EXPECT_GT(contact_steps, 100);
  EXPECT_LE(E_max, E0 + 1e-6) << "mechanical energy rose above its initial value";
  // First compression: K d^2/2 = m g (h + d) with K = 4e4 N/m gives d = 7.98 mm and 1.27 J
  // stored; half of it is lost on unloading, more than the 0.49 J of the drop: the block stays
  // down, the mechanical energy ends well below E0 (at least 0.3 J lower).
  EXPECT_LT(E_end, E0 - 0.3);
}

// ----------------------------------------------------------------------------------------------
// 5. Friction on an incline (gravity tilted by theta about y).

namespace {

// Slides the block on a horizontal plane under gravity tilted by theta about y; reports the x
// position (m) and velocity (m/s) of its bottom face centre (the contact point: the tilt of the
// block under the friction moment does not move it) and the centre-of-mass velocity, at t_mid
// and t_end. Normal damping 4e4 Pa s/m: the rocking mode on the contact (4 Hz) is damped at about
// 60 % of critical, so the start-up transient dies out within 0.3 s.
struct Slide {
  double x_mid = 0.0, v_mid = 0.0, x_end = 0.0, v_end = 0.0;  // bottom face centre
  double vc_mid = 0.0, vc_end = 0.0;                          // centre of mass
};

Slide slide(double theta, double mu, double vr, double t_mid, double t_end) {
  Block b = make_block(5);
  ContactLaw law = linear_law(1e6, 4e4, mu);
  law.slip_velocity = vr;
  const SkinContact contact("block.incline", b.nodes, {}, ground(), -1, law);
  ContactHistory hist = contact.initial_history();
  const Vec3 g = kG * Vec3(std::sin(theta), 0.0, -std::cos(theta));
  sim::MultibodySystem sys(b.model, base_acceleration(g), contact_loads(contact, hist));
  Eigen::VectorXd q = b.model.neutral_configuration(), v = Eigen::VectorXd::Zero(b.model.nv);
  // Start at the static normal depth so that the normal transient is small.
  q[2] = Block::kHalf - Block::kMass * kG * std::cos(theta) / (1e6 * Block::kFace);
  sim::IntegratorOptions opt;
  opt.rtol = 1e-8;
  opt.atol = 1e-11;
  Slide s{};
  Data data(b.model);
  const Vec3 bottom(0.0, 0.0, -Block::kHalf);
  run(sys, contact, hist, sys.pack(q, v), t_end, 1e-3, opt,
      [&](double t, const Eigen::VectorXd& y) {
        forward_kinematics(b.model, data, sys.q_of(y), sys.v_of(y));
        const double x = point_position(data, 0, bottom).x();
        const double vx = point_velocity(data, 0, bottom).x();
        const double vcom = sys.v_of(y)[0];
        if (std::abs(t - t_mid) < 1e-9) {
          s.x_mid = x;
          s.v_mid = vx;
          s.vc_mid = vcom;
        }
        s.x_end = x;
        s.v_end = vx;
        s.vc_end = vcom;
      });
  return s;
}

}  // namespace

TEST(ContactDynamics, BelowFrictionAngleCreepsAtTheRegularisedRate) {
  const double mu = 0.4, vr = 1e-3;
  const double r = 0.7;  // tan(theta) / mu
  const double theta = std::atan(r * mu);
  // Steady creep: mu N v / sqrt(v^2 + vr^2) = m g sin(theta), N = m g cos(theta), so
  // v_c = vr r / sqrt(1 - r^2) = 0.98 mm/s (the header's vr tan(theta) / mu is the small-r limit).
  const double vc = vr * r / std::sqrt(1.0 - r * r);
  const Slide s = slide(theta, mu, vr, 0.5, 1.0);
  // Over the first 0.5 s the contact point moves less than v_c t plus 10 % (the start-up).
  EXPECT_GT(s.x_mid, 0.0);
  EXPECT_LT(s.x_mid, 1.1 * vc * 0.5);
  // From 0.5 s to 1 s it creeps at v_c.
  EXPECT_NEAR((s.x_end - s.x_mid) / 0.5, vc, 0.03 * vc);
  EXPECT_NEAR(s.v_end, vc, 0.03 * vc);
  EXPECT_NEAR(s.vc_end, vc, 0.03 * vc);
}

TEST(ContactDynamics, AboveFrictionAngleSlidesAtCoulombDeceleration) {
  const double mu = 0.4, vr = 1e-3;
  const double theta = std::atan(1.5 * mu);
  const Slide s = slide(theta, mu, vr, 0.3, 0.6);
  const double a = (s.vc_end - s.vc_mid) / 0.3;
  const double expected = kG * (std::sin(theta) - mu * std::cos(theta));
  EXPECT_NEAR(a, expected, 0.02 * expected);
  EXPECT_GT(s.v_end, 0.5);  // m/s: clearly sliding (|v| >> v_r)
}

// ----------------------------------------------------------------------------------------------
// 6. Momentum: a hub impactor on a prismatic joint strikes a free block.

TEST(ContactDynamics, HubImpactConservesAxialMomentum) {
  ModelBuilder mb;
  mb.add_body(cube_spec("block", Block::kMass, Block::kHalf));  // body 0, centred at the origin
  BodySpec hub;
  hub.name = "impactor";
  hub.joint = JointType::Prismatic;
  hub.axis = Vec3::UnitX();
  hub.placement = Transform::translation(Vec3(-0.1 - 0.002, 0.0, 0.0));  // face 2 mm away
  hub.inertia = Inertia::from_com(23.4, Vec3(-0.1, 0.0, 0.0), 0.1 * Mat3::Identity());
  const int impactor = mb.add_body(hub);
  const Model model = mb.build();
  NodeSet nodes;
  add_face_nodes(nodes, 0, 0, Block::kHalf, 9);  // face x = -0.1, normal -x
  ContactLaw law = linear_law(1e8, 1e4, 0.4);
  law.unloading = 0.5;
  const auto disk = std::make_shared<Disk>(Vec3::Zero(), Vec3::UnitX());  // in the hub's frame
  const SkinContact contact("block.hub", nodes, {}, disk, impactor, law);
  ContactHistory hist = contact.initial_history();
  sim::MultibodySystem sys(model, Vec3::Zero(), contact_loads(contact, hist));
  Eigen::VectorXd q = model.neutral_configuration(), v = Eigen::VectorXd::Zero(model.nv);
  v[model.v_index[static_cast<size_t>(impactor)]] = 4.3;
  const Eigen::VectorXd y0 = sys.pack(q, v);
  const double P0 = sys.momentum(y0).lin.x();
  EXPECT_NEAR(P0, 23.4 * 4.3, 1e-12);
  sim::IntegratorOptions opt;
  opt.method = sim::Method::ArkodeErk;  // explicit RK: linear invariants exact up to rounding
  opt.rtol = 1e-8;
  opt.atol = 1e-10;
  double worst = 0.0, peak = 0.0;
  int active_max = 0;
  const Eigen::VectorXd y =
      run(sys, contact, hist, y0, 0.03, 1e-4, opt, [&](double, const Eigen::VectorXd& yy) {
        worst = std::max(worst, std::abs(sys.momentum(yy).lin.x() - P0));
        const ContactResult r = resultant(model, contact, hist, sys, yy);
        peak = std::max(peak, r.force.norm());
        active_max = std::max(active_max, r.active);
      });
  EXPECT_GT(peak, 1000.0);    // N: it did strike
  EXPECT_GT(active_max, 20);  // face and torus nodes
  EXPECT_LT(worst, 1e-6 * P0);
  // The block was pushed along +x; the impactor slowed.
  EXPECT_GT(sys.v_of(y)[0], 1.0);
  EXPECT_LT(sys.v_of(y)[model.v_index[static_cast<size_t>(impactor)]], 4.3);
}

// ----------------------------------------------------------------------------------------------
// 7. Friction direction and the split of a node's force over its carrying bodies.

TEST(ContactForces, FrictionOpposesSlidingAndSplitSumsToNodeForce) {
  ModelBuilder mb;
  BodySpec a = cube_spec("a", 1.0, 0.05), c = cube_spec("c", 2.0, 0.05);
  const int ia = mb.add_body(a), ic = mb.add_body(c);
  const Model model = mb.build();
  NodeSet nodes;
  const double w_a = 0.3, w_c = 0.7;
  nodes.nodes.push_back(
      {{ia, ic}, {w_a, w_c}, {Vec3(0.0, 0.0, -0.05), Vec3(0.01, 0.0, -0.05)}, 1e-3});
  const double mu = 0.5, vr = 0.01, k = 1e6;
  const SkinContact contact("node.ground", nodes, {}, ground(), -1, linear_law(k, 0.0, mu));
  Eigen::VectorXd q = model.neutral_configuration(), v = Eigen::VectorXd::Zero(model.nv);
  // Both bodies at z = 0.048 (the node 2 mm deep), body c 1 cm to the left so that both points
  // coincide; rotated a little about z; sliding at (0.3, -0.2) m/s.
  const Quat rot(Eigen::AngleAxisd(0.2, Vec3::UnitZ()));
  for (int i : {ia, ic}) {
    const int iq = model.q_index[static_cast<size_t>(i)],
              iv = model.v_index[static_cast<size_t>(i)];
    q.segment<3>(iq) = Vec3(0.2, 0.1, 0.048);
    q[iq + 3] = rot.w();
    q[iq + 4] = rot.x();
    q[iq + 5] = rot.y();
    q[iq + 6] = rot.z();
    v.segment<3>(iv) = Vec3(0.3, -0.2, 0.0);
  }
  q.segment<3>(model.q_index[static_cast<size_t>(ic)]) -= rot * Vec3(0.01, 0.0, 0.0);
  Data data(model);
  forward_kinematics(model, data, q, v);
  const Vec3 p = nodes.position(data, 0);
  EXPECT_NEAR(p.z(), -0.002, 1e-12);
  clear_external_forces(data);
  const ContactResult res = contact.apply(data, contact.initial_history());
  ASSERT_EQ(res.active, 1);
  const Vec3 vt(0.3, -0.2, 0.0);
  const double Fn = k * 0.002 * 1e-3;
  EXPECT_NEAR(res.force.z(), Fn, 1e-12);
  const Vec3 Ft(res.force.x(), res.force.y(), 0.0);
  EXPECT_NEAR(Ft.normalized().dot(-vt.normalized()), 1.0, 1e-12);  // opposes sliding
  EXPECT_NEAR(Ft.norm(), mu * Fn * vt.norm() / std::hypot(vt.norm(), vr), 1e-12);
  EXPECT_LT(Ft.norm(), mu * Fn);
  // The parts on the two bodies, back in base coordinates, sum to the node force, by weight.
  const Vec3 fa = data.R_base[static_cast<size_t>(ia)] * data.f_ext[static_cast<size_t>(ia)].lin;
  const Vec3 fc = data.R_base[static_cast<size_t>(ic)] * data.f_ext[static_cast<size_t>(ic)].lin;
  EXPECT_NEAR((fa - w_a * res.force).norm(), 0.0, 1e-12);
  EXPECT_NEAR((fc - w_c * res.force).norm(), 0.0, 1e-12);
  EXPECT_NEAR((fa + fc - res.force).norm(), 0.0, 1e-12);
  EXPECT_NEAR((res.moment - p.cross(res.force)).norm(), 0.0, 1e-12);
}

TEST(ContactShapes, PlaneSlabHoldsEveryPointTheQueryAccepts) {
  // Plane::slab: n.p within [lo, hi] for every point the query returns true for (over the
  // rectangle, beyond its sides and corners), and the range is not much wider than that.
  const Vec3 u = Vec3(1.0, 0.2, -0.1).normalized();
  const Vec3 v = u.cross(Vec3(0.1, 0.3, 1.0)).normalized().cross(u).normalized();
  const Plane plane(Vec3(0.4, -0.2, 0.3), u, v, 0.25, 0.15, 0.01);
  const double max_depth = 0.05;
  Vec3 n;
  double lo = 0.0, hi = 0.0;
  ASSERT_TRUE(plane.slab(max_depth, n, lo, hi));
  EXPECT_LT((n - plane.normal()).norm(), 1e-15);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> r(-1.0, 1.0);
  double zmin = 1e9, zmax = -1e9;
  int accepted = 0;
  SurfacePoint sp;
  for (int i = 0; i < 200000; ++i) {
    const Vec3 p = plane.origin() + 0.3 * r(rng) * u + 0.2 * r(rng) * v +
                   0.035 * (r(rng) - 0.4) * plane.normal();
    if (!plane.query(p, max_depth, sp)) continue;
    ++accepted;
    const double z = n.dot(p);
    EXPECT_GE(z, lo);
    EXPECT_LE(z, hi);
    zmin = std::min(zmin, z);
    zmax = std::max(zmax, z);
  }
  EXPECT_GT(accepted, 10000);
  EXPECT_LT(zmin - lo, 0.05 + 1e-6);
  EXPECT_LT(hi - zmax, 1e-3);
}

TEST(ContactForces, TheSlabPrefilterSkipsOnlyNodesOutOfContact) {
  // SkinContact skips the nodes whose blended normal component lies outside the plane's slab
  // before blending their positions: with the same plane behind a surface that offers no slab,
  // every result and every load on the bodies is the same, bit for bit, for nodes carried by two
  // bodies at random configurations, the plane on the base and on a body.
  class NoSlab final : public Surface {
   public:
    explicit NoSlab(std::shared_ptr<const Surface> s) : s_(std::move(s)) {}
    bool query(const Vec3& p, double d, SurfacePoint& out) const override {
      return s_->query(p, d, out);
    }
    void bounds(double d, Vec3& lo, Vec3& hi) const override { s_->bounds(d, lo, hi); }

   private:
    std::shared_ptr<const Surface> s_;
  };
  ModelBuilder mb = two_cubes();
  mb.add_body(cube_spec("plate", 5.0, 0.05));
  const Model model = mb.build();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  NodeSet nodes;
  for (int k = 0; k < 400; ++k) {
    NodeSet::Node n;
    const double w = 0.5 + 0.5 * u(rng);
    n.body = k % 3 == 0 ? std::vector<int>{1} : std::vector<int>{0, 1};
    n.weight = k % 3 == 0 ? std::vector<double>{1.0} : std::vector<double>{w, 1.0 - w};
    const Vec3 p(0.15 * u(rng), 0.15 * u(rng), 0.15 * u(rng));
    for (size_t i = 0; i < n.body.size(); ++i)
      n.local.push_back(p + 0.01 * Vec3(u(rng), u(rng), u(rng)) +
                        (n.body[i] == 1 ? Vec3(0.0, 0.0, -0.2) : Vec3::Zero()));
    n.area = 1e-4;
    nodes.nodes.push_back(n);
  }
  nodes.pack();
  const auto plane = std::make_shared<Plane>(Vec3(0.0, 0.0, 0.05), Vec3(1.0, 0.1, 0.0).normalized(),
                                             Vec3(-0.1, 1.0, 0.2).normalized(), 0.3, 0.2, 0.01);
  const auto plain = std::make_shared<NoSlab>(plane);
  int active = 0;
  for (int body : {-1, 2}) {
    const SkinContact with("slab", nodes, {}, plane, body, linear_law(1e6, 1e3, 0.4));
    const SkinContact without("no slab", nodes, {}, plain, body, linear_law(1e6, 1e3, 0.4));
    for (int trial = 0; trial < 40; ++trial) {
      Eigen::VectorXd q = model.neutral_configuration(), v(model.nv);
      for (Eigen::Index i = 0; i < q.size(); ++i) q[i] += 0.1 * u(rng);
      q.segment<3>(model.q_index[0]) = Vec3(0.05 * u(rng), 0.05 * u(rng), 0.1 * u(rng));
      normalize_configuration(model, q);
      for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = u(rng);
      Data d1(model);
      forward_kinematics(model, d1, q, v);
      Data d2 = d1;
      clear_external_forces(d1);
      clear_external_forces(d2);
      const ContactResult r1 = with.apply(d1, with.initial_history());
      const ContactResult r2 = without.apply(d2, without.initial_history());
      EXPECT_EQ(r1.active, r2.active);
      EXPECT_EQ(r1.force, r2.force);
      EXPECT_EQ(r1.moment, r2.moment);
      for (int b = 0; b < model.nbodies; ++b)
        EXPECT_EQ(d1.f_ext[static_cast<size_t>(b)].vec(), d2.f_ext[static_cast<size_t>(b)].vec());
      active += r1.active;
    }
  }
  EXPECT_GT(active, 200);  // contacts were there to lose
}

TEST(ContactForces, SurfaceOnABodyGetsTheReaction) {
  // A plate (the surface) on a free body and a node on another: equal and opposite loads, and the
  // normal rate includes the surface body's velocity.
  ModelBuilder mb;
  const int inode = mb.add_body(cube_spec("node_body", 1.0, 0.05));
  const int iplate = mb.add_body(cube_spec("plate", 5.0, 0.05));
  const Model model = mb.build();
  NodeSet nodes;
  nodes.nodes.push_back({{inode}, {1.0}, {Vec3::Zero()}, 1e-3});
  const auto plate =
      std::make_shared<Plane>(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY(), 0.5, 0.5, 0.01);
  const double k = 1e6, c = 1e3;
  const SkinContact contact("node.plate", nodes, {}, plate, iplate, linear_law(k, c, 0.0));
  Eigen::VectorXd q = model.neutral_configuration(), v = Eigen::VectorXd::Zero(model.nv);
  const auto qi = [&](int b) { return model.q_index[static_cast<size_t>(b)]; };
  const auto vi = [&](int b) { return model.v_index[static_cast<size_t>(b)]; };
  q.segment<3>(qi(inode)) = Vec3(0.1, 0.0, 1.0 - 0.003);
  q.segment<3>(qi(iplate)) = Vec3(0.0, 0.0, 1.0);
  // Both move down at 2 m/s: no relative rate, no damping.
  v[vi(inode) + 2] = -2.0;
  v[vi(iplate) + 2] = -2.0;
  Data data(model);
  forward_kinematics(model, data, q, v);
  clear_external_forces(data);
  ContactResult res = contact.apply(data, contact.initial_history());
  ASSERT_EQ(res.active, 1);
  EXPECT_NEAR(res.force.z(), k * 0.003 * 1e-3, 1e-12);
  const auto lin = [&](int b) {
    return Vec3(data.R_base[static_cast<size_t>(b)] * data.f_ext[static_cast<size_t>(b)].lin);
  };
  EXPECT_NEAR((lin(inode) + lin(iplate)).norm(), 0.0, 1e-15);
  // The plate moving up at 1 m/s: rate 1 m/s, damping c * 1 on top.
  v[vi(iplate) + 2] = 1.0;
  v[vi(inode) + 2] = 0.0;
  forward_kinematics(model, data, q, v);
  clear_external_forces(data);
  res = contact.apply(data, contact.initial_history());
  EXPECT_NEAR(res.force.z(), (k * 0.003 + c * 1.0) * 1e-3, 1e-12);
}

// ----------------------------------------------------------------------------------------------
// 8. Data file, JSON and validation

TEST(ContactLawIo, ReadsTheSkinLaw) {
  const ContactLaw skin = read_contact_law(data_file("contact/skin.json"));
  EXPECT_FALSE(skin.source.empty());
  EXPECT_GT(skin.unloading, 0.4);
  EXPECT_LT(skin.unloading, 0.8);
  EXPECT_GT(skin.friction, 0.2);
  EXPECT_LT(skin.friction, 0.6);
  EXPECT_EQ(skin.max_depth, 0.05);
  EXPECT_EQ(skin.slip_velocity, 0.002);  // SOURCE.md: lowered from 0.01 (creep at rest)
  // The hub: about 2 kN over the 152 mm face at about 8 mm penetration (Happee et al. 1998).
  const double face = std::numbers::pi * 0.0762 * 0.0762;
  EXPECT_GT(skin.loading.value(0.008) * face, 1600.0);
  EXPECT_LT(skin.loading.value(0.008) * face, 2400.0);
  // Seated: ~600 N over 0.05-0.1 m^2 gives a few mm.
  for (double area : {0.05, 0.1}) {
    const double d = skin.loading.inverse(600.0 / area);
    EXPECT_GT(d, 0.001) << area;
    EXPECT_LT(d, 0.006) << area;
  }
  // Stiffening: the secant stiffness grows with penetration.
  double prev = 0.0;
  for (double d = 0.002; d <= 0.03; d += 0.002) {
    const double secant = skin.loading.value(d) / d;
    EXPECT_GT(secant, prev) << d;
    prev = secant;
  }
}

TEST(ContactLawIo, RejectsUnknownAndMissingKeys) {
  const nlohmann::json good = nlohmann::json::parse(R"({
    "stress_penetration": {"penetration_m": [0, 0.01, 0.02], "stress_pa": [0, 1e4, 5e4]},
    "unloading": 0.5, "damping_pa_s_per_m": 1000, "damping_depth_m": 0.002, "friction": 0.4,
    "slip_velocity_m_per_s": 0.01, "max_depth_m": 0.05, "source": "test"})");
  const ContactLaw law = contact_law_from_json(good, "seat.cushion.law");
  EXPECT_EQ(law.unloading, 0.5);
  EXPECT_EQ(law.damping, 1000.0);
  EXPECT_EQ(law.damping_depth, 0.002);
  EXPECT_EQ(law.friction, 0.4);
  EXPECT_NEAR(law.loading.value(0.01), 1e4, 1e-9);
  auto message = [](const nlohmann::json& j) {
    try {
      contact_law_from_json(j, "seat.cushion.law");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no exception)");
  };
  nlohmann::json typo = good;
  typo.erase("friction");
  typo["frction"] = 0.4;
  EXPECT_THAT(message(typo), HasSubstr("unknown key 'frction'"));
  EXPECT_THAT(message(typo), HasSubstr("seat.cushion.law"));
  nlohmann::json inner = good;
  inner["stress_penetration"]["stress_kpa"] = {0, 1, 2};
  EXPECT_THAT(message(inner), HasSubstr("unknown key 'stress_kpa'"));
  nlohmann::json missing = good;
  missing.erase("max_depth_m");
  EXPECT_THAT(message(missing), HasSubstr("missing key 'max_depth_m'"));
  nlohmann::json wrong = good;
  wrong["unloading"] = "half";
  EXPECT_THAT(message(wrong), HasSubstr("unloading"));
  nlohmann::json bad = good;
  bad["friction"] = -1;
  EXPECT_THAT(message(bad), HasSubstr("seat.cushion.law.friction = -1: must be >= 0"));
  nlohmann::json curve = good;
  curve["stress_penetration"]["stress_pa"] = {0, 2e4, 1e4};
  EXPECT_THAT(message(curve), HasSubstr("stress_penetration"));
}

TEST(ContactLawIo, ValidateNamesTheField) {
  const ContactLaw good = linear_law(1e5, 10.0, 0.3);
  EXPECT_NO_THROW(good.validate("x"));
  auto message = [](const ContactLaw& l) {
    try {
      l.validate("seat.cushion.law");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(no exception)");
  };
  ContactLaw l = good;
  l.friction = -1.0;
  EXPECT_EQ(message(l), "seat.cushion.law.friction = -1: must be >= 0");
  l = good;
  l.unloading = 1.0;
  EXPECT_THAT(message(l), HasSubstr("seat.cushion.law.unloading = 1"));
  l = good;
  l.damping = -2.0;
  EXPECT_THAT(message(l), HasSubstr("seat.cushion.law.damping = -2"));
  l = good;
  l.damping_depth = 0.0;
  EXPECT_THAT(message(l), HasSubstr("seat.cushion.law.damping_depth = 0"));
  l = good;
  l.slip_velocity = 0.0;
  EXPECT_THAT(message(l), HasSubstr("seat.cushion.law.slip_velocity = 0"));
  l = good;
  l.max_depth = -0.1;
  EXPECT_THAT(message(l), HasSubstr("seat.cushion.law.max_depth = -0.1"));
  l = good;
  l.loading = forces::Curve();
  EXPECT_THAT(message(l), HasSubstr("seat.cushion.law.loading"));
  // SkinContact names the pair.
  NodeSet nodes;
  nodes.nodes.push_back({{0}, {1.0}, {Vec3::Zero()}, 1e-3});
  l = good;
  l.friction = -1.0;
  try {
    SkinContact("seat.cushion", nodes, {}, ground(), -1, l);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("seat.cushion.law.friction"));
  }
  EXPECT_THROW(SkinContact("seat.cushion", nodes, {1}, ground(), -1, good), std::invalid_argument);
  const SkinContact ok("seat.cushion", nodes, {}, ground(), -1, good);
  Data data(make_block().model);
  ContactHistory wrong{std::vector<double>(3, 0.0)};
  EXPECT_THROW(ok.apply(data, wrong), std::invalid_argument);
}

// ----------------------------------------------------------------------------------------------
// 7. A packed node set (NodeSet::pack) gives the positions, velocities and forces of the nodes'
// own carrier lists bit for bit, also for nodes carried by several bodies.

TEST(NodeSetTest, PackedCarriersGiveTheSameResultsBitForBit) {
  ModelBuilder mb = two_cubes();
  const Model model = mb.build();
  Data d(model);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd q = model.neutral_configuration(), v(model.nv);
  for (Eigen::Index i = 0; i < q.size(); ++i) q[i] += 0.3 * u(rng);
  normalize_configuration(model, q);
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = u(rng);
  forward_kinematics(model, d, q, v);
  NodeSet set;
  for (int k = 0; k < 20; ++k) {
    NodeSet::Node n;
    const double w = 0.5 + 0.5 * u(rng);
    n.body = k % 3 == 0 ? std::vector<int>{1} : std::vector<int>{0, 1};
    n.weight = k % 3 == 0 ? std::vector<double>{1.0} : std::vector<double>{w, 1.0 - w};
    for (size_t i = 0; i < n.body.size(); ++i) n.local.emplace_back(u(rng), u(rng), u(rng));
    n.area = 1e-4;
    set.nodes.push_back(n);
  }
  NodeSet packed = set;
  packed.pack();
  ASSERT_EQ(packed.first.size(), set.nodes.size() + 1);
  Data d1 = d, d2 = d;
  clear_external_forces(d1);
  clear_external_forces(d2);
  for (int k = 0; k < set.size(); ++k) {
    EXPECT_EQ(set.position(d, k), packed.position(d, k)) << k;
    EXPECT_EQ(set.velocity(d, k), packed.velocity(d, k)) << k;
    const Vec3 F(u(rng), u(rng), u(rng));
    set.add_force(d1, k, F);
    packed.add_force(d2, k, F);
  }
  for (int b = 0; b < model.nbodies; ++b)
    EXPECT_EQ(d1.f_ext[static_cast<size_t>(b)].vec(), d2.f_ext[static_cast<size_t>(b)].vec()) << b;
  // A node added after pack(): the table is not used (another node count), the lists are.
  packed.nodes.push_back(set.nodes.front());
  EXPECT_EQ(packed.position(d, set.size()), set.position(d, 0));
}
