// Contact between body parts (hbm/contact/internal.hpp): the convex hull, the three phases on two
// boxes (force = law x area along the face normal, strong third law), the pair checks, and the
// human model's default pairs (chin on chest).
#include "hbm/contact/internal.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/body/human.hpp"
#include "hbm/multibody/algorithms.hpp"

using namespace hbm;
using namespace hbm::contact;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The message of the std::invalid_argument that f throws ("" if none).
template <class F>
std::string invalid_argument_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Net force and moment (about the base origin), base coordinates, of all of data.f_ext.
Force net_external(const Data& data) {
  Force net;
  for (size_t i = 0; i < data.f_ext.size(); ++i) {
    const Force f = data.X_base[i].apply_inverse(data.f_ext[i]);
    net.ang += f.ang;
    net.lin += f.lin;
  }
  return net;
}

// ---------------------------------------------------------------------------------------------
// Convex hull

TEST(ConvexHull, CubeCornersAndInteriorPoints) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) {
    pts.emplace_back((i & 1) ? 0.3 : -0.1, (i & 2) ? 0.2 : -0.2, (i & 4) ? 0.5 : 0.1);
  }
  // Interior points, and points on the faces and edges (not hull vertices).
  for (int i = 0; i < 200; ++i) {
    const double a = std::sin(1.7 * i), b = std::cos(2.3 * i), c = std::sin(0.9 * i + 1.0);
    pts.emplace_back(0.1 + 0.2 * a * 0.99, 0.2 * b * 0.99, 0.3 + 0.2 * c * 0.99);
  }
  pts.emplace_back(0.1, 0.2, 0.3);   // on the face y = 0.2
  pts.emplace_back(0.3, 0.0, 0.1);   // on an edge
  pts.emplace_back(-0.1, 0.0, 0.3);  // on the face x = -0.1
  const ConvexHull h = convex_hull(pts, 3, "cube");
  EXPECT_EQ(h.body, 3);
  EXPECT_EQ(h.vertices.size(), 8U);
  ASSERT_GE(h.planes.size(), 6U);
  const Vec3 centre(0.1, 0.0, 0.3);
  for (const auto& pl : h.planes) {
    EXPECT_NEAR(pl.head<3>().norm(), 1.0, 1e-12);
    EXPECT_LT(pl.head<3>().dot(centre) + pl[3], -0.19);  // outward: the centre is 0.2 inside
    // Each plane is one of the cube's six faces.
    const Vec3 n = pl.head<3>().cwiseAbs();
    EXPECT_NEAR(n.maxCoeff(), 1.0, 1e-12);
  }
  for (const Vec3& p : pts) {
    for (const auto& pl : h.planes) EXPECT_LE(pl.head<3>().dot(p) + pl[3], 1e-12);
  }
  for (const Vec3& v : h.vertices) {
    EXPECT_NEAR(std::abs(v.x() - 0.1), 0.2, 1e-15);
    EXPECT_NEAR(std::abs(v.y()), 0.2, 1e-15);
    EXPECT_NEAR(std::abs(v.z() - 0.3), 0.2, 1e-15);
  }
}

TEST(ConvexHull, DegenerateInputThrows) {
  std::vector<Vec3> flat;
  for (int i = 0; i < 20; ++i) flat.emplace_back(0.01 * i, std::sin(i), 0.25);
  const std::string msg = invalid_argument_of([&] { convex_hull(flat, 0, "flat points"); });
  EXPECT_NE(msg.find("flat points"), std::string::npos) << msg;
  EXPECT_NE(msg.find("coplanar"), std::string::npos) << msg;
  const std::vector<Vec3> three = {Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()};
  EXPECT_NE(invalid_argument_of([&] { convex_hull(three, 0, "three"); }).find("three"),
            std::string::npos);
  std::vector<Vec3> line;
  for (int i = 0; i < 10; ++i) line.emplace_back(i, 2.0 * i, 0.0);
  EXPECT_NE(invalid_argument_of([&] { convex_hull(line, 0, "line"); }).find("collinear"),
            std::string::npos);
}

