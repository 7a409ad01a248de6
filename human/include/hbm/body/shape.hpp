// The skin's body shape for a body size: morph-target weights fitted so that the skin has the
// body's dimensions (Happee et al. 1998 take the skin of the RAMSIS model of the body size; here
// the open mesh's shape targets are fitted to the ANSUR II dimensions the project predicts).
//
// Shape parameters u (12). u0..u8 are each the signed weight of a pair of opposite targets of
// the skin data, human/data/skin/targets/ (u < 0 applies "...-decr" with weight -u, u > 0
// "...-incr" with weight u):
//   u0 corpulence: universal-<sex>-young-averagemuscle-{min,max}weight (the averageweight target
//      keeps weight 1 - |u0|); the sex chooses the target family (and caucasian-<sex>-young, 1);
//   u1 thigh length (measure-upperleg-height), u2 shank length (measure-lowerleg-height),
//   u3 forearm length (measure-lowerarm-length), u4 hip (measure-hips-circ), u5 chest
//   (measure-bust-circ), u6 waist (measure-waist-circ), u7 neck (measure-neck-circ), u8 neck
//   length (measure-neck-height);
// u9..u11 are region scales ln k (skin::TargetWeights "region-scale/..."): the head, both hands,
// both feet scaled by k about their root joints, blended by the rig's weights. Without them the
// extremities' size is a by-product of the uniform scale s and of the corpulence target (a
// thinner body sits lower on its buttocks, so s, and with it the head and feet, grew as the mass
// fell: the head of a 1.74 m man was heavier at 60 kg than at 75.7 kg); u8 gives the skin's neck
// the length of the skeleton's cervical spine (both from the cervicale of the body's
// cervical_reference_body).
// Measures of the morphed skin, each multiplied by the uniform scale s that gives the skin the
// requested erect sitting height (s = sitting height / the posed skin's sitting height; the body
// builder applies the same s), against their targets (m; ANSUR II regressions, anthropometry/):
//   stature (rest: top of the head above the soles)             <-> stature (the request)
//   knee height: the rig's knee joint above the floor (rest)    <-> tibialheight (tibial plateau)
//   forearm: the rig's elbow to wrist joint                     <-> radialestylionlength
//   hip breadth: lateral extent of the hips' cross-section at   <-> hipbreadth
//                the trochanterion height
//   chest depth: fore-aft extent of the chest nodes             <-> chestdepth
//   waist depth: fore-aft extent of the abdomen nodes           <-> waistdepth
//   neck girth: perimeter of the convex hull of the dense      <-> neckcircumference
//               surface's section normal to the neck axis
//               (rig neck01 to head joint, 40 % up), within
//               0.09 m of the axis
//   neck length: top of the head above the rig's neck01 joint   <-> neck_length_target: the
//                (the neck's base; rest)                            reference body's mesh neck
//                                                                   times the ratio of ANSUR's
//                                                                   vertex_to_cervicale
//   head circumference: the largest convex-hull perimeter of   <-> headcircumference
//                the head's horizontal sections from 1 cm
//                above the eyes' joint up (rest)
//   hand length: the rig's wrist joint to the farthest hand    <-> handlength (wrist crease to
//                vertex, mean of both sides                         the middle finger's tip)
//   foot length: the largest horizontal distance between two   <-> footlength (heel to the
//                vertices of a foot, mean of both sides             longest toe)
//   volume of the dense body surface, s^3 V                     <-> mass / enclosed_density(mass)
// solved in least squares on the relative residuals (the volume's divided by 3, so that it
// weighs as a length) by Levenberg-Marquardt with finite-difference Jacobians; |u_i| <= 2.5 for
// the morph targets, |ln k| <= 0.3 for the region scales. Bounds by an active set: a parameter at
// its bound whose descent direction leaves the box is held there for the step, the step solved
// for the others. A fit that is not exact (|r| > 1e-5: a bound reached) is also started from the
// corpulence at its bound, on the side the first went, and the lower residual kept: beyond the
// bound the problem has more than one minimum, and the first start alone jumped between them from
// one body size to the next (a 1.63 m woman at 70 kg: corpulence 1.81, hips -0.85, residual
// 0.0027; at 72 kg: 2.5, -1.45, 0.0016). A trial step whose shape has no section where a measure
// is taken is rejected like one that does not descend, and a second start that leaves those
// shapes is dropped (a 1.525 m woman of 58.8 kg with a sitting-height ratio of 0.502).
// The chest and waist depths are the fore-aft extents of the trunk's cross-sections at the ANSUR
// heights chestheight and waistheightomphalion.
//
// enclosed_density: the mean density of everything inside the skin, tissue and the gas of the
// lungs: rho = m / (m / rho_t + V_gas), rho_t = 1064 kg/m^3 (the density of the reference body
// of densitometry, lung and gut gas excluded: Brozek, Grande, Anderson & Keys 1963, "Densitometric
// analysis of body composition: revision of some quantitative assumptions", Ann. N.Y. Acad. Sci.
// 110), V_gas = 0.04 m / rho_t (the gas in the lungs at the resting end-expiratory volume, the
// functional residual capacity, about 3 L in an adult male: 4 % of the tissue volume).
// 50M: 1023 kg/m^3.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/anthropometry/regressions.hpp"
#include "hbm/skin/skin.hpp"

