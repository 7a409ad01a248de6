// The human body model of a body size: mass, skin, attachment, loads under gravity, body size.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/anthropometry/deleva.hpp"
#include "hbm/body/human.hpp"
#include "hbm/body/model_data.hpp"
#include "hbm/body/shape.hpp"
#include "hbm/body/shape_store.hpp"
#include "hbm/data_dir.hpp"
#include "hbm/forces/joint_resistance.hpp"
#include "hbm/forces/joint_resistance_io.hpp"
#include "hbm/multibody/algorithms.hpp"
#include "segment_masses.hpp"

using namespace hbm;
namespace an = hbm::anthropometry;

namespace {

// Distance from p to the closest point of triangle (a, b, c) (Ericson, Real-Time Collision
// Detection, 5.1.5: the Voronoi regions of the vertices, edges and face).
double point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double den = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * den) + ac * (vc * den))).norm();
}

double distance_to_skin(const skin::SkinMesh& mesh, const Vec3& p) {
  double best = 1e9;
  for (const auto& t : mesh.triangles)
    best = std::min(best, point_triangle(p, mesh.nodes[static_cast<size_t>(t[0])],
                                         mesh.nodes[static_cast<size_t>(t[1])],
                                         mesh.nodes[static_cast<size_t>(t[2])]));
  return best;
}

const body::HumanBody& human(const std::string& preset) {
  static std::map<std::string, body::HumanBody> cache;
  auto it = cache.find(preset);
  if (it == cache.end()) it = cache.emplace(preset, body::build_human(an::preset(preset))).first;
  return it->second;
}

}  // namespace

TEST(HumanModel, TotalMassIsExactAndEverySegmentHasMass) {
  const auto& h = human("50M");
  EXPECT_NEAR(h.model.total_mass(), 75.7, 1e-9);
  EXPECT_EQ(h.model.nv, 211);
  // The segments that carry flesh all have some (the rigid ribcage, the clavicles and scapulae
  // are frames of this stage: see human.cpp).
  for (const char* seg : {"pelvis", "L3", "T8", "C4", "head", "left_upper_arm", "right_forearm",
                          "left_hand", "right_thigh", "left_shank", "right_foot"}) {
    EXPECT_GT(h.model.inertia[static_cast<size_t>(h.model.body_index(seg))].m, 0.0) << seg;
  }
  // Left and right agree within 3 % (the mesh is nearly symmetric).
  for (const char* seg : {"upper_arm", "forearm", "hand", "thigh", "shank", "foot"}) {
    const double l =
        h.model.inertia[static_cast<size_t>(h.model.body_index(std::string("left_") + seg))].m;
    const double r =
        h.model.inertia[static_cast<size_t>(h.model.body_index(std::string("right_") + seg))].m;
    EXPECT_NEAR(l / r, 1.0, 0.03) << seg;
  }
  // The shoulder girdle carries flesh (the rigid ribcage is a frame on T6: the thoracic slices
  // carry the trunk's mass).
  for (const char* seg : {"left_clavicle", "right_clavicle", "left_scapula", "right_scapula"})
    EXPECT_GT(h.model.inertia[static_cast<size_t>(h.model.body_index(seg))].m, 0.3) << seg;
  // The skin was fitted to the body's volume at the density of body tissue with the lungs' gas
  // (shape.hpp), measured on the dense surface; the mass is integrated over the standing low-poly
  // skin, which encloses 3-12 % less (SkinVolume test), so the density making the mass exact is
  // higher by that much.
  const auto& vol = h.shape.measures.back();
  ASSERT_EQ(vol.name, "volume");
  EXPECT_NEAR(vol.achieved / vol.target, 1.0, 0.01);
  EXPECT_GT(h.density, 1.03 * body::enclosed_density(75.7));
  EXPECT_LT(h.density, 1.12 * body::enclosed_density(75.7));
}

