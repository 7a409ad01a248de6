// The human body model of a given body size: the multibody Model (segments, joints, inertias,
// landmarks), the seated skeleton it was built from, and the skin attached to its bodies.
//
// Pipeline (Happee et al. 1998, MODEL SETUP and Appendix B, with open data):
//   body size -> ANSUR II dimensions (anthropometry/) -> seated skeleton (skeleton.hpp)
//   skin template -> body shape fitted to the dimensions (shape.hpp) -> seated skin (skin/),
//   aligned with the skeleton (H-point, sitting height)
//   skin nodes -> segments (rig bone weights mapped onto the model's segments)
//   segment mass and inertia = the segment's share of the enclosed skin volume at a homogeneous
//   density per segment ("for each segment a homogeneous density", the paper's MODEL SETUP): the
//   segment densities of Dempster (1955) (segment_density), all scaled by one factor so that the
//   total mass is exact.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/body/resistance.hpp"
#include "hbm/body/shape.hpp"
#include "hbm/body/skeleton.hpp"
#include "hbm/multibody/model.hpp"
#include "hbm/skin/skin.hpp"

namespace hbm::body {

/// How a skin node is carried: by one or more bodies, with weights summing to 1; the node's
/// position is the weighted sum of the positions it has on each body.
struct NodeAttachment {
  std::vector<int> body;       // body indices into Model
  std::vector<double> weight;  // 1, same size, sum 1
  std::vector<Vec3> local;     // m, the node in each body's frame (reference posture)
};

struct HumanBody {
  anthropometry::BodySize size;  // the body size requested
  Skeleton skeleton;             // joint centres of the reference posture, model frame
  Model model;                   // the multibody model; q = neutral is the reference posture
  skin::SkinMesh skin;           // the skin in the reference posture, model frame
  std::vector<NodeAttachment> attachment;                // (skin nodes) how each node is carried
  std::map<std::string, NodeAttachment> blended_points;  // belt routing points on the chest
                                                         // (landmark name -> carriers): carried
                                                         // like the skin over the thorax
  ShapeFit shape;               // the skin's body shape (morph targets) and its fit
  double rig_hip_height = 0.0;  // m, height of the skin rig's hip midpoint above the H-point
                                // (the skin is placed on the skeleton's seat; a check of both)
  double density = 0.0;         // kg/m^3, mean density: total mass / volume of the (low-poly)
                                // skin
  double density_scale = 0.0;   // 1, the factor on the segment densities (segment_density)
                                // that makes the total mass exact
  std::vector<std::string> segment_of_bone;         // (rig bones) the segment each bone maps to
  std::vector<forces::JointResistance> resistance;  // lumped joint resistance of the 25 spine and
                                                    // 12 limb joints: the shipped laws scaled to
                                                    // `size`, limbs referenced to the seated
                                                    // posture (resistance.hpp); SI, joint frames
};

/// kg/m^3, the density of a model segment before the common scale (HumanBody::density_scale):
/// Dempster (1955) "Space requirements of the seated operator", WADC-TR-55-159, segment densities
/// of 8 cadavers (as tabulated by Yeadon 1990, J. Biomech. 23(1), and Winter, "Biomechanics and
/// Motor Control of Human Movement", Table 4.1): head and neck 1110 (head, C1..C7), shoulders
/// 1040 (clavicles, scapulae), thorax 920 (T1..T12, ribcage; the lungs), abdomen and pelvis 1010
/// (L1..L5, pelvis), upper arm 1070, forearm 1130, hand 1160 (with thumb and fingers), thigh 1050,
/// leg 1090, foot 1100 (with toes). Throws std::invalid_argument for an unknown segment name.
double segment_density(const std::string& segment);

struct ModelData;

/// Builds the model for a body size from the model data `data` (validated: an impossible size
/// throws std::invalid_argument naming the field and value).
HumanBody build_human(const anthropometry::BodySize& size, const ModelData& data);
/// The same with default_model_data() (hbm::data_dir()).
HumanBody build_human(const anthropometry::BodySize& size);
/// The same as build_human(size, data) with the stores of the body's derived data
/// (hbm/body/shape_store.hpp: the shape fits and the volume integrals) as `options` say:
/// reused from them, or computed afresh and written to options.write. The same body either way.
HumanBody build_human(const anthropometry::BodySize& size, const ModelData& data,
                      const ShapeFitOptions& options);

}  // namespace hbm::body
