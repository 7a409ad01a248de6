// The occupant's surroundings: the seat (cushion and back planes, optional floor and head
// restraint), the belts (the NBDL harness or a 3-point belt), the thorax impactor and the contact
// between body parts. Built once from an EnvironmentConfig for one human model and constant; the
// histories (penetrations, belt material and strains) live apart in an EnvironmentState.
//
// FRAMES. Everything here is fixed to the sled, i.e. to the multibody base: geometry is given in
// the SAE J211 sled frame (x forward, y right, z down; m) and converted to the model frame by
// p_model = h0 + C (p_sled - h_point) (occupant.hpp), h0 the H-point in the model frame.
//
// SEAT. The paper's NBDL seat: "The seat was modelled as two rigid planes". Cushion and back are
// finite planes (contact/penalty.hpp, Plane) meeting in a line across the seat through the seat
// point; the cushion rises towards the front by cushion_angle, the back leans rearward by
// back_angle. Placement "fit": the cushion plane is moved (along its normal) until it touches
// the lowest skin node of the pelvis and thighs, the back plane until it touches the rearmost
// node of the pelvis and trunk, the floor the lowest foot node, the head restraint the rearmost
// head node (less its gap): the body starts just in contact, gravity then compresses the skin.
// Placement "given": the seat point, floor height and head restraint x as given.
// Which skin nodes meet which surface (MADYMO-style contact definitions by body group):
//   cushion         pelvis, thighs, L5..L3
//   back            pelvis, L5..T1, ribcage, scapulae, clavicles, upper arms
//   floor           shanks, feet, toes
//   head restraint  head, C1..C3
//   impactor        ribcage, T1..T12, clavicles, scapulae, upper arms, forearms, hands
//
// BELTS (contact/belt.hpp), routing points on the model's belt landmarks (the FMU's ports
// shoulder_<side>, chest_<side>, pelvis_<side>), anchors at fixed offsets from those landmarks'
// initial positions (kHarness*, kThreePoint* below; chosen for the 50M so that the straps run
// as in the NBDL photographs and a 3-point belt as in a car; they scale with the body's belt
// points, not with the seat):
//   NBDL harness (Ewing & Thomas 1972; the paper: "The harness belt was modelled using MADYMO
//   conventional belts"): two shoulder straps, each from an anchor behind the seat back at
//   shoulder height over the shoulder (belt_shoulder_<side>) and down the chest
//   (belt_chest_<side>) to the lap belt at the pelvis (belt_lap_<side>); a lap belt
//   from an anchor beside the left hip across belt_lap_left and belt_lap_right to an anchor beside
//   the right hip; an inverted-V pelvic strap, two straps from the lap points down between the
//   thighs to anchors on the cushion's front half.
//   3-point belt, D-ring above and behind the left shoulder (a driver): the diagonal from the
//   D-ring over belt_shoulder_left and across the chest (belt_diagonal_upper, belt_diagonal_lower:
//   over the upper and lower rows of thorax elements) to a buckle beside the right hip, and the lap
//   belt from the buckle across belt_lap_right and belt_lap_left to an anchor beside the left hip.
//   With BeltConfig::slip the belts slide through their routing points on the body (shoulder,
//   chest and lap points; friction BeltConfig::friction); the ends are fixed.
//
// IMPACTOR. The blunt thorax impact of the paper (Neathery 1974; Lebarbe 2012): a rigid body of
// given mass on a prismatic joint along the sled's x axis (a guided ram; appended to the human's
// multibody model as its last body, so it is part of the state), a flat disk face
// (contact/penalty.hpp, Disk: 152.4 mm, 12.7 mm edge radius) whose centreline is at the
// mid-sternum's height (plus an offset) in the mid-sagittal plane, starting `gap` in front of the
// skin at `velocity` rearward. Its force is derived from its deceleration, F = m (qdd + a0 . e),
// as in the test.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "hbm/body/human.hpp"
#include "hbm/contact/belt.hpp"
#include "hbm/contact/internal.hpp"
#include "hbm/contact/penalty.hpp"