TEST(HumanModel, SkinIsClosedAndEveryNodeIsAttached) {
  const auto& h = human("50M");
  EXPECT_TRUE(skin::is_closed_manifold(h.skin));
  ASSERT_EQ(h.attachment.size(), h.skin.nodes.size());
  Data d(h.model);
  forward_kinematics(h.model, d, h.model.neutral_configuration());
  for (size_t n = 0; n < h.attachment.size(); ++n) {
    const auto& a = h.attachment[n];
    ASSERT_FALSE(a.body.empty()) << "node " << n;
    double wsum = 0.0;
    Vec3 p = Vec3::Zero();
    for (size_t k = 0; k < a.body.size(); ++k) {
      wsum += a.weight[k];
      p += a.weight[k] * point_position(d, a.body[k], a.local[k]);
    }
    EXPECT_NEAR(wsum, 1.0, 1e-12) << "node " << n;
    EXPECT_LT((p - h.skin.nodes[n]).norm(), 1e-12) << "node " << n;
  }
}

TEST(HumanModel, LockedUnderGravityTheJointLoadsBalanceTheWeight) {
  const auto& h = human("50M");
  const Model& m = h.model;
  Data d(m);
  const VectorXd zero = VectorXd::Zero(m.nv);
  const VectorXd tau =
      rnea(m, d, m.neutral_configuration(), zero, zero, base_acceleration(Vec3(0, 0, -9.81)));
  EXPECT_TRUE(tau.allFinite());
  const Vec3 f = d.X_base[0].E.transpose() * d.f[0].lin;  // pelvis joint force, model frame
  EXPECT_LT((f - Vec3(0, 0, 75.7 * 9.81)).norm(), 1e-8);
  // The neck carries the head: the C1-head joint force is the head's weight.
  const auto head = static_cast<size_t>(m.body_index("head"));
  EXPECT_NEAR((d.X_base[head].E.transpose() * d.f[head].lin).z(), m.inertia[head].m * 9.81, 1e-9);
}

TEST(HumanModel, SittingHeightAndLandmarks) {
  const auto& h = human("50M");
  const Model& m = h.model;
  Data d(m);
  forward_kinematics(m, d, m.neutral_configuration());
  // The skin's top of head above its seat surface is the erect sitting height (0.92 m).
  EXPECT_NEAR(skin::sitting_height(h.skin), 0.92, 0.02 * 0.92);
  for (const char* l :
       {"head_cg", "occipital_condyle", "T1", "T8", "T10", "T12", "L5", "mid_sternum", "h_point",
        "asis_left", "asis_right", "left_knee", "right_knee", "left_ankle", "right_ankle",
        "left_acromion", "right_acromion"}) {
    EXPECT_NO_THROW(m.landmark_index(l)) << l;
  }
  EXPECT_LT(landmark_position(m, d, m.landmark_index("h_point")).norm(), 1e-12);
  // Belt routing points lie on the skin: the chest and lap points are skin nodes, the shoulder
  // and diagonal points on a skin triangle (ray casts); the chest point is in front of the
  // mid-sternum, the shoulder points above the clavicles, the lap points in front of the ASIS.
  for (const char* l : {"belt_chest", "belt_lap_left", "belt_lap_right"}) {
    const Vec3 p = landmark_position(m, d, m.landmark_index(l));
    double nearest = 1.0;
    for (const auto& n : h.skin.nodes) nearest = std::min(nearest, (n - p).norm());
    EXPECT_LT(nearest, 1e-12) << l;
  }
  for (const char* l : {"belt_shoulder_left", "belt_shoulder_right", "belt_diagonal_upper",
                        "belt_diagonal_lower"}) {
    const Vec3 p = landmark_position(m, d, m.landmark_index(l));
    EXPECT_LT(distance_to_skin(h.skin, p), 1e-9) << l;
  }
  auto at = [&](const char* l) { return landmark_position(m, d, m.landmark_index(l)); };
  EXPECT_GT(at("belt_chest").x(), at("mid_sternum").x());
  EXPECT_GT(at("belt_shoulder_left").z(), h.skeleton.joint.at("left_clavicle").z());
  EXPECT_GT(at("belt_shoulder_left").y(), 0.0);
  EXPECT_LT(at("belt_shoulder_right").y(), 0.0);
  EXPECT_GT(at("belt_lap_left").x(), at("asis_left").x());
}