// The mid phase's separating-axis test gives GJK's answer wherever it answers: over random
// placements of two boxes (sizes 2-30 cm, some rotated about one axis only, so that edges are
// parallel), kApart never where GJK finds the boxes within the margin, kMeet never where GJK finds
// them apart; and it leaves few placements to GJK.
TEST(InternalContactMidPhase, TheSeparatingAxisTestAgreesWithGjk) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto box_hull = [&](int body) {
    const Vec3 e(0.01 + 0.14 * (u(rng) + 1.0) / 2, 0.01 + 0.14 * (u(rng) + 1.0) / 2,
                 0.01 + 0.14 * (u(rng) + 1.0) / 2);
    std::vector<Vec3> corners;
    for (int k = 0; k < 8; ++k)
      corners.emplace_back(k & 1 ? e.x() : -e.x(), k & 2 ? e.y() : -e.y(), k & 4 ? e.z() : -e.z());
    const Vec3 shift(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    for (Vec3& c : corners) c += shift;
    return convex_hull(corners, body, "box");
  };
  const auto rotation = [&](bool one_axis) {
    if (one_axis) return Mat3(Eigen::AngleAxisd(3.2 * u(rng), Vec3::UnitZ()));
    Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
    if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
    return Mat3(q.normalized());
  };
  constexpr double kMargin = 0.01;
  int counts[3] = {0, 0, 0};
  for (int trial = 0; trial < 20000; ++trial) {
    const ConvexHull a = box_hull(0), b = box_hull(1);
    const bool one_axis = trial % 4 == 0;
    const Mat3 Ra = rotation(one_axis), Rb = rotation(one_axis);
    const Vec3 oa(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng)), ob = Vec3::Zero();
    const detail::BoxOverlap sat = detail::box_overlap_sat(a, Ra, oa, kMargin, b, Rb, ob);
    const bool gjk = detail::box_overlap_gjk(a, Ra, oa, kMargin, b, Rb, ob);
    ++counts[static_cast<int>(sat)];
    if (sat == detail::BoxOverlap::kApart) {
      ASSERT_FALSE(gjk) << "trial " << trial;
    }
    if (sat == detail::BoxOverlap::kMeet) {
      ASSERT_TRUE(gjk) << "trial " << trial;
      // Without the margin GJK must find them meeting too (the SAT verdict is for the boxes).
      ASSERT_TRUE(detail::box_overlap_gjk(a, Ra, oa, 0.0, b, Rb, ob)) << "trial " << trial;
    }
  }
  EXPECT_GT(counts[0], 1000);
  EXPECT_GT(counts[1], 1000);
  EXPECT_LT(counts[2], 2000) << "the separating-axis test leaves too many placements open";
  std::printf("separating-axis test: %d apart, %d meet, %d left to GJK of 20000\n", counts[0],
              counts[1], counts[2]);
}

TEST(ConvexHull, SphereSamplesAreAllInsideAndHullVertices) {
  // Points on a sphere (all on the hull) plus the centre: every sphere point is a vertex.
  std::vector<Vec3> pts;
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(1.0 - z * z);
    const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
    pts.emplace_back(0.1 * r * std::cos(phi), 0.1 * r * std::sin(phi), 0.1 * z);
  }
  pts.emplace_back(Vec3::Zero());
  const ConvexHull h = convex_hull(pts, 0, "sphere");
  EXPECT_EQ(h.vertices.size(), static_cast<size_t>(n));
  for (const Vec3& p : pts) {
    for (const auto& pl : h.planes) EXPECT_LE(pl.head<3>().dot(p) + pl[3], 1e-12);
  }
  for (const auto& pl : h.planes) EXPECT_LT(pl[3], 0.0);  // the centre is inside every face
}