namespace hbm::sim {

enum class BeltSystem : std::uint8_t { None, NbdlHarness, ThreePoint };
/// "none", "nbdl_harness", "three_point".
std::string_view belt_system_name(BeltSystem b);
/// The system of a name; throws std::invalid_argument naming the value and the valid ones.
BeltSystem belt_system(std::string_view name);

struct SeatConfig {
  bool enabled = false;              // the cushion plane (and the back, if `back`)
  bool back = true;                  // the back plane (false: a flat surface without back support)
  bool fit = true;                   // placement "fit" (true) or "given" (see the header comment)
  Vec3 point = Vec3::Zero();         // m, J211 sled frame: the line where cushion and back meet, in
                                     // the mid-sagittal plane (y ignored); "given" only
  double cushion_angle = 0.0;        // rad, cushion pitch, front edge up positive, (-0.5, 0.5)
  double back_angle = 0.0;           // rad, back from vertical, top rearward positive, (-0.3, 0.8)
  double cushion_length = 0.6;       // m, cushion from the seat point forward, > 0
  double back_height = 0.8;          // m, back from the seat point up, > 0
  double width = 0.6;                // m, both planes, > 0
  bool floor = false;                // a horizontal floor under the feet
  double floor_z = 0.5;              // m, J211 sled z of the floor (down positive); "given" only
  bool head_restraint = false;       // a vertical plane behind the head
  double head_restraint_x = -0.35;   // m, J211 sled x of its surface; "given" only
  double head_restraint_gap = 0.05;  // m, "fit": gap behind the head's rearmost node, >= 0
  bool operator==(const SeatConfig&) const = default;
};

/// m, model frame (x forward, y left, z up), offsets of the anchors from the initial position of
/// a belt landmark, given for the left side (the right mirrors y).
inline const Vec3 kHarnessShoulderAnchor{-0.25, 0.0, -0.05};  // from belt_shoulder_<side>:
                                                              // behind the seat back
inline const Vec3 kHarnessLapAnchor{-0.12, 0.14, -0.16};      // from belt_lap_<side>: beside
                                                              // and below the hip
inline const Vec3 kHarnessPelvicAnchor{0.12, -0.09, -0.17};   // from belt_lap_<side>: on the
                                                              // cushion between the thighs
inline const Vec3 kThreePointDRing{-0.15, 0.10, 0.10};        // from belt_shoulder_left
inline const Vec3 kThreePointBuckle{-0.12, -0.10, -0.13};     // from belt_lap_right (the lap
                                                              // anchor: kHarnessLapAnchor from
                                                              // belt_lap_left)

struct BeltConfig {
  BeltSystem system = BeltSystem::None;
  bool slip = true;         // the belts may slip through their routing points (capstan law)
  double slack = 0.0;       // m, per belt, >= 0
  double pretension = 0.0;  // N, per belt, >= 0
  double friction = 0.3;    // 1, at the routing points that allow slip, >= 0
  bool snug = true;  // after the seated start's settling, the belts taken in to the settled body:
                     // a segment left slacker than `slack` and `pretension` give at the settled
                     // geometry is shortened to that (the harness tightened once the occupant
                     // sits; a taut segment keeps its tension, so the body stays at rest)
  bool operator==(const BeltConfig&) const = default;
};

struct ImpactorConfig {
  bool enabled = false;
  double mass = 23.4;           // kg, (0, 1e6] (the hub of Neathery 1974 and Lebarbe 2012;
                                // a very heavy one is a ram at constant speed)
  double velocity = 4.3;        // m/s, initial speed towards the body (rearward), >= 0
  double height = 0.0;          // m, centreline above the mid-sternum landmark (up positive)
  double gap = 0.002;           // m, face to skin at t = 0, >= 0
  double radius = 0.0762;       // m, face radius (152.4 mm diameter)
  double edge_radius = 0.0127;  // m
  bool operator==(const ImpactorConfig&) const = default;
};

/// How the limbs are held in the set-up (a load case's assumption, not anatomy): point restraints
/// (hbm/forces/point_restraint.hpp), each a 3-axis linear spring-damper (kLimbHoldStiffness,
/// kLimbHoldDamping) unloaded in the reference posture.
struct LimbHoldConfig {
  bool hands_on_thighs = false;  // each hand (at the wrist) held at its place over its thigh:
                                 // the volunteer's hands resting on, or gripping, his thighs
  bool feet_held = false;        // each foot (at the ankle) held at its place relative to the
                                 // sled: feet braced on, or strapped to, a footrest
  bool operator==(const LimbHoldConfig&) const = default;
};
/// N/m per axis: the hold's stiffness, a hand's or foot's soft tissue and the strap or grip in
/// series, of the order of the shoulder belt's webbing over its length (an assumption of the
/// NBDL set-up, validation/cases/data/SOURCE.md; its sensitivity there).
inline constexpr double kLimbHoldStiffness = 5000.0;
/// N s/m per axis: about critical for a 2 kg hand and forearm on kLimbHoldStiffness (2 sqrt(k m)
/// = 200).
inline constexpr double kLimbHoldDamping = 200.0;

struct EnvironmentConfig {
  SeatConfig seat;
  BeltConfig belts;
  ImpactorConfig impactor;
  bool internal_contact = false;  // contact between body parts (default_internal_pairs)
  LimbHoldConfig limbs;           // the limbs held in the set-up (none by default)