namespace {

// The seated body's centre of mass predicted by de Leva (1996) from the model's own skeleton:
// each de Leva segment's mass fraction at its CoM fraction between the model's endpoints (head:
// vertex to C7; trunk: C7 to the mid-hip joint centre; hand: wrist to the middle fingertip;
// shank: knee to ankle centre; foot: heel to toe tip), model frame, m.
Vec3 deleva_com(const body::HumanBody& h) {
  const auto& sk = h.skeleton;
  const an::Sex sex = h.size.sex;
  Vec3 c = Vec3::Zero();
  double m = 0.0;
  auto add = [&](const char* seg, const Vec3& a, const Vec3& b) {
    const auto& p = an::deleva_segment(sex, seg);
    c += p.mass_fraction * (a + p.com_fraction * (b - a));
    m += p.mass_fraction;
  };
  add("head2", sk.point.at("vertex"), sk.joint.at("C7"));
  add("trunk2", sk.joint.at("C7"), sk.point.at("h_point"));
  for (const std::string s : {"left_", "right_"}) {
    add("upperArm", sk.joint.at(s + "upper_arm"), sk.joint.at(s + "forearm"));
    add("forearm", sk.joint.at(s + "forearm"), sk.joint.at(s + "hand"));
    add("hand2", sk.joint.at(s + "hand"), sk.point.at(s + "fingertip"));
    add("thigh", sk.joint.at(s + "thigh"), sk.joint.at(s + "shank"));
    add("shank2", sk.joint.at(s + "shank"), sk.joint.at(s + "foot"));
    add("foot", sk.point.at(s + "heel"), sk.point.at(s + "toe_tip"));
  }
  EXPECT_NEAR(m, 1.0, 2e-3);  // de Leva's fractions sum to 1
  return c / m;
}

Vec3 model_com(const body::HumanBody& h) {
  Data d(h.model);
  forward_kinematics(h.model, d, h.model.neutral_configuration());
  Vec3 c = Vec3::Zero();
  for (int i = 0; i < h.model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    c += h.model.inertia[k].m * (d.p_base[k] + d.R_base[k] * h.model.inertia[k].com());
  }
  return c / h.model.total_mass();
}

double dist(const body::HumanBody& h, const std::string& a, const std::string& b) {
  return (h.skeleton.joint.at(a) - h.skeleton.joint.at(b)).norm();
}

}  // namespace

TEST(HumanModel, SittingHeightHPointAndCentreOfMassWithinTwoPercent) {
  for (const char* preset : {"5F", "50M", "95M"}) {
    const auto& h = human(preset);
    const double sh = h.size.sitting_height();
    // Erect sitting height of the skin (top of the head above its seat surface).
    EXPECT_NEAR(skin::sitting_height(h.skin), sh, 0.02 * sh) << preset;
    // H-point: the skin's own hip (its rig's hip midpoint, placed independently of the
    // regressions) within 2 % of the sitting height of the H-point the regressions give.
    EXPECT_LT(std::abs(h.rig_hip_height), 0.02 * sh) << preset;
    // The H-point above the skin's seat surface: the skeleton's hip height above the seat.
    EXPECT_NEAR(-skin::seat_height(h.skin), -h.skeleton.seat_height, 0.02 * sh) << preset;
    // Centre of mass: in the mid-sagittal plane (the skin is symmetric), in front of and above
    // the H-point, and within 2 % of stature (the usual normalisation of a whole-body centre of
    // mass) of de Leva's (1996) prediction on the same skeleton, in each coordinate. It lies
    // 1.6-2.0 cm higher (0.9-1.2 % of stature): the upper arm takes the shoulder cap (see
    // human/MODEL.md).
    const Vec3 c = model_com(h), r = deleva_com(h);
    std::printf("%s: CoM model (%.4f, %.4f, %.4f) de Leva (%.4f, %.4f, %.4f) m\n", preset, c.x(),
                c.y(), c.z(), r.x(), r.y(), r.z());
    EXPECT_NEAR(c.x(), r.x(), 0.02 * h.size.stature) << preset;
    EXPECT_NEAR(c.z(), r.z(), 0.02 * h.size.stature) << preset;
    EXPECT_LT(std::abs(c.y()), 1e-3) << preset;
    EXPECT_GT(c.x(), 0.0) << preset;
    EXPECT_GT(c.z(), 0.0) << preset;
  }
}