TEST(ConvexHull, EachCellsCandidatePlanesGiveTheExactLargestDistance) {
  // The narrow phase's grid (ConvexHull::cells): for points anywhere in the box, cell corners and
  // faces included, the largest signed plane distance over the point's cell's candidates is the
  // largest over all planes, bit for bit, with the same first plane; a cell without candidates has
  // the point outside; cell_outside never exceeds the point's true distance outside.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<Vec3> pts;
    const Vec3 semi(0.05 + 0.1 * std::abs(u(rng)), 0.05 + 0.1 * std::abs(u(rng)),
                    0.05 + 0.1 * std::abs(u(rng)));
    for (int i = 0; i < 40 + 40 * trial; ++i) {
      const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
      pts.push_back(semi.cwiseProduct(d) * (0.8 + 0.2 * std::abs(u(rng))));
    }
    const ConvexHull h = convex_hull(pts, 0, "ellipsoid samples");
    ASSERT_EQ(h.cell_first.size(), static_cast<size_t>(h.cells.prod()) + 1);
    int empty = 0, inside = 0;
    for (int n = 0; n < 20000; ++n) {
      Vec3 x;
      for (int a = 0; a < 3; ++a) {
        const double f = 0.5 * (1.0 + u(rng));
        // A quarter of the coordinates on a cell boundary (where rounding picks the cell).
        const double g = n % 4 == 0 ? std::round(f * h.cells[a]) / h.cells[a] : f;
        x[a] = h.lo[a] + g * (h.hi[a] - h.lo[a]);
      }
      double smax = -std::numeric_limits<double>::infinity();
      int first = -1;
      for (size_t p = 0; p < h.planes.size(); ++p) {
        const auto& pl = h.planes[p];
        const double s = pl[0] * x[0] + pl[1] * x[1] + pl[2] * x[2] + pl[3];
        if (s > smax) {
          smax = s;
          first = static_cast<int>(p);
        }
      }
      const auto c = static_cast<size_t>(h.cell_of(x));
      EXPECT_LE(h.cell_outside[c], std::max(smax, 0.0)) << "trial " << trial;
      if (h.cell_first[c] == h.cell_first[c + 1]) {
        ++empty;
        EXPECT_GT(smax, 0.0) << "a cell without candidates holds a point inside";
        continue;
      }
      double cmax = -std::numeric_limits<double>::infinity();
      int cfirst = -1;
      for (int i = h.cell_first[c]; i < h.cell_first[c + 1]; ++i) {
        const auto& pl = h.planes[h.cell_planes[static_cast<size_t>(i)]];
        const double s = pl[0] * x[0] + pl[1] * x[1] + pl[2] * x[2] + pl[3];
        if (s > cmax) {
          cmax = s;
          cfirst = h.cell_planes[static_cast<size_t>(i)];
        }
      }
      EXPECT_EQ(cmax, smax) << "trial " << trial << " point " << x.transpose();
      EXPECT_EQ(cfirst, first);
      inside += smax <= 0.0 ? 1 : 0;
    }
    EXPECT_GT(empty, 100);  // both kinds of cell were met
    EXPECT_GT(inside, 1000);
  }
}

// ---------------------------------------------------------------------------------------------
// Two boxes

// Three free bodies: boxA and boxB on the base, boxC on boxA (for the adjacency check). Each box
// is a cube of side 0.1 m centred at its body origin, with nodes on a 5 x 5 x 5 surface lattice.
struct Boxes {
  Model model;
  NodeSet nodes;
  static constexpr double kHalf = 0.05;  // m

  Boxes() {
    ModelBuilder b;
    const Inertia I = Inertia::from_com(1.0, Vec3::Zero(), 1e-3 * Mat3::Identity());
    b.add_body({"boxA", "", JointType::Free, "", Transform::Identity(), Vec3::UnitZ(), I});
    b.add_body({"boxB", "", JointType::Free, "", Transform::Identity(), Vec3::UnitZ(), I});
    b.add_body({"boxC", "boxA", JointType::Free, "", Transform::Identity(), Vec3::UnitZ(), I});
    model = b.build();
    for (int body = 0; body < 3; ++body) {
      for (int i = 0; i < 5; ++i) {
        for (int j = 0; j < 5; ++j) {
          for (int k = 0; k < 5; ++k) {
            if (i != 0 && i != 4 && j != 0 && j != 4 && k != 0 && k != 4) continue;
            NodeSet::Node n;
            n.body = {body};
            n.weight = {1.0};
            n.local = {Vec3(-kHalf + 0.025 * i, -kHalf + 0.025 * j, -kHalf + 0.025 * k)};
            n.area = 1e-4 * (1.0 + (i + 2 * j + 3 * k) % 3);  // distinct areas
            nodes.nodes.push_back(n);
          }
        }
      }
    }
  }

  // q with boxA at cA, boxB at cA + R dB (m, base coordinates), boxC far away, both rotated by R.
  Eigen::VectorXd q(const Vec3& cA, const Quat& R, const Vec3& dB) const {
    Eigen::VectorXd x = model.neutral_configuration();
    const auto set = [&](int body, const Vec3& p, const Quat& r) {
      const auto i = model.q_index[static_cast<size_t>(body)];
      x.segment<3>(i) = p;
      x.segment<4>(i + 3) << r.w(), r.x(), r.y(), r.z();
    };
    set(0, cA, R);
    set(1, cA + R * dB, R);
    set(2, Vec3(0.0, 0.0, 5.0), Quat::Identity());
    return x;
  }
};