  bool operator==(const EnvironmentConfig&) const = default;
};

/// Throws std::invalid_argument "OccupantConfig.environment.<field> = <value>: <why>".
void validate(const EnvironmentConfig& c);

/// The impactor face's centre at t = 0 (m, model frame) for the human at configuration q0 (of
/// human.model): at the mid-sternum's height plus `height`, in the mid-sagittal plane, `gap` in
/// front of the frontmost skin node of the chest within the face's radius.
Vec3 impactor_start(const ImpactorConfig& c, const body::HumanBody& human,
                    const Eigen::VectorXd& q0);

/// The named belts' order for outputs: "shoulder_left", "shoulder_right", "lap", "pelvic_left",
/// "pelvic_right", "diagonal". A system uses a subset; the others carry no force.
inline constexpr std::array<std::string_view, 6> kBeltNames = {
    "shoulder_left", "shoulder_right", "lap", "pelvic_left", "pelvic_right", "diagonal"};

/// The histories of the environment.
struct EnvironmentState {
  std::vector<contact::ContactHistory> surfaces;  // per surface (Environment::surfaces order)
  std::vector<contact::BeltState> belts;          // per built belt
  contact::InternalState internal;                // body-part contact
  bool operator==(const EnvironmentState&) const = default;
};

/// What the environment does at the current state (all SI, J211 sled frame).
struct EnvironmentLoads {
  Vec3 cushion = Vec3::Zero();                   // N, resultant force of the cushion on the body
  Vec3 back = Vec3::Zero();                      // N, of the back
  Vec3 floor = Vec3::Zero();                     // N, of the floor
  Vec3 head_restraint = Vec3::Zero();            // N, of the head restraint
  Vec3 impactor = Vec3::Zero();                  // N, of the impactor face on the body
  std::array<double, kBeltNames.size()> belt{};  // N, per kBeltNames: the tension of the
                                                 // segment at the belt's first point
  std::array<double, kBeltNames.size()> belt_max{};  // N, per kBeltNames: the largest segment
                                                     // tension along the belt (the friction at
                                                     // its routing points makes them differ)
  double max_penetration = 0.0;  // m, deepest skin node in any seat surface or impactor
};

/// The environment, built once.
class Environment {
 public:
  enum class SurfaceKind : std::uint8_t { Cushion, Back, Floor, HeadRestraint, Impactor };