TEST(HumanModel, HeavierHasMoreMassInEverySegment) {
  // Three men of the 50M's stature and sitting height: 60, 75.7 and 90 kg (BMI 19.8, 25.0, 29.7).
  std::vector<body::HumanBody> h;
  for (double mass : {60.0, 75.7, 90.0}) {
    an::BodySize s = an::preset("50M");
    s.mass = mass;
    h.push_back(body::build_human(s));
  }
  // Every body, welded digits counted with their hand or foot (segment_masses.hpp). The finer
  // ladders, 5 kg apart over the population's range for four statures of both sexes, are in
  // test_body_size_ladder.cpp (label "long").
  auto head_and_neck = [&](const body::HumanBody& b) {
    double m = 0.0;
    for (int i = 0; i < b.model.nbodies; ++i) {
      const std::string& n = b.model.body_name[static_cast<size_t>(i)];
      if (n == "head" || (n.size() == 2 && n[0] == 'C'))
        m += b.model.inertia[static_cast<size_t>(i)].m;
    }
    return m;
  };
  for (size_t k = 0; k + 1 < h.size(); ++k) {
    const body::HumanBody &a = h[k], &b = h[k + 1];
    // 64 bodies less the ribcage frame, 12 digits and 2 toes
    EXPECT_EQ(test::expect_more_mass_in_every_segment(a, b), 49);
    EXPECT_GT(head_and_neck(b), head_and_neck(a));
    // The spine's length does not follow the mass: the C7/T1 joint at one height, and the skin's
    // neck fitted to one length.
    EXPECT_EQ(b.skeleton.joint.at("C7").z(), a.skeleton.joint.at("C7").z());
    auto neck_length = [](const body::HumanBody& x) {
      for (const auto& m : x.shape.measures)
        if (m.name == "neck_length") return m.target;
      return 0.0;
    };
    EXPECT_GT(neck_length(a), 0.2);
    EXPECT_EQ(neck_length(b), neck_length(a));
  }
}

TEST(HumanModel, CervicalReferenceBodyHasTheStatureAndTheReferenceBmi) {
  const an::RegressionSet& r = an::shipped_regressions();
  const an::BodySize m50 = an::preset("50M");
  // The 50M is its own reference: exactly.
  const an::BodySize self = body::cervical_reference_body(m50, r);
  EXPECT_EQ(self.mass, m50.mass);
  EXPECT_EQ(self.stature, m50.stature);
  EXPECT_EQ(self.sitting_height_ratio, m50.sitting_height_ratio);
  // A heavier man of the same stature and sitting height: the 50M's mass; a taller one: the
  // 50M's BMI; a woman: the ANSUR II female mean's BMI.
  an::BodySize heavy = m50;
  heavy.mass = 95.0;
  EXPECT_EQ(body::cervical_reference_body(heavy, r).mass, m50.mass);
  an::BodySize tall = an::preset("95M");
  const an::BodySize t = body::cervical_reference_body(tall, r);
  EXPECT_NEAR(t.mass / (t.stature * t.stature), m50.mass / (m50.stature * m50.stature), 1e-12);
  EXPECT_EQ(t.stature, tall.stature);
  EXPECT_EQ(t.sitting_height_ratio, tall.sitting_height_ratio);
  const an::BodySize f = body::cervical_reference_body(an::preset("5F"), r);
  const an::Population& p = r.of(an::Sex::Female).population;
  EXPECT_NEAR(f.mass / (f.stature * f.stature), p.mass.mean / (p.stature.mean * p.stature.mean),
              1e-12);
  EXPECT_EQ(f.sex, an::Sex::Female);
}