TEST(InternalContact, BoxesApartNoForce) {
  const Boxes bx;
  const ContactLaw law = linear_law(1e6);
  const Quat R45(Eigen::AngleAxisd(45.0 * kDeg, Vec3::UnitZ()));
  const Eigen::VectorXd q0 = bx.q(Vec3::Zero(), Quat::Identity(), Vec3(1.0, 0.0, 0.0));
  const InternalContact ic(bx.model, bx.nodes, {{"boxA", "boxB"}}, law, q0);
  ASSERT_EQ(ic.pairs().size(), 1U);
  EXPECT_EQ(ic.pairs()[0].name, "boxA-boxB");
  EXPECT_EQ(ic.pairs()[0].nodes.size(), 98U);  // none inside boxB at q0
  EXPECT_EQ(ic.hulls()[0].vertices.size(), 8U);
  EXPECT_TRUE(ic.hulls()[2].vertices.empty());  // boxC takes no part
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(bx.model.nv);
  Data data(bx.model);

  // Far apart: not even the boxes overlap.
  forward_kinematics(bx.model, data, q0, v);
  InternalStats s = ic.apply(data, ic.initial_state());
  EXPECT_EQ(s.pairs_broad, 0);
  EXPECT_EQ(s.pairs_mid, 0);

  // Rotated by 45 degrees about z, 15 mm apart along their common x axis: the axis-aligned boxes
  // overlap, the hulls do not (GJK).
  const Eigen::VectorXd q1 = bx.q(Vec3(0.2, -0.1, 0.3), R45, Vec3(0.115, 0.0, 0.0));
  forward_kinematics(bx.model, data, q1, v);
  s = ic.apply(data, ic.initial_state());
  EXPECT_EQ(s.pairs_broad, 1);
  EXPECT_EQ(s.pairs_mid, 0);
  EXPECT_EQ(s.nodes_active, 0);
  for (const Force& f : data.f_ext) {
    EXPECT_EQ(f.lin.norm(), 0.0);
    EXPECT_EQ(f.ang.norm(), 0.0);
  }
}

TEST(InternalContact, BoxesOverlappingForcesAndThirdLaw) {
  const Boxes bx;
  const double k = 2e6;  // Pa/m
  const ContactLaw law = linear_law(k);
  const Eigen::VectorXd q0 = bx.q(Vec3::Zero(), Quat::Identity(), Vec3(1.0, 0.0, 0.0));
  const InternalContact ic(bx.model, bx.nodes, {{"boxA", "boxB"}}, law, q0);

  // Both rotated by R, boxB 5 mm into boxA's +x face and shifted by 1 cm along y and z (so that
  // no node of boxA lies on one of boxB's faces).
  const Quat R(Eigen::AngleAxisd(0.4, Vec3(1.0, 2.0, 3.0).normalized()));
  const double depth = 0.005;
  const Eigen::VectorXd q = bx.q(Vec3(0.3, -0.2, 0.5), R, Vec3(0.1 - depth, 0.01, 0.01));
  Data data(bx.model);
  forward_kinematics(bx.model, data, q, Eigen::VectorXd::Zero(bx.model.nv));
  const InternalStats s = ic.apply(data, ic.initial_state());
  EXPECT_EQ(s.pairs_broad, 1);
  EXPECT_EQ(s.pairs_mid, 1);
  EXPECT_EQ(s.nodes_active, 16);  // 4 x 4 nodes of boxA's +x face
  EXPECT_GE(s.nodes_tested, 16);

  // Expected: on each active node sigma A along boxB's -x face normal.
  const Vec3 n = R * Vec3(-1.0, 0.0, 0.0);
  Vec3 F_expected = Vec3::Zero();
  Vec3 M_expected = Vec3::Zero();  // about boxA's origin, base coordinates
  int active = 0;
  for (int j = 0; j < bx.nodes.size(); ++j) {
    const NodeSet::Node& nd = bx.nodes.nodes[static_cast<size_t>(j)];
    if (nd.body[0] != 0) continue;
    const Vec3& x = nd.local[0];
    if (x.x() < Boxes::kHalf - 1e-12 || x.y() < -0.049 || x.z() < -0.049) {
      continue;
    }
    ++active;
    const Vec3 F = k * depth * nd.area * n;
    F_expected += F;
    M_expected += (R * x).cross(F);
  }
  ASSERT_EQ(active, 16);
  const Force fA = data.X_base[0].apply_inverse(data.f_ext[0]);
  const Vec3 pA = data.p_base[0];
  EXPECT_LT((fA.lin - F_expected).norm(), 1e-9 * F_expected.norm());
  EXPECT_LT((fA.ang - pA.cross(fA.lin) - M_expected).norm(), 1e-9 * F_expected.norm());
  EXPECT_GT(F_expected.norm(), 1.0);

  // Strong third law: boxB carries the opposite, no net force or moment.
  const Force fB = data.X_base[1].apply_inverse(data.f_ext[1]);
  EXPECT_LT((fA.lin + fB.lin).norm(), 1e-9);
  const Force net = net_external(data);
  EXPECT_LT(net.lin.norm(), 1e-9);
  EXPECT_LT(net.ang.norm(), 1e-9);
  EXPECT_EQ(data.f_ext[2].lin.norm(), 0.0);

  // The history records the depth; the unloading branch then applies.
  InternalState st = ic.initial_state();
  ic.update_history(data, st);
  int recorded = 0;
  for (double d : st.pairs[0].max_depth) {
    if (d > 0.0) {
      EXPECT_NEAR(d, depth, 1e-12);
      ++recorded;
    }
  }
  EXPECT_EQ(recorded, 16);
  // Out of contact: cleared.
  forward_kinematics(bx.model, data, q0, Eigen::VectorXd::Zero(bx.model.nv));
  ic.update_history(data, st);
  EXPECT_EQ(st, ic.initial_state());
}