namespace hbm::body {

/// kg/m^3, the mean density of the volume the skin encloses (see the header comment).
double enclosed_density(double mass);

/// One fitted measure.
struct ShapeMeasure {
  std::string name;       // e.g. "knee_height"
  std::string target_of;  // the ANSUR II dimension (or "stature", "mass / enclosed_density")
  double target = 0.0;    // m (m^3 for the volume)
  double achieved = 0.0;  // m (m^3), the fitted skin's value after the uniform scale
};

/// How the body's derived data (the shape fits, the volume integrals) go through their stores
/// (hbm/body/shape_store.hpp).
struct ShapeFitOptions {
  bool reuse = true;            // false: compute afresh (the result still enters the cache)
  std::filesystem::path write;  // a store what is computed here is written to; empty: none
};

struct ShapeFit {
  skin::TargetWeights targets;         // the morph-target weights found
  std::vector<double> parameters;      // u0..u11 (1), see the header comment
  std::vector<ShapeMeasure> measures;  // the measures, targets and achieved values
  double scale = 1.0;                  // 1, the uniform scale s of the fitted skin
  double rms_residual = 0.0;           // 1, RMS of the relative residuals at the solution
  int iterations = 0;                  // Levenberg-Marquardt iterations taken
};

/// Fits the skin's shape to a body size (dims = anthropometry::predict(size)), the neck's length
/// to `neck_length` (m, neck_length_target; NaN: the mesh's own, u8 = 0). Deterministic.
ShapeFit fit_shape(const skin::SkinTemplate& t, const anthropometry::BodySize& size,
                   const anthropometry::Dimensions& dims, double neck_length);

/// The reference body of the neck's length: the 50M for men (the paper's body, on which the
/// model is calibrated), the ANSUR II female mean (stature, mass, sitting height) for women.
anthropometry::BodySize neck_reference_body(anthropometry::Sex sex,
                                            const anthropometry::RegressionSet& r);
/// m, the skin's neck length (top of the head above the rig's neck01 joint, standing, scaled) of
/// the reference body fitted with the neck's length left as the mesh's. Cached.
double reference_neck_length(const skin::SkinTemplate& t, anthropometry::Sex sex,
                             const anthropometry::RegressionSet& r);
/// The body whose cervicale a body's skeleton and skin neck are built to: the same sex, stature
/// and sitting height at the neck reference body's BMI (mass = m_ref (stature / stature_ref)^2;
/// for the 50M itself, the 50M).
/// Why: at a given stature and sitting height ANSUR II's vertex-to-cervicale falls with the mass
/// (men -0.28 mm/kg, women -0.07 mm/kg; residual SD 9.7 mm). Taken as the C7/T1 joint's height,
/// it shortened a 90 kg man's cervical spine by 9.6 mm (10 %) against a 60 kg man of the 50M's
/// stature and sitting height, with the occipital condyles in place: every cervical slice was
/// 10 % thinner, and the upper slices lost mass as the body gained it. The model takes the
/// spine's length to follow the stature and the sitting height only (an assumption: vertebrae do
/// not shorten with body mass; the trend is read as the heavier body's posture and soft tissue
/// at the base of the neck). Against ANSUR's cervicale this costs 0.28 mm/kg |m - m_ref| for men,
/// 4 mm at 15 kg from the reference BMI, inside the residual SD.
anthropometry::BodySize cervical_reference_body(const anthropometry::BodySize& size,
                                                const anthropometry::RegressionSet& r);
/// m, the neck length a body's skin is fitted to: the reference's, times the ratio of the ANSUR
/// II vertex-to-cervicale distances (stature - cervicaleheight) of the body's
/// cervical_reference_body and the reference.
double neck_length_target(const skin::SkinTemplate& t, const anthropometry::BodySize& size,
                          const anthropometry::RegressionSet& r);

/// The number of shape parameters u (see the header comment).
inline constexpr int kShapeParameters = 12;

/// The target weights of shape parameters u (kShapeParameters values) for a sex.
skin::TargetWeights shape_targets(anthropometry::Sex sex, const std::vector<double>& u);

}  // namespace hbm::body