TEST(HumanModel, TallerHasLongerLegsAndAHigherHPoint) {
  an::BodySize small = an::preset("50M");
  an::BodySize tall = small;
  tall.stature = 1.85;
  tall.mass = small.mass * std::pow(tall.stature / small.stature, 2);  // same BMI
  const auto a = body::build_human(small), b = body::build_human(tall);
  EXPECT_GT(dist(b, "left_thigh", "left_shank"), dist(a, "left_thigh", "left_shank"));
  EXPECT_GT(dist(b, "left_shank", "left_foot"), dist(a, "left_shank", "left_foot"));
  // H-point above the heels (feet on the floor) and above the seat.
  EXPECT_GT(-b.skeleton.point.at("left_heel").z(), -a.skeleton.point.at("left_heel").z());
  EXPECT_GT(-b.skeleton.seat_height, -a.skeleton.seat_height);
  EXPECT_GT(-skin::seat_height(b.skin), -skin::seat_height(a.skin));
}

TEST(HumanModel, PresetsDifferAsThePopulationDoes) {
  const auto& f5 = human("5F");
  const auto& m50 = human("50M");
  const auto& m95 = human("95M");
  auto mass = [](const body::HumanBody& h, const char* seg) {
    return h.model.inertia[static_cast<size_t>(h.model.body_index(seg))].m;
  };
  EXPECT_LT(f5.model.total_mass(), m50.model.total_mass());
  EXPECT_LT(m50.model.total_mass(), m95.model.total_mass());
  for (const char* seg : {"head", "left_upper_arm", "left_forearm", "left_shank", "left_foot"}) {
    EXPECT_LT(mass(f5, seg), mass(m50, seg)) << seg;
    EXPECT_LT(mass(m50, seg), mass(m95, seg)) << seg;
  }
  for (const char* j : {"left_shank", "left_foot", "left_forearm", "left_hand"}) {
    EXPECT_LT(dist(f5, "left_thigh", j), dist(m50, "left_thigh", j)) << j;
  }
  EXPECT_LT(dist(m50, "left_thigh", "left_foot"), dist(m95, "left_thigh", "left_foot"));
  EXPECT_LT(skin::sitting_height(f5.skin), skin::sitting_height(m50.skin));
  EXPECT_LT(skin::sitting_height(m50.skin), skin::sitting_height(m95.skin));
  // Women carry a larger share of their mass in the thighs and hips (de Leva 1996: thigh 14.8 %
  // of body mass in women, 14.2 % in men) and have wider hips for their stature (ANSUR II).
  EXPECT_GT((mass(f5, "left_thigh") + mass(f5, "pelvis")) / f5.model.total_mass(),
            (mass(m50, "left_thigh") + mass(m50, "pelvis")) / m50.model.total_mass());
  EXPECT_GT(f5.skeleton.asis_width / f5.size.stature, m50.skeleton.asis_width / m50.size.stature);
  // The skin's shape was fitted: every measure within 1.5 % of its target for the presets.
  for (const auto* h : {&f5, &m50, &m95})
    for (const auto& m : h->shape.measures)
      EXPECT_NEAR(m.achieved / m.target, 1.0, 0.015) << m.name;
  EXPECT_THROW(body::build_human({an::Sex::Male, 0.3, 70.0, 0.52}), std::invalid_argument);
}