TEST(InternalContact, FrictionOpposesSlidingAndKeepsThirdLaw) {
  const Boxes bx;
  const ContactLaw law = linear_law(2e6, 0.0, 0.5);
  const Eigen::VectorXd q0 = bx.q(Vec3::Zero(), Quat::Identity(), Vec3(1.0, 0.0, 0.0));
  const InternalContact ic(bx.model, bx.nodes, {{"boxA", "boxB"}}, law, q0);
  const Eigen::VectorXd q = bx.q(Vec3::Zero(), Quat::Identity(), Vec3(0.095, 0.0, 0.0));
  Eigen::VectorXd v = Eigen::VectorXd::Zero(bx.model.nv);
  v[bx.model.v_index[0] + 1] = 1.0;  // boxA slides along +y at 1 m/s (>> the slip velocity)
  Data data(bx.model);
  forward_kinematics(bx.model, data, q, v);
  ic.apply(data, ic.initial_state());
  const Force fA = data.X_base[0].apply_inverse(data.f_ext[0]);
  EXPECT_LT(fA.lin.x(), 0.0);  // pushed out along -x
  EXPECT_NEAR(fA.lin.y() / fA.lin.x(), 0.5 * 1.0 / std::sqrt(1.0 + 1e-4), 1e-9);  // -mu |Fn|
  const Force net = net_external(data);
  EXPECT_LT(net.lin.norm(), 1e-9);
  EXPECT_LT(net.ang.norm(), 1e-9);
}

// A pair's own law (the chin on the chest's mechanism): the pair presses with its law, not the
// default; a law for a pair that is not listed is refused naming it.
TEST(InternalContact, PairLawReplacesTheDefaultForThatPair) {
  const Boxes bx;
  const Eigen::VectorXd q0 = bx.q(Vec3::Zero(), Quat::Identity(), Vec3(1.0, 0.0, 0.0));
  const double depth = 0.005;
  const Eigen::VectorXd q = bx.q(Vec3::Zero(), Quat::Identity(), Vec3(0.1 - depth, 0.01, 0.01));
  auto total_force = [&](const InternalContact& ic) {
    Data data(bx.model);
    forward_kinematics(bx.model, data, q, Eigen::VectorXd::Zero(bx.model.nv));
    ic.apply(data, ic.initial_state());
    return data.X_base[0].apply_inverse(data.f_ext[0]).lin.norm();
  };
  const InternalContact plain(bx.model, bx.nodes, {{"boxA", "boxB"}}, linear_law(1e6), q0);
  const InternalContact own(bx.model, bx.nodes, {{"boxA", "boxB"}}, linear_law(1e6), q0,
                            {{"boxA-boxB", linear_law(3e6)}});
  ASSERT_EQ(own.laws().size(), 2U);
  EXPECT_EQ(own.pairs()[0].law, 1);
  EXPECT_EQ(plain.pairs()[0].law, 0);
  const double f1 = total_force(plain), f3 = total_force(own);
  EXPECT_GT(f1, 0.0);
  EXPECT_NEAR(f3, 3.0 * f1, 1e-9 * f3);
  const std::string m = invalid_argument_of([&] {
    InternalContact(bx.model, bx.nodes, {{"boxA", "boxB"}}, linear_law(1e6), q0,
                    {{"boxC-boxB", linear_law(1e6)}});
  });
  EXPECT_NE(m.find("'boxC-boxB'"), std::string::npos) << m;
  EXPECT_NE(m.find("boxA-boxB"), std::string::npos) << m;
}

