// The seated skeleton: joint centres of the paper's 57 segments in the reference posture, from
// body size and ANSUR II dimensions (anthropometry/), not from the mesh's animation rig.
//
// Model frame: x forward, y left, z up, origin at the H-point (midpoint of the hip joint
// centres). The reference posture is an upright automotive/sled seating posture: thighs
// elevated by `thigh_elevation`, shanks inclined forward by `shank_inclination`, feet flat,
// upper arms hanging, forearms forward onto the thighs.
//
// Construction (each step's source beside it in skeleton.cpp):
//  - Pelvis: hip joint centres and L5/S1 from Reed, Manary & Schneider (1999) in fractions of the
//    ASIS width, the pelvis rotated posteriorly by `pelvis_tilt` from Reed's frame (ASIS-pubis
//    plane vertical) as in seating.
//  - Seat: the hip joint centres lie `hip_above_seat` above the seat surface.
//  - Spine: three key joints, S1/L5 (pelvis), T1/C7 (the seated cervicale height of `dims`, a
//    joint-to-skin depth in front of the skin; the human builder passes the cervicale of
//    body::cervical_reference_body) and C1/head (the occipital condyles, below the tragion), joined
//    by lumbar, thoracic and cervical sections divided in proportion to typical vertebral heights
//    and bowed into seated lordosis/kyphosis.
//  - Limbs: segment lengths from the ANSUR II lengths minus the skin-to-joint offsets stated.
// These are first-order geometric models; the numbers are documented constants, to be checked
// against the skin once it is attached.
#pragma once

#include <map>
#include <string>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/anthropometry/regressions.hpp"
#include "hbm/body/topology.hpp"

namespace hbm::body {

/// Posture angles of the reference seated posture (rad).
struct SeatedPosture {
  double pelvis_tilt = -0.35;       // rad, rotation about y of the pelvis from Reed's frame;
                                    // negative = posterior tilt (seated, about 20 deg)
  double torso_recline = 0.0;       // rad, rotation about y of the S1 -> T1 line from vertical;
                                    // positive = reclined backwards
  double neck_flexion = 0.0;        // rad, rotation about y of the T1 -> head line from vertical;
                                    // positive = forward
  double thigh_elevation = 0.17;    // rad, thigh above horizontal (knee above the hip)
  double shank_inclination = 0.17;  // rad, shank forward of vertical (ankle ahead of the knee)
  double upper_arm_flexion = 0.17;  // rad, upper arm forward of vertical
  double forearm_elevation = 0.2;   // rad, forearm below horizontal (negative = above)
  // Limb directions (unit, model frame, of the LEFT limb; the right one is mirrored in y), e.g.
  // measured on a posed skin. Zero: use the sagittal-plane angles above.
  Vec3 upper_arm_dir = Vec3::Zero();  // shoulder -> elbow
  Vec3 forearm_dir = Vec3::Zero();    // elbow -> wrist (the hand continues it)
  Vec3 thigh_dir = Vec3::Zero();      // hip -> knee
  Vec3 shank_dir = Vec3::Zero();      // knee -> ankle
};

/// The seated skeleton: joint centres and named points, model frame, m.
struct Skeleton {
  std::map<std::string, Vec3> joint;  // joint centre of each segment of segment_table()
  std::map<std::string, Vec3> point;  // named landmarks (see skeleton.cpp for the list)
  std::map<std::string, Mat3> axes;   // joint frame axes (columns) per segment
  double seat_height = 0.0;           // m, z of the seat surface (negative: below the H-point)
  double asis_width = 0.0;            // m, distance between the ASIS used for the pelvis
};

/// Builds the skeleton; throws std::invalid_argument (via anthropometry::validate against
/// `limits`) for an impossible body size, std::out_of_range if a needed dimension is missing.
Skeleton make_skeleton(const anthropometry::BodySize& size, const anthropometry::Dimensions& dims,
                       const SeatedPosture& posture, const anthropometry::Limits& limits);
/// The same against the shipped limits (anthropometry::limits(size.sex)).
Skeleton make_skeleton(const anthropometry::BodySize& size, const anthropometry::Dimensions& dims,
                       const SeatedPosture& posture = {});

}  // namespace hbm::body