  /// `human`: the body; `model`: its multibody model, possibly with the impactor appended
  /// (impactor_body >= 0); `q0` the initial configuration of `model`; `h_point`: the H-point in
  /// the sled frame (m, J211); `h0`: in the model frame. `skin_law`, `webbing`: the default
  /// characteristics (model data); `chin_chest_law`: the law of the body-part contact
  /// head-ribcage (the chin on the chest).
  Environment(const EnvironmentConfig& config, const body::HumanBody& human, const Model& model,
              const Eigen::VectorXd& q0, int impactor_body, const Vec3& h_point, const Vec3& h0,
              const contact::ContactLaw& skin_law, const contact::BeltMaterial& webbing,
              const contact::ContactLaw& chin_chest_law);
  Environment(const Environment&) = delete;
  Environment& operator=(const Environment&) = delete;

  const EnvironmentConfig& config() const { return config_; }
  const contact::NodeSet& nodes() const { return nodes_; }
  int impactor_body() const { return impactor_body_; }
  const std::vector<contact::Belt>& belts() const { return belts_; }
  /// For each built belt, its index in kBeltNames.
  const std::vector<int>& belt_slots() const { return belt_slot_; }
  int surface_count() const { return static_cast<int>(surfaces_.size()); }
  SurfaceKind surface_kind(int i) const { return kind_[static_cast<size_t>(i)]; }
  const contact::SkinContact& surface(int i) const { return surfaces_[static_cast<size_t>(i)]; }
  const contact::InternalContact* internal() const { return internal_.get(); }
  /// Model-frame placement of the seat (for documentation, tests and plots): the cushion and
  /// back planes' origin and normal (m, unit), valid when enabled.
  struct PlaneInfo {
    bool enabled = false;
    Vec3 origin = Vec3::Zero();   // m, model frame
    Vec3 normal = Vec3::UnitZ();  // unit, model frame, towards the body
  };
  PlaneInfo cushion() const { return cushion_; }
  PlaneInfo back() const { return back_; }
  PlaneInfo floor() const { return floor_; }
  PlaneInfo head_restraint() const { return head_restraint_; }

  /// The histories at t = 0; `data` after forward_kinematics at q0.
  EnvironmentState initial_state(const Data& data) const;
  /// Which of the environment's forces apply() adds (bits; the stiffness audit takes them apart).
  enum Part : unsigned {
    kSurfaces = 1,  // seat cushion and back, floor, head restraint, impactor
    kBelts = 2,
    kInternal = 4,  // contact between body parts
    kAll = 7,
  };
  /// Adds the environment's forces to data.f_ext; `data` after forward_kinematics with
  /// velocities. Fills `loads` if not null. Returns false (with `what` set to the stage and
  /// body) if a force is not finite. `parts`: which forces (Part bits).
  bool apply(Data& data, const EnvironmentState& state, EnvironmentLoads* loads, std::string* what,
             unsigned parts = kAll) const;
  /// The histories, once per accepted step.
  void update(const Data& data, EnvironmentState& state) const;

 private:
  // apply()'s stages; with `what`, a check after each that names the first non-finite one.
  bool add_forces(Data& data, const EnvironmentState& state, EnvironmentLoads* loads,
                  std::string* what, unsigned parts) const;
  EnvironmentConfig config_;
  contact::NodeSet nodes_;
  std::vector<contact::SkinContact> surfaces_;
  std::vector<SurfaceKind> kind_;
  std::vector<contact::Belt> belts_;
  std::vector<int> belt_slot_;
  std::unique_ptr<contact::InternalContact> internal_;
  int impactor_body_ = -1;
  PlaneInfo cushion_, back_, floor_, head_restraint_;
};

}  // namespace hbm::sim