TEST(InternalContact, BadPairsThrowNamingThePair) {
  const Boxes bx;
  const Eigen::VectorXd q0 = bx.q(Vec3::Zero(), Quat::Identity(), Vec3(1.0, 0.0, 0.0));
  const auto msg = [&](const std::string& a, const std::string& b) {
    return invalid_argument_of([&] {
      InternalContact(bx.model, bx.nodes, {{a, b}}, linear_law(1e6), q0);
    });
  };
  const std::string adjacent = msg("boxA", "boxC");
  EXPECT_NE(adjacent.find("boxA-boxC"), std::string::npos) << adjacent;
  EXPECT_NE(adjacent.find("adjacent"), std::string::npos) << adjacent;
  const std::string adjacent2 = msg("boxC", "boxA");
  EXPECT_NE(adjacent2.find("boxC-boxA"), std::string::npos) << adjacent2;
  const std::string unknown = msg("boxA", "boxZ");
  EXPECT_NE(unknown.find("boxA-boxZ"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("boxZ"), std::string::npos) << unknown;
  const std::string same = msg("boxB", "boxB");
  EXPECT_NE(same.find("boxB-boxB"), std::string::npos) << same;
  EXPECT_NO_THROW(InternalContact(bx.model, bx.nodes, {{"boxC", "boxB"}}, linear_law(1e6), q0));
}

// ---------------------------------------------------------------------------------------------
// The human model

struct Human {
  body::HumanBody hb;
  NodeSet nodes;
  explicit Human(const anthropometry::BodySize& size = {anthropometry::Sex::Male, 1.74, 75.7,
                                                        0.92 / 1.74})
      : hb(body::build_human(size)) {
    for (size_t k = 0; k < hb.attachment.size(); ++k) {
      NodeSet::Node n;
      n.body = hb.attachment[k].body;
      n.weight = hb.attachment[k].weight;
      n.local = hb.attachment[k].local;
      n.area = hb.skin.areas[k];
      nodes.nodes.push_back(n);
    }
  }
};
const Human& human() {
  static const Human h;
  return h;
}

TEST(InternalContactHuman, ChinOnChest) {
  const Human& h = human();
  const Model& m = h.hb.model;
  const auto pairs = default_internal_pairs(m);
  ASSERT_FALSE(pairs.empty());
  EXPECT_EQ(pairs[0].first, "head");
  const Eigen::VectorXd q0 = m.neutral_configuration();
  const ContactLaw law = linear_law(1e6);
  const InternalContact ic(m, h.nodes, pairs, law, q0);
  ASSERT_EQ(ic.pairs().size(), pairs.size());
  EXPECT_EQ(ic.pairs()[0].name, "head-ribcage");
  EXPECT_EQ(ic.pairs()[0].body_b, m.body_index("ribcage"));
  EXPECT_GT(ic.hulls()[static_cast<size_t>(m.body_index("ribcage"))].vertices.size(), 20U);
  for (const InternalPair& p : ic.pairs()) EXPECT_FALSE(p.nodes.empty()) << p.name;

  // Reference posture: no node active, no force.
  Data data(m);
  const Eigen::VectorXd v = Eigen::VectorXd::Zero(m.nv);
  forward_kinematics(m, data, q0, v);
  const InternalStats s0 = ic.apply(data, ic.initial_state());
  EXPECT_EQ(s0.nodes_active, 0);
  for (const Force& f : data.f_ext) EXPECT_EQ(f.lin.norm() + f.ang.norm(), 0.0);

  // Broad phase: exactly the pairs whose bounding spheres (A's grown by the pair's sweep margin)
  // overlap are counted, and not all pairs are (e.g. the hands and the far thigh); the mid phase
  // only counts pairs the broad phase passed.
  int overlap = 0;
  for (size_t i = 0; i < ic.pairs().size(); ++i) {
    const InternalPair& p = ic.pairs()[i];
    const ConvexHull& ha = ic.hulls()[static_cast<size_t>(p.body_a)];
    const ConvexHull& hb = ic.hulls()[static_cast<size_t>(p.body_b)];
    auto centre = [&](const ConvexHull& hh) {
      const auto b = static_cast<size_t>(hh.body);
      return Vec3(data.R_base[b] * hh.centre + data.p_base[b]);
    };
    overlap += (centre(ha) - centre(hb)).norm() <= ha.radius + ic.sweep_margin(data, i) + hb.radius
                   ? 1
                   : 0;
  }
  EXPECT_EQ(overlap, s0.pairs_broad);
  EXPECT_LT(s0.pairs_broad, static_cast<int>(ic.pairs().size()));
  EXPECT_LE(s0.pairs_mid, s0.pairs_broad);

  // Neck flexion: 10 degrees in each of the seven joints C6C7 .. C0C1 (70 degrees in all).
  Eigen::VectorXd q = q0;
  const double step = 10.0 * kDeg;
  for (const char* b : {"C6", "C5", "C4", "C3", "C2", "C1", "head"}) {
    const int i = m.q_index[static_cast<size_t>(m.body_index(b))];
    q.segment<4>(i + 3) << std::cos(step / 2), 0.0, std::sin(step / 2), 0.0;  // about y (left)
  }
  forward_kinematics(m, data, q, v);
  const int head = m.body_index("head");
  Data ref(m);
  forward_kinematics(m, ref, q0, v);
  const Mat3 Rrel =
      data.R_base[static_cast<size_t>(head)] * ref.R_base[static_cast<size_t>(head)].transpose();
  ASSERT_GT((Rrel * Vec3::UnitZ()).x(), std::sin(60.0 * kDeg));  // the head tipped forward

  for (Force& f : data.f_ext) f = Force::Zero();
  const InternalStats s = ic.apply(data, ic.initial_state());
  EXPECT_GE(s.pairs_mid, 1);
  EXPECT_GT(s.nodes_active, 0);
  // The chest pushes the chin up: an extending (about -y) moment on the head about its joint.
  const auto hh = static_cast<size_t>(head);
  const Vec3 M_head = data.R_base[hh] * data.f_ext[hh].ang;  // about the head origin (C0C1)
  const Vec3 F_head = data.R_base[hh] * data.f_ext[hh].lin;
  EXPECT_GT(F_head.norm(), 0.0);
  EXPECT_LT(M_head.y(), 0.0) << M_head.transpose();
  const Force net = net_external(data);
  EXPECT_LT(net.lin.norm(), 1e-9 * (1.0 + F_head.norm()));
  EXPECT_LT(net.ang.norm(), 1e-9 * (1.0 + F_head.norm()));
}

// The sweep margin bounds how far every node of a pair has drifted off its A-fixed position, in
// any configuration, so the phases skip no node in contact: the active nodes are those of a test
// of every node against B's hull's planes. Random configurations of three sizes (the joints
// turned by up to 0.05, 0.3 and 0.8 rad, the spine's translations by up to 0.05, 0.3, 0.8 of a
// metre per unit, dt = 1), for the three preset body sizes.
class SweepMargin : public ::testing::TestWithParam<const char*> {};

TEST_P(SweepMargin, BoundsEveryNodesDriftAndNoContactIsSkipped) {
  const Human h(anthropometry::preset(GetParam()));
  const Model& m = h.hb.model;
  const Eigen::VectorXd q0 = m.neutral_configuration();
  const ContactLaw law = linear_law(1e6);
  const InternalContact ic(m, h.nodes, default_internal_pairs(m), law, q0);
  Data data(m);
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(m.nv);
  forward_kinematics(m, data, q0, v0);
  for (size_t i = 0; i < ic.pairs().size(); ++i) EXPECT_LT(ic.sweep_margin(data, i), 1e-6);

  std::mt19937 rng(20261225);
  double largest_drift = 0.0;  // m, over all pairs and configurations
  int active = 0;
  for (const double scale : {0.05, 0.3, 0.8}) {
    std::uniform_real_distribution<double> u(-scale, scale);
    for (int trial = 0; trial < 40; ++trial) {
      Eigen::VectorXd dv(m.nv);
      for (Eigen::Index j = 0; j < dv.size(); ++j) dv[j] = u(rng);
      const Eigen::VectorXd q = integrate_configuration(m, q0, dv, 1.0);
      forward_kinematics(m, data, q, v0);
      int brute = 0;
      for (size_t i = 0; i < ic.pairs().size(); ++i) {
        const InternalPair& p = ic.pairs()[i];
        const double margin = ic.sweep_margin(data, i);
        const auto a = static_cast<size_t>(p.body_a), b = static_cast<size_t>(p.body_b);
        const ConvexHull& hb = ic.hulls()[b];
        for (size_t j = 0; j < p.nodes.size(); ++j) {
          const Vec3 x = h.nodes.position(data, p.nodes[j]);
          const double drift = (x - (data.R_base[a] * p.local_a(j) + data.p_base[a])).norm();
          largest_drift = std::max(largest_drift, drift);
          ASSERT_LE(drift, margin) << p.name << " node " << p.nodes[j] << " scale " << scale;
          const Vec3 xb = data.R_base[b].transpose() * (x - data.p_base[b]);
          double smax = -std::numeric_limits<double>::infinity();
          for (const Eigen::Vector4d& pl : hb.planes)
            smax = std::max(smax, pl.head<3>().dot(xb) + pl[3]);
          if (smax < 0.0 && -smax <= law.max_depth) ++brute;
        }
      }
      for (Force& f : data.f_ext) f = Force::Zero();
      const InternalStats s = ic.apply(data, ic.initial_state());
      EXPECT_EQ(s.nodes_active, brute) << "scale " << scale << " trial " << trial;
      active += brute;
    }
  }
  EXPECT_GT(active, 0);  // the configurations bring nodes into contact
  // The drift the old fixed 10 mm margin assumed away is exceeded.
  EXPECT_GT(largest_drift, 0.01);
}

INSTANTIATE_TEST_SUITE_P(Presets, SweepMargin, ::testing::Values("5F", "50M", "95M"));

// The seat contacts' broad phase (SkinContact's groups by main body) skips only nodes out of
// contact in any posture: small planes put at random skin nodes in random configurations of the
// human body find exactly the nodes a query of every node finds. (With the groups' former fixed
// 50 mm margin, 3 of these 120 configurations lost a node: the blend of several bodies moved it
// further off its main body.)
TEST(SkinContactHuman, GroupSpheresHoldEveryNodeInAnyPosture) {
  const Human h(anthropometry::preset("50M"));
  const Model& m = h.hb.model;
  NodeSet nodes = h.nodes;
  nodes.pack();
  const Eigen::VectorXd q0 = m.neutral_configuration();
  const ContactLaw law = linear_law(1e6);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int total = 0;
  Data d(m);
  const Eigen::VectorXd v0 = Eigen::VectorXd::Zero(m.nv);
  for (const double scale : {0.3, 0.8}) {
    for (int trial = 0; trial < 60; ++trial) {
      Eigen::VectorXd dv(m.nv);
      for (Eigen::Index j = 0; j < dv.size(); ++j) dv[j] = scale * u(rng);
      const Eigen::VectorXd q = integrate_configuration(m, q0, dv, 1.0);
      forward_kinematics(m, d, q, v0);
      const int k = static_cast<int>((u(rng) + 1.0) * 0.5 * (nodes.size() - 1));
      const Vec3 p = nodes.position(d, k);
      const Vec3 n = Vec3(u(rng), u(rng), u(rng)).normalized();
      const Vec3 a = n.unitOrthogonal(), b = n.cross(a);
      const auto plane = std::make_shared<Plane>(Vec3(p - 0.01 * n), a, b, 0.03, 0.03, 0.01);
      const SkinContact sc("plate", nodes, {}, plane, -1, law);
      clear_external_forces(d);
      const ContactResult r = sc.apply(d, sc.initial_history());
      int brute = 0;
      SurfacePoint sp;
      for (int j = 0; j < nodes.size(); ++j)
        if (plane->query(nodes.position(d, j), law.max_depth, sp)) ++brute;
      EXPECT_EQ(r.active, brute) << "scale " << scale << " trial " << trial;
      total += brute;
    }
  }
  EXPECT_GT(total, 500);  // nodes in contact to lose
}

}  // namespace