TEST(HumanModel, TheSeatedSpineCurvesAsASpineDoes) {
  // The sagittal curvature of the spine's joint line (the vertebra frames of the skeleton, each
  // inclined along the line from its joint to the next one up: theta = forward inclination, rad)
  // as Cobb-like angles, the inclination change between end vertebrae (deg):
  //   lumbar lordosis L5 - L1: theta(L5) - theta(L1) in (0, 48.5]: lordotic, and no more than the
  //     standing mean of Cho et al. 2015 (48.5 deg; sitting flattens the lumbar spine);
  //   thoracic kyphosis T12 - T5: theta(T5) - theta(T12) in [20, 60] (the Scoliosis Research
  //     Society's normal range, as Zappala et al. 2021 use it);
  //   cervical lordosis C7 - C2: theta(C7) - theta(C2) in [-10, 40] (Guo et al. 2018, asymptomatic
  //     adults, mean +- 2 SD about);
  //   no two neighbouring vertebrae more than 20 deg apart (Bae et al. 2012, the largest
  //     segmental angles of the normal lumbar and cervical spine are under 20 deg).
  // The joint line follows the back skin (fit_spine_to_back, human.cpp): a fold of the mesh or a
  // node step shows here.
  constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
  for (const char* preset : {"5F", "50M", "95M"}) {
    const auto& h = human(preset);
    auto theta = [&](const std::string& v) {
      const Mat3& R = h.skeleton.axes.at(v);
      return std::atan2(R(0, 2), R(2, 2)) * kDegPerRad;
    };
    const double lordosis = theta("L5") - theta("L1");
    const double kyphosis = theta("T5") - theta("T12");
    const double cervical = theta("C7") - theta("C2");
    double largest = 0.0;
    const auto& spine = body::spine_bodies();
    for (size_t i = 0; i + 2 < spine.size(); ++i)  // L5 .. C2 against the vertebra above
      largest = std::max(largest, std::abs(theta(spine[i + 1]) - theta(spine[i])));
    std::printf(
        "%s: lordosis L5-L1 %.1f deg, kyphosis T12-T5 %.1f deg, cervical C7-C2 %.1f deg, "
        "largest segmental angle %.1f deg\n",
        preset, lordosis, kyphosis, cervical, largest);
    EXPECT_GT(lordosis, 0.0) << preset;
    EXPECT_LE(lordosis, 48.5) << preset;
    EXPECT_GE(kyphosis, 20.0) << preset;
    EXPECT_LE(kyphosis, 60.0) << preset;
    EXPECT_GE(cervical, -10.0) << preset;
    EXPECT_LE(cervical, 40.0) << preset;
    EXPECT_LE(largest, 20.0) << preset;
  }
}

TEST(HumanModel, ShippedJointResistanceBindsToEveryModelledJoint) {
  // The spine (25 six-DoF joints) and limb (12 spherical joints) data files name the model's
  // joints; binding them checks names and joint types.
  const auto& h = human("50M");
  std::vector<forces::JointResistance> all;
  for (const char* f : {"joint_resistance/spine.json", "joint_resistance/limbs.json"}) {
    const auto file = forces::load_joint_resistances(data_file(f));
    all.insert(all.end(), file.joints.begin(), file.joints.end());
  }
  const forces::ResistanceSet set(h.model, all);
  EXPECT_EQ(set.size(), 37);
  for (const auto& name : body::spine_bodies()) {
    const int b = h.model.body_index(name);
    bool bound = false;
    for (int i = 0; i < set.size(); ++i) bound = bound || set.body(i) == b;
    EXPECT_TRUE(bound) << name;
  }
  // At rest in the reference posture the spine carries no elastic load; every force is finite.
  VectorXd tau = VectorXd::Zero(h.model.nv);
  set.add_generalized_forces(h.model.neutral_configuration(), VectorXd::Zero(h.model.nv),
                             set.initial_state(), tau);
  EXPECT_TRUE(tau.allFinite());
  for (const auto& name : body::spine_bodies()) {
    const int iv = h.model.v_index[static_cast<size_t>(h.model.body_index(name))];
    EXPECT_LT(tau.segment<6>(iv).norm(), 1e-9) << name;
  }
}

// The shipped store (human/data/shape_fits/) has every fit of the presets' bodies, the neck
// reference bodies' included (whose neck measure has no target: a null in the file, which once
// made the file unreadable, so that every model construction fitted that body again).
TEST(HumanModel, ThePresetsBodiesAreBuiltWithoutFitting) {
  const auto& data = body::default_model_data();
  for (const char* name : {"5F", "50M", "95M"}) {
    body::clear_shape_fit_cache();
    const long before = body::shape_fits_computed();
    const body::ShapeFit f = body::body_shape_fit(*data, anthropometry::preset(name));
    EXPECT_EQ(body::shape_fits_computed(), before) << name << ": a fit was computed, not read";
    EXPECT_FALSE(f.parameters.empty()) << name;
  }
}

// The store of shape fits (hbm/body/shape_store.hpp): a fit written and read back is the computed
// one bit for bit; a corrupted file is passed over and the fit computed again.
TEST(HumanModel, AShapeFitStoreGivesTheFitBitForBit) {
  const auto& data = body::default_model_data();
  const std::filesystem::path copy =
      std::filesystem::temp_directory_path() / ("hbm_fit_store_" + std::to_string(::getpid()));
  std::filesystem::remove_all(copy);
  std::filesystem::copy(data->root, copy, std::filesystem::copy_options::recursive);
  std::filesystem::remove_all(copy / "shape_fits");
  const auto md = body::load_model_data(copy);
  EXPECT_EQ(md->fingerprint, data->fingerprint);  // the stores are left out of it
  const anthropometry::BodySize size{anthropometry::Sex::Male, 1.80, 82.0, 0.52};
  body::clear_shape_fit_cache();
  body::ShapeFitOptions write;
  write.write = copy / "shape_fits";
  const body::ShapeFit a = body::body_shape_fit(*md, size, write);
  const std::filesystem::path file =
      copy / "shape_fits" /
      body::shape_fit_file_name(*md, size, body::stored_neck_length_target(*md, size));
  ASSERT_TRUE(std::filesystem::is_regular_file(file));
  const auto same = [](const body::ShapeFit& x, const body::ShapeFit& y) {
    bool eq = x.targets == y.targets && x.parameters == y.parameters && x.scale == y.scale &&
              x.rms_residual == y.rms_residual && x.iterations == y.iterations &&
              x.measures.size() == y.measures.size();
    for (size_t i = 0; eq && i < x.measures.size(); ++i)
      eq = x.measures[i].name == y.measures[i].name &&
           x.measures[i].target == y.measures[i].target &&
           x.measures[i].achieved == y.measures[i].achieved;
    return eq;
  };
  body::clear_shape_fit_cache();
  const body::ShapeFit b = body::body_shape_fit(*md, size);  // read from the store
  EXPECT_TRUE(same(a, b));
  {  // corrupted: not JSON any more
    std::ofstream out(file, std::ios::trunc);
    out << "{ \"format\": \"hbm.shape_fit\", ";
  }
  body::clear_shape_fit_cache();
  const body::ShapeFit c = body::body_shape_fit(*md, size);  // passed over: fitted again
  EXPECT_TRUE(same(a, c));
  // And the body built from the store is the body built from the fit.
  const body::HumanBody h1 = body::build_human(size, *md), h2 = body::build_human(size, *data);
  EXPECT_EQ(h1.density, h2.density);
  EXPECT_EQ(h1.skin.nodes, h2.skin.nodes);
  // The volume integrals through the store: written, then read by a new process (the cache
  // emptied), the same body bit for bit.
  body::clear_shape_fit_cache();
  const body::HumanBody h3 = body::build_human(size, *md, write);
  bool volume_file = false;
  for (const auto& e : std::filesystem::directory_iterator(copy / "shape_fits"))
    volume_file = volume_file || e.path().string().ends_with(".volume.json");
  EXPECT_TRUE(volume_file);
  body::clear_shape_fit_cache();
  const body::HumanBody h4 = body::build_human(size, *md);
  EXPECT_EQ(h3.density, h4.density);
  EXPECT_EQ(h3.density_scale, h4.density_scale);
  ASSERT_EQ(h3.model.nbodies, h4.model.nbodies);
  for (int b = 0; b < h3.model.nbodies; ++b) {
    const auto k = static_cast<size_t>(b);
    EXPECT_EQ(h3.model.inertia[k].m, h4.model.inertia[k].m) << b;
    EXPECT_EQ(h3.model.inertia[k].h, h4.model.inertia[k].h) << b;
    EXPECT_EQ(h3.model.inertia[k].I, h4.model.inertia[k].I) << b;
  }
  EXPECT_EQ(h1.density, h4.density);
  std::filesystem::remove_all(copy);
}
