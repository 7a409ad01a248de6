// The occupant simulation core: the human body model of a body size, seated in a sled, driven by
// the sled's acceleration and by external forces at named body points ("force ports"), integrated
// in time with its own loads (gravity, joint resistance, scapula restraints). It is the FMI-free
// core that the HumanBody FMU wraps (issue 4); nothing here knows of FMI.
//
// Model/Data style: an OccupantModel is built once from an OccupantConfig and is constant; an
// OccupantState is plain, copyable, comparable data (time, [q; v], hysteresis histories, inputs)
// that serializes to bytes; an OccupantSimulation holds a model, a state and the workspace
// (integrator, multibody Data) and advances the state.
//
// FRAMES. The model frame (the multibody base frame) is x forward, y left, z up, origin at the
// H-point of the reference (seated) posture (hbm/body/topology.hpp). The sled frame is SAE J211:
// x forward, y right, z down. Both are fixed to the sled (the base moves with the sled and does
// not rotate), so a vector converts by C = diag(1, -1, -1) (model_to_sled / sled_to_model, one
// function, C = C^-1), and a position by p_sled = h_point + C p_model (h_point: the H-point in
// the sled frame, OccupantConfig::h_point). The base acceleration of the multibody algorithms is
// a0 = a_sled - g (hbm/multibody/algorithms.hpp), with a_sled = C a_sled_J211 and g = (0, 0,
// -gravity) in model coordinates: gravity points along the sled's down axis (+z J211).
//
// LOCAL J211 FRAME OF A BODY (accelerometers, angular rates, load cells). The body-fixed frame
// that coincides with the sled's J211 axes when the body is in the model's reference posture
// (q = neutral): x anterior, y right, z down of the segment as it sits in the reference seated
// posture, turning with the body. A vector w_body in body coordinates has the local components
// L_B w_body with the constant matrix L_B = C R_B0, R_B0 the body's rotation body -> model frame
// at q = neutral. (The model's body frames themselves follow the spine's curvature; the
// reference-posture frame is used so that every sensor reads in sled axes at the start.)
//
// INPUTS. The sled acceleration (m/s^2, J211 sled frame) and one force per port (N, J211 sled
// frame, acting on the body point of the port), each optionally with its first time derivative:
// after set_* at time t_set the input is u(t) = u0 + du (t - t_set) during the following
// advance_to calls (FMI 2.0 fmi2SetRealInputDerivatives of order 1), until set again.
//
// OUTPUT SIGN CONVENTIONS (SAE J211-1 and J1733, as the FMU issue states them):
//   * load cells: the force and moment that the LOWER body (the joint's parent) exerts on the
//     UPPER body (the joint's child), moment about the joint centre (the child's body origin),
//     components in the child's local J211 frame. For the neck this gives Fz > 0 in tension (the
//     neck pulls the head down, +z J211) and Fz < 0 in compression, and My > 0 when the neck
//     resists flexion (a nose-up moment on the head, +y right by the right-hand rule): the
//     "flexion moment" of J211, e.g. a head whose centre of gravity lies forward of the condyles,
//     held still under gravity, loads the upper neck with Fz = -m_head g (compression) and
//     My = +m_head g dx (flexion), dx the horizontal offset of the head CG ahead of the joint.
//     upper neck = joint C0C1 (the occipital condyles, upper body the head), lower neck = C7T1
//     (upper body C7), lumbar = L5S1 (upper body L5);
//   * accelerations (head CG, T1, pelvis): what an accelerometer fixed there reads, the specific
//     force a - g (a: the point's acceleration relative to an inertial frame, g: gravity) in the
//     body's local J211 frame; at rest on a seat it reads (0, 0, -9.81) (the seat pushes up), in
//     free fall 0;
//   * angles head.angle.y, t1.angle.y: the lateral component of the rotation vector (log map,
//     forces::rotation_vector) of the body's rotation relative to its reference posture, in sled
//     axes, with flexion (chin towards the chest, forward pitch) positive: the rotation about the
//     model's +y (left) axis, i.e. about -y J211;
//   * head angular velocity and acceleration: in the head's local J211 frame (right-handed: a
//     flexion motion has a negative y component);
//   * positions relative to the sled (J211 sled frame, origin of the sled frame); the pelvis point
//     is the H-point (the landmark "h_point", the hip joint centres' midpoint); T1 is the T1
//     vertebral body centre (landmark "T1"); velocities relative to the sled.
//
// LOADS. Uniform gravity and sled acceleration (through a0), the joint resistance of
// HumanBody::resistance (hbm/body/resistance.hpp), the scapula restraints (hbm/body/shoulder.hpp)
// the port forces and the environment (environment.hpp: seat and floor planes, head restraint,
// belts, the impactor, contact between body parts), whose histories are updated once per
// communication step like the joints'. Without a seat the body falls in the sled under gravity.
//
// TIME INTEGRATION AND THE COMMUNICATION STEP. advance_to(t) runs hbm::sim::Integrator, which
// stops exactly at t but RE-INITIALISES SUNDIALS at every call (integrator.hpp, "Deterministic
// restarts"), so that save()/restore() continues bit-identically; the hysteresis histories are
// updated once per advance_to as the laws require (characteristic.hpp). Consequence, a conflict
// with "the integrator's own steps do not depend on h": they do (every communication point
// restarts CVODE at order 1 / ARKODE's error history), and results for different communication
// steps differ, within the integration tolerance (tests/unit/test_occupant.cpp: 50 ms of a 10 g
// pulse with the default ERK, communication steps 1e-4 s, 1e-3 s and a mix: positions within
// 2.4e-7 m, head angle within 4.3e-7 rad; the internal step counts 2028, 1916 and 1923).
//
// FAILURES. A numerical failure (non-finite loads or accelerations, an integrator failure)
// throws OccupantError naming the stage ("joint resistance", "scapula restraints", "port forces",
// "dynamics (aba)", "integrator", "state check") and, when identifiable, the joint or body; the
// state stays that of the last successful advance_to.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hbm/anthropometry/body_size.hpp"
#include "hbm/body/human.hpp"
#include "hbm/body/model_data.hpp"
#include "hbm/forces/joint_resistance.hpp"
#include "hbm/forces/point_restraint.hpp"
#include "hbm/forces/posture.hpp"
#include "hbm/forces/thorax.hpp"
#include "hbm/multibody/data.hpp"
#include "hbm/sim/environment.hpp"
#include "hbm/sim/integrator.hpp"

namespace hbm::sim {

/// Model frame (x forward, y left, z up) <-> SAE J211 sled frame (x forward, y right, z down):
/// C = diag(1, -1, -1), its own inverse. For vectors (directions, velocities, forces, moments).
inline Vec3 model_to_sled(const Vec3& v) {
  return {v.x(), -v.y(), -v.z()};
}
inline Vec3 sled_to_model(const Vec3& v) {
  return model_to_sled(v);
}

/// One posture offset: the initial rotation of a joint (spherical or 6-DoF) away from the
/// reference posture. The joint resistance and restraints stay referenced to the reference
/// posture (an offset posture is loaded by them: no re-referencing yet).
struct JointAngle {
  std::string joint;             // the Model's joint name, e.g. "C0C1", "shoulder_l"
  Vec3 rotation = Vec3::Zero();  // rad, rotation vector of the body in its joint frame J
                                 // (J: x anterior, y left, z along the segment at neutral);
                                 // e.g. (0, 0.1, 0) flexes a spine level by 0.1 rad
};

/// Parses a posture written as text, the FMU's `posture` parameter: entries separated by ';',
/// each `joint=rx,ry,rz` (the JointAngle's joint name and rotation vector, rad), spaces allowed;
/// "" is no offset. E.g. "C0C1=0,0.1,0; knee_l=0,0.3,0". Throws std::invalid_argument
/// "OccupantConfig.posture[i] = '<entry>': <why>" for an entry without '=', a component count
/// other than 3 or a component that is not a finite number. Joint names are checked by
/// validate() and OccupantModel.
std::vector<JointAngle> parse_posture(std::string_view text);
/// The text parse_posture reads back to the same angles (shortest round-trip numbers).
std::string posture_text(const std::vector<JointAngle>& posture);

/// How the seated start is computed (OccupantSimulation, "THE SEATED START").
enum class SettleMethod : std::uint8_t {
  Implicit,    // "implicit": dynamic relaxation by backward Euler, steps <= 1 ms (the default)
  Integrator,  // "integrator": the time integrator of `integrator` (the method before issue 23,
               // when that was the explicit ARKODE ERK)
};
/// "implicit" or "integrator" (exact); throws std::invalid_argument naming the value otherwise.
SettleMethod parse_settle_method(std::string_view name);
std::string_view settle_method_name(SettleMethod m);

/// Posture maintenance (hbm/forces/posture.hpp): before t = 0 the body settles in its seat and
/// belts under gravity with the actuated joints locked; the locks' torques then become Hill-type
/// actuators' held torques.
struct PostureMaintenanceConfig {
  bool enabled = false;      // off: a cadaver (the thorax hub cases)
  bool all_joints = false;   // false: the 25 spine joints and both hips (the paper's choice); true:
                             // also the shoulder girdle, shoulders, elbows, wrists, knees, ankles
  double settle_time = 2.5;  // s, the settling before t = 0, (0, 10]
  double omega_max = 10.0;   // rad/s, the Hill curve's velocity scale, > 0
  double lock_stiffness = 300.0;  // N m/rad, the locks while settling, > 0
  double lock_damping = 3.0;      // N m s/rad, >= 0
  SettleMethod settle_method = SettleMethod::Implicit;
  bool follow_gravity = true;  // the held torques follow gravity on the current posture
                               // (forces/posture.hpp); false: constant, the settled torques
  bool operator==(const PostureMaintenanceConfig&) const = default;
};

/// The regions of the joint resistance's power (OccupantEnergy::resistance_power): the spine by
/// level and by kind of coordinate, the limbs by joint.
enum class ResistanceRegion : std::uint8_t {
  LumbarRotation,       // L5S1 .. L1L2 (joints of the bodies L5 .. L1), rotations
  LumbarTranslation,    // the same joints, translations (shear, compression)
  ThoracicRotation,     // T12L1 .. T1T2 (bodies T12 .. T1)
  ThoracicTranslation,  //
  CervicalRotation,     // C7T1 .. C0C1 (bodies C7 .. C1 and the head)
  CervicalTranslation,  //
  ShoulderGirdle,       // clavicles, scapulae
  Arms,                 // shoulders (upper arms), elbows, wrists
  Hips,                 // thighs' joints
  KneesAnkles,          // shanks' and feet's joints
  Other,                // any other coordinate with a resistance (the thorax's own are Thorax)
};
inline constexpr int kResistanceRegionCount = 11;
/// "lumbar rotation", "lumbar translation", ... (ResistanceRegion order).
std::string_view resistance_region_name(ResistanceRegion r);

/// Scale factors of the joint laws by region (OccupantConfig::resistance_scale), for sensitivity
/// studies and the identification of lumped in-vivo properties (issue 22): each law of the
/// region has its loads (loading curve and stop stiffness) times `stiffness` and its damping
/// times `damping`, and, where `hysteresis` >= 0, the hysteresis energy fraction eta of both
/// sides (forces/characteristic.hpp) set to it; deflections and stop onsets unchanged. Factors 1
/// and hysteresis -1 = the shipped laws.
struct ResistanceScale {
  std::array<double, kResistanceRegionCount> stiffness;   // 1, per ResistanceRegion, in (0, 100]
  std::array<double, kResistanceRegionCount> damping;     // 1, per ResistanceRegion, in (0, 100]
  std::array<double, kResistanceRegionCount> hysteresis;  // 1 (eta), per ResistanceRegion, in
                                                          // [0, 0.95]; -1: the law's own
  ResistanceScale() {
    stiffness.fill(1.0);
    damping.fill(1.0);
    hysteresis.fill(-1.0);
  }
  bool operator==(const ResistanceScale&) const = default;
};

/// Everything the occupant model is built from (SI). validate() checks it.
struct OccupantConfig {
  anthropometry::BodySize body_size = {anthropometry::Sex::Male, 1.74, 75.7,
                                       0.92 / 1.74};  // the 50M preset (m, kg, 1)
  double gravity = 9.81;        // m/s^2, magnitude, along the sled's down axis (+z J211); >= 0
  Vec3 h_point = Vec3::Zero();  // m, the H-point of the reference posture in the sled frame (J211)
  IntegratorOptions integrator = default_integrator();  // method, rtol, atol (m, rad, m/s,
                                                        // rad/s: y's units), max_step (s)
  std::vector<JointAngle> posture;                      // initial posture offsets by joint name
  double torso_angle = 0.0;  // rad, the whole body pitched about the H-point before seating, top
                             // rearward positive (a recline), |angle| < 0.8
  PostureMaintenanceConfig posture_maintenance;
  EnvironmentConfig environment;     // seat, belts, impactor, body-part contact (environment.hpp)
  ResistanceScale resistance_scale;  // the joint laws scaled by region (1: as shipped)
  bool in_vivo_laws = true;  // the spine's laws with the lumped in-vivo factors of the model data
                             // (body::ModelData::in_vivo, joint_resistance/in_vivo.json: muscles
                             // included, as the paper's laws); false: the in-vitro laws alone

  /// The default integrator (issue 23): ros2, the linearly implicit Rosenbrock W-method of order
  /// 2 (hbm/sim/implicit.hpp, Ros2) with a forward-difference Jacobian kept over many steps,
  /// rtol 3e-4, atol 3e-4 (its error weights: atol + rtol s, s = 1 m or rad for the
  /// configuration, |v| for the velocities), max_step 1 ms, steps of the communication step over
  /// powers of two. Why: the body's fastest modes are overdamped (dampers and the posture
  /// actuators' Hill slope on the light cervical vertebrae, the cushion's friction on the pelvis:
  /// |lambda| up to 2.7e5 1/s, `hbm model --modes`), which hold an explicit method at steps of
  /// about 1e-5 s whatever the tolerance; ros2 is stable across them. NBDL case, 0.3 s: ros2
  /// 2.6 s of wall time, the former default (ARKODE ERK, Dormand-Prince 5(4), rtol 1e-6, atol
  /// 1e-8) 8.7 s; against the reference (CVODE BDF, rtol 1e-8) every one of the 11 rated
  /// channels scores ISO/TS 18571 R >= 0.994 and HIC15, Nij and the chest deflection agree
  /// within 0.5 % (validation/tools/compare_runs.py); the 4.3 m/s hub's peak force is ERK's
  /// within 0.02 %. At rtol = atol = 1e-3: 1.7 s, R >= 0.976, but the hub's peak force 2.1 %
  /// low. CVODE BDF rebuilds its difference-quotient Jacobian (about 440 right-hand sides) after
  /// every restart, i.e. every communication point.
  static IntegratorOptions default_integrator();
};

/// Throws std::invalid_argument naming the field and its value ("OccupantConfig.gravity = -1:
/// ...") if the config is invalid: body size implausible (anthropometry::validate), gravity
/// negative, above 100 m/s^2 or not finite, h_point not finite or farther than 10 m, integrator
/// rtol <= 0, atol < 0, max_step < 0 or > 1 s, initial_step < 0, rk4_step <= 0,
/// max_num_steps <= 0, a posture angle not finite or |rotation| >= pi, a posture joint named
/// twice or empty. Joint names are checked against the model by OccupantModel.
void validate(const OccupantConfig& config);
/// The same, the body size checked against the limits of `data`'s regressions (and the regions
/// of its in-vivo factors against the ResistanceRegion ids).
void validate(const OccupantConfig& config, const body::ModelData& data);

/// The id of a region: resistance_region_name with '_' for ' ' ("cervical_rotation").
std::string resistance_region_id(ResistanceRegion r);

/// The factors the occupant applies to its joint laws: the user's `config.resistance_scale`
/// times, if config.in_vivo_laws, the data's in-vivo factors (stiffness and damping multiply; the
/// user's hysteresis, where >= 0, overrides the in-vivo one). Throws std::invalid_argument
/// naming the region for an in-vivo factor of an unknown region.
ResistanceScale effective_resistance_scale(const OccupantConfig& config,
                                           const body::ModelData& data);

/// The force ports, in this order (the FMU's port.<name>.* variables).
enum class Port : std::uint8_t {
  Sternum,        // "sternum": landmark mid_sternum (ribcage)
  ShoulderLeft,   // "shoulder_left": belt_shoulder_left (left clavicle, on the skin)
  ShoulderRight,  // "shoulder_right": belt_shoulder_right
  PelvisLeft,     // "pelvis_left": belt_lap_left (pelvis, skin in front of the left ASIS)
  PelvisRight,    // "pelvis_right": belt_lap_right
  Head,           // "head": head_cg
  KneeLeft,       // "knee_left": left_knee (the knee joint centre, on the shank)
  KneeRight,      // "knee_right": right_knee
  ChestLeft,      // "chest_left": belt_chest_left (ribcage, on the skin where the left
                  // shoulder strap of the NBDL harness runs down the chest)
  ChestRight,     // "chest_right": belt_chest_right
};
inline constexpr int kPortCount = 10;
/// "sternum", "shoulder_left", ... (the order of Port).
std::string_view port_name(int port);
/// The port of a name; throws std::invalid_argument naming it and listing the valid ones.
int port_index(std::string_view name);

/// A named body point where an external force may act.
struct ForcePort {
  std::string name;           // port_name()
  std::string landmark;       // the Model landmark it sits on
  int body = -1;              // body index
  Vec3 point = Vec3::Zero();  // m, in the body frame
  // On the chest (the landmark is a blended point, HumanBody::blended_points): the point is
  // carried like the skin over the flexible thorax, sum_k w_k X_k(p_k), and a force F acts as
  // w_k F on each carrier (as the belts' routing points there); `body` and `point` are then the
  // landmark's own single carrier, unused by the loads and kinematics.
  std::vector<int> blend_body;       // body indices
  std::vector<Vec3> blend_point;     // m, each body's frame
  std::vector<double> blend_weight;  // 1, > 0, sum 1
  /// Position (m, base coordinates) and velocity (m/s, base) of the port's point.
  Vec3 position(const Data& d) const;
  Vec3 velocity(const Data& d) const;
  /// Adds the force F (N, base coordinates) at the port to d.f_ext.
  void add_force(Data& d, const Vec3& F) const;
};

/// The occupant's loads by group (the stiffness audit: OccupantSimulation::modes).
enum class LoadGroup : std::uint8_t {
  Gravity,          // gravity and the sled's acceleration (the base acceleration a0)
  JointResistance,  // the joint laws (hbm/body/resistance.hpp)
  Thorax,           // the flexible thorax's elements and couplings
  Posture,          // posture maintenance: the locks or the actuators
  Restraints,       // point restraints: scapulae, costovertebral
  Ports,            // the port forces
  Seat,             // contact surfaces: cushion, back, floor, head restraint, impactor
  Belts,
  BodyContact,  // contact between body parts
};
inline constexpr int kLoadGroupCount = 9;
/// "gravity", "joint resistance", ... (LoadGroup order).
std::string_view load_group_name(LoadGroup g);

/// The energy flows of the occupant at a state (OccupantSimulation::energy()): the diagnostics of
/// where the body's motion gets and loses its energy. In the sled frame (the multibody model's
/// base is the sled, whose acceleration acts as the base acceleration a0 with gravity), the
/// equations of motion M qdd + h(q, v) + g(q; a0) = Q (Q the generalized loads, h the Coriolis and
/// centrifugal terms, which do no work) give the balance
///     dT/dt = sum over the load groups g of P_g,   P_g = Q_g . v,
/// with T = v^T M v / 2 the kinetic energy relative to the sled and Q_g the generalized force of
/// group g: its joint-space loads plus J^T of its external wrenches, and for the gravity group
/// -g(q; a0), the weight and the sled's inertial load -m a0 (computed as Q_g = tau_g - rnea(q, 0,
/// 0, a0_g; f_ext_g)). A negative P_g is the group taking energy from the motion (dissipating
/// or storing it), a positive one giving it. Integrated over time, P_g is the work of the group
/// on the body. The joint resistance's power is split further by region (tau_i v_i summed over
/// the coordinates of the region).
/// The body regions of the kinetic energy (OccupantEnergy::kinetic_region).
enum class BodyRegion : std::uint8_t {
  Head,   // the head
  Neck,   // C1 .. C7
  Torso,  // pelvis, L5 .. T1, the ribcage and the thorax's elements
  Arms,   // clavicles, scapulae, arms, hands
  Legs,   // thighs, shanks, feet
  Other,  // any other body (the impactor)
};
inline constexpr int kBodyRegionCount = 6;
/// "head", "neck", "torso", "arms", "legs", "other" (BodyRegion order).
std::string_view body_region_name(BodyRegion r);

/// Zero vectors, one per body region (Eigen's vectors are not zeroed by default construction).
inline std::array<Vec3, kBodyRegionCount> zero_regions() {
  std::array<Vec3, kBodyRegionCount> zero;
  zero.fill(Vec3::Zero());
  return zero;
}

struct OccupantEnergy {
  double time = 0.0;                                      // s
  double kinetic = 0.0;                                   // J, kinetic energy relative to the sled
  std::array<double, kBodyRegionCount> kinetic_region{};  // J, of each body region
  std::array<double, kLoadGroupCount> power{};            // W, P_g in LoadGroup order
  std::array<double, kResistanceRegionCount> resistance_power{};  // W, joint resistance by region
  /// N, J211 sled frame: the net force of each load group (LoadGroup order) on each body region
  /// (BodyRegion order): the sum of the linear parts of the group's external wrenches on the
  /// region's bodies, and for the gravity group the weight and the sled's inertial load, -m a0.
  /// With the force through the joints on the region's boundary (OccupantOutputs::momentum_rate
  /// less the sum of these), they make the region's linear momentum balance, Newton's second
  /// law: dP_r/dt = sum_g force[g][r] + joints_r. The joint-space loads (joint resistance,
  /// posture) have no external wrench: they act on a region through its boundary's joints.
  std::array<std::array<Vec3, kBodyRegionCount>, kLoadGroupCount> force = [] {
    std::array<std::array<Vec3, kBodyRegionCount>, kLoadGroupCount> zero;
    zero.fill(zero_regions());
    return zero;
  }();
};

/// One eigenmode of the occupant linearised at a state (OccupantSimulation::modes).
struct LinearMode {
  double re = 0.0, im = 0.0;      // 1/s, the eigenvalue lambda of the first-order system (im >= 0)
  double magnitude = 0.0;         // rad/s, |lambda|: what limits an explicit integrator's step
  double frequency = 0.0;         // Hz, |lambda| / (2 pi)
  double damping_ratio = 0.0;     // 1, -re / |lambda| (1 or more: an overdamped, real mode)
  std::string coordinate;         // the joint coordinate of largest kinetic energy in the mode,
                                  // "<joint> <tx|ty|tz|rx|ry|rz|x>" (joint frame axes), or
                                  // "thorax Maxwell <i>" for a mode of the auxiliary states
  std::string body;               // that coordinate's body
  double coordinate_share = 0.0;  // 1, its share of the mode's kinetic energy
  LoadGroup group = LoadGroup::Gravity;  // the load group that contributes most to the mode's
                                         // accelerations, |J_g z| largest
  double group_share = 0.0;              // 1, |J_g z| / sum over the groups
};

/// Thrown on a numerical failure of the simulation (see the header comment).
class OccupantError : public std::runtime_error {
 public:
  explicit OccupantError(const std::string& what) : std::runtime_error(what) {}
};

struct OccupantState;

/// The occupant model: built once from a config, constant afterwards.
class OccupantModel {
 public:
  /// Validates the config (validate()), builds the human (body::build_human) from the model data
  /// `data` (null: body::default_model_data()), its joint resistance and scapula restraints, and
  /// binds the force ports. Throws std::invalid_argument naming the field for a bad config (also
  /// an unknown or unsuitable posture joint).
  explicit OccupantModel(const OccupantConfig& config,
                         std::shared_ptr<const body::ModelData> data = {});

  const OccupantConfig& config() const { return config_; }
  const body::HumanBody& human() const { return human_; }
  /// The multibody model that is integrated: the human's, with the impactor appended as its last
  /// body when the impactor is enabled (human body indices, q and v ranges unchanged).
  const Model& model() const { return model_; }
  const Environment& environment() const { return *env_; }
  /// The impactor's body index (-1: none); its joint is prismatic along the model's x axis, q =
  /// its displacement (m, forward positive) from the start.
  int impactor() const { return impactor_; }
  const forces::ResistanceSet& resistance() const { return resistance_; }
  const forces::RestraintSet& restraints() const { return restraints_; }
  /// The flexible thorax's elements (forces/thorax.hpp); its Maxwell states follow q and v in y.
  const forces::ThoraxSet& thorax() const { return thorax_; }
  /// The posture actuators (empty without posture maintenance).
  const forces::PostureActuators& posture() const { return posture_; }
  /// The size of y: nq + nv + thorax().aux_size().
  int state_size() const { return model_.nq + model_.nv + thorax_.aux_size(); }
  const std::array<ForcePort, kPortCount>& ports() const { return ports_; }

  /// q at t = 0: the reference posture with the posture offsets (nq).
  const Eigen::VectorXd& initial_configuration() const { return q0_; }
  /// The state at t = 0: initial configuration, zero velocities, empty histories, zero inputs.
  OccupantState initial_state() const;
  /// A 64-bit key of the config (FNV-1a over its values): states carry it, and a state made for
  /// another config is refused by OccupantSimulation::restore.
  std::uint64_t key() const { return key_; }
  /// The model data's fingerprint (body::ModelData::fingerprint).
  std::uint64_t data_fingerprint() const { return data_->fingerprint; }
  /// The model data it was built from.
  const body::ModelData& data() const { return *data_; }

  /// a0 = a_sled - g in model coordinates (m/s^2) for a sled acceleration in J211 (m/s^2).
  Vec3 base_acceleration(const Vec3& sled_acc_j211) const;
  /// L_B = C R_B0 of body b (see "LOCAL J211 FRAME" in the header comment).
  const Mat3& local_frame(int body) const { return local_[static_cast<size_t>(body)]; }

  // Bodies and points of the outputs.
  int head() const { return head_; }                 // body "head" (child of C0C1)
  int t1() const { return t1_; }                     // body "T1"
  int t8() const { return t8_; }                     // body "T8"
  int pelvis() const { return pelvis_; }             // body "pelvis"
  int c7() const { return c7_; }                     // body "C7" (child of C7T1)
  int l5() const { return l5_; }                     // body "L5" (child of L5S1)
  const Vec3& head_cg() const { return head_cg_; }   // m, head body frame
  const Vec3& t1_point() const { return t1_pt_; }    // m, T1 body frame
  const Vec3& t8_point() const { return t8_pt_; }    // m, T8 body frame
  const Vec3& h_point() const { return h_pt_; }      // m, pelvis body frame
  const Vec3& h_point_model() const { return h0_; }  // m, model frame, reference posture
  int t10() const { return t10_; }                   // body "T10"

  /// A chest deflection gauge: a point on the chest wall and the spine at T10 (the paper's
  /// reference for the mid-sternum deflection).
  struct ChestGauge {
    std::string name;                 // "mid", "upper_left", ...
    int body = -1;                    // body carrying the chest point
    Vec3 point = Vec3::Zero();        // m, that body's frame
    Vec3 spine_point = Vec3::Zero();  // m, the T10 landmark, T10's frame
    Vec3 r0 = Vec3::Zero();           // m, chest point - spine point at q0, T10's frame
    Vec3 axis = Vec3::Zero();         // unit, T10's frame: the thorax's antero-posterior axis
                                      // (the model's +x at the reference posture)
  };
  /// mid-sternum, then upper_left, upper_right, lower_left, lower_right (landmarks chest_*).
  const std::array<ChestGauge, 5>& chest_gauges() const { return gauges_; }

 private:
  OccupantConfig config_;
  std::shared_ptr<const body::ModelData> data_;  // what human_ was built from
  body::HumanBody human_;
  Model model_;
  int impactor_ = -1;
  std::shared_ptr<const Environment> env_;
  forces::ResistanceSet resistance_;
  forces::RestraintSet restraints_;
  forces::ThoraxSet thorax_;
  forces::PostureActuators posture_;
  std::array<ForcePort, kPortCount> ports_;
  Eigen::VectorXd q0_;
  std::vector<Mat3> local_;
  std::uint64_t key_ = 0;
  int head_ = -1, t1_ = -1, t8_ = -1, pelvis_ = -1, c7_ = -1, l5_ = -1, t10_ = -1;
  std::array<ChestGauge, 5> gauges_;
  Vec3 head_cg_ = Vec3::Zero(), t1_pt_ = Vec3::Zero(), t8_pt_ = Vec3::Zero();
  Vec3 h_pt_ = Vec3::Zero(), h0_ = Vec3::Zero();
};

/// One input channel: u(t) = value + rate (t - t_set).
struct InputChannel {
  std::array<double, 3> value{};  // m/s^2 (sled) or N (port), J211 sled frame, at t_set
  std::array<double, 3> rate{};   // m/s^3 or N/s, first time derivative
  double t_set = 0.0;             // s, the time the value holds at
  bool operator==(const InputChannel&) const = default;
};

/// The complete state of a simulation: plain data, copyable, comparable (bitwise-exact ==).
struct OccupantState {
  std::uint64_t model_key = 0;         // OccupantModel::key() of the model it belongs to
  double time = 0.0;                   // s
  std::vector<double> y;               // [q (nq); v (nv); u (thorax Maxwell states)]: rad, m,
                                       // unit quaternions; rad/s, m/s; m
  double h_next = 0.0;                 // s, the integrator's next initial step (0 = automatic)
  forces::ResistanceState resistance;  // joint-resistance hysteresis
  forces::RestraintState restraints;   // scapula-restraint hysteresis
  EnvironmentState environment;        // contact penetrations, belt material and strains
  forces::ThoraxState thorax;          // thorax elements' hysteresis
  forces::PostureState posture;        // posture maintenance: phase, held torques, locks
  InputChannel sled_acc;               // m/s^2, J211 sled frame
  std::array<InputChannel, kPortCount> port_force;  // N, J211 sled frame, Port order
  // integrator.method ros2: the state (serialize(), with no base of its own) at which the
  // Jacobian in use was built, so that a restored state continues with the same Jacobian, bit
  // for bit; empty for the other methods and before the first ros2 step.
  std::vector<std::uint8_t> jacobian_base;
  bool operator==(const OccupantState&) const = default;

  /// Bytes: magic "HBMOCCST", format version (u32), payload size (u64), payload (little-endian),
  /// FNV-1a 64 checksum of the payload (u64).
  std::vector<std::uint8_t> serialize() const;
  /// The inverse of serialize(). Throws std::invalid_argument naming what is wrong: too short,
  /// wrong magic (not an occupant state), unsupported version, size mismatch, checksum mismatch
  /// (corrupted), malformed payload (a count out of range, trailing bytes).
  static OccupantState deserialize(std::span<const std::uint8_t> bytes);
};

/// The occupant model of a config and model data from a process-wide cache of models (at most
/// kModelCacheEntries, the oldest dropped first), built on a miss: a model is constant once
/// built, so every simulation (every FMU instance of a process) with the same config and data
/// shares one. Keyed by the config (OccupantModel::key()) and the data's content
/// (body::ModelData::fingerprint). Throws as the OccupantModel constructor. Thread-safe.
inline constexpr size_t kModelCacheEntries = 4;
std::shared_ptr<const OccupantModel> shared_occupant_model(
    const OccupantConfig& config, std::shared_ptr<const body::ModelData> data);
/// Empties that cache (the models stay alive while simulations hold them).
void clear_model_cache();

/// Empties the process-wide cache of seated starts (OccupantSimulation, "THE SEATED START"): the
/// next simulation of every key settles afresh. For tests and benchmarks of the settling.
void clear_seated_start_cache();

/// Where an OccupantSimulation's seated start may come from and go (see "SEATED-START STORES" at
/// its constructor).
struct SeatedStartOptions {
  bool reuse = true;  // take a start of the same key from the process-wide cache or a store;
                      // false: settle afresh (the result still enters the cache)
  std::vector<std::filesystem::path> read;  // stores looked in after the cache, in order, before
                                            // the model data's own seated_starts/
  std::filesystem::path write;              // a store a settled start is written to; empty: none
};

/// The file name of the seated start of `key` in a store: 16 lower-case hexadecimal digits of
/// the key and ".hbmseat".
std::string seated_start_file_name(std::uint64_t key);

/// Joint loads of one load cell (see "OUTPUT SIGN CONVENTIONS").
struct LoadCell {
  Vec3 force = Vec3::Zero();   // N, on the upper body from the lower, upper body's local J211
  Vec3 moment = Vec3::Zero();  // N m, about the joint centre, same frame
};

/// Kinematics of one port.
struct PortKinematics {
  Vec3 position = Vec3::Zero();  // m, J211 sled frame, relative to the sled origin
  Vec3 velocity = Vec3::Zero();  // m/s, J211 sled frame, relative to the sled
};

/// The outputs at the current state (all SI, all finite; see "OUTPUT SIGN CONVENTIONS").
struct OccupantOutputs {
  double time = 0.0;                              // s
  Vec3 head_cg_position = Vec3::Zero();           // m, J211 sled frame
  Vec3 t1_position = Vec3::Zero();                // m, J211 sled frame
  Vec3 t8_position = Vec3::Zero();                // m, J211 sled frame (T8 vertebral body)
  Vec3 pelvis_position = Vec3::Zero();            // m, J211 sled frame (the H-point)
  double head_angle_y = 0.0;                      // rad, flexion positive, relative to the sled
  double t1_angle_y = 0.0;                        // rad, flexion positive, relative to the sled
  Vec3 head_cg_acceleration = Vec3::Zero();       // m/s^2, specific force, head local J211
  Vec3 t1_acceleration = Vec3::Zero();            // m/s^2, specific force, T1 local J211
  Vec3 pelvis_acceleration = Vec3::Zero();        // m/s^2, specific force, pelvis local J211
  Vec3 head_angular_velocity = Vec3::Zero();      // rad/s, head local J211
  Vec3 head_angular_acceleration = Vec3::Zero();  // rad/s^2, head local J211
  LoadCell upper_neck;                            // C0C1, head local J211
  LoadCell lower_neck;                            // C7T1, C7 local J211
  LoadCell lumbar;                                // L5S1, L5 local J211
  // Femur section loads taken AT THE KNEE JOINT CENTRE (the distal femur, joints knee_l /
  // knee_r; not at a Hybrid III's mid-femur load cell, which would add the inertia of the distal
  // half of the thigh): the wrench that the shank subtree (shank, foot, toes) transmits to the
  // thigh through the knee, moment about the knee joint centre, from the same RNEA pass as the
  // other load cells (the negative of that pass's joint wrench on the shank). Frame: the femur
  // load cell frame of the thigh, fixed in it: z along the femur from the hip joint centre to the
  // knee joint centre (distal; "down" in a standing posture), y to the body's right (the thigh's
  // local J211 y), x = y cross z (anterior when standing; up in the seated reference posture,
  // where the femur points forward). The local J211 frame of the thigh itself (z down when
  // seated) would put the axial force in Fx. As J211 femur load cells (a distal part pulling the
  // proximal part, +z, is tension): Fz > 0 in tension, Fz < 0 in compression.
  LoadCell femur_left;                           // knee_l, left femur load cell frame
  LoadCell femur_right;                          // knee_r, right femur load cell frame
  std::array<PortKinematics, kPortCount> ports;  // Port order
  EnvironmentLoads environment;                  // seat, belt and impactor loads (J211 sled)
  double impactor_force = 0.0;     // N, the impactor's force on the body, positive pressing
                                   // (from its deceleration: m (qdd + a0 . e), e its axis)
  double impactor_position = 0.0;  // m, the face's travel from its start towards the body
  // Chest deflection (compression positive): a chest point's displacement relative to the spine
  // at T10, along the thorax's antero-posterior axis fixed in T10 (OccupantModel::ChestGauge):
  // D = (r0 - r) . n, r = R_T10^T (p - p_T10). Happee et al. 1998: "the mid-sternum
  // displacement with respect to the spine at T10 level".
  double chest_deflection = 0.0;               // m, mid-sternum
  std::array<double, 4> chest_deflection_4{};  // m, upper_left, upper_right, lower_left,
                                               // lower_right (THOR-50M sensor positions)
  double chest_deflection_rate = 0.0;          // m/s, dD/dt of the mid-sternum
  double chest_vc = 0.0;  // m/s, viscous criterion 1.3 (dD/dt) (D / 0.229 m), the 50th male's
                          // chest depth (RATING-AND-INJURY.md; Lau & Viano 1986), instantaneous
  // The linear momentum of each body region relative to the sled (BodyRegion order) and its
  // rate: P_r = sum over the region's bodies of m v_c, dP_r/dt = sum of m a_c (v_c, a_c the body's
  // centre of mass's velocity and acceleration relative to the sled). The balance by load group
  // is OccupantEnergy::force.
  std::array<Vec3, kBodyRegionCount> momentum = zero_regions();       // N s, J211 sled frame
  std::array<Vec3, kBodyRegionCount> momentum_rate = zero_regions();  // N, J211 sled frame
  OccupantEnergy energy;    // the kinetic energy and the load groups' powers (energy()), when
  bool has_energy = false;  // it was computed: outputs(true) (9 extra load evaluations)
  // The 25 spine joints (body::spine_joints() order, L5S1 .. C0C1): the upper vertebra's motion
  // relative to the lower, in the joint frame (x anterior, y left, z up; the lower body's).
  struct SpineJoint {
    Vec3 rotation = Vec3::Zero();     // rad, rotation vector: y > 0 flexion, x lateral bending
                                      // (to the right +), z axial rotation (to the left +)
    Vec3 translation = Vec3::Zero();  // m: x > 0 anterior shear, z > 0 distraction
  };
  std::vector<SpineJoint> spine;
};

/// The three load cells only.
struct NeckLumbarLoads {
  LoadCell upper_neck;  // C0C1, head local J211
  LoadCell lower_neck;  // C7T1, C7 local J211
  LoadCell lumbar;      // L5S1, L5 local J211
};

/// A model, its state and the workspace: advances the state in time.
class OccupantSimulation {
 public:
  /// Starts at model->initial_state(); with posture maintenance, first settles the body (the
  /// locked-joint static simulation, config().posture_maintenance.settle_time long, gravity on,
  /// no sled acceleration, no port forces), then sets the actuators' torques to the locks' and
  /// starts at t = 0 from the settled configuration at rest. Throws OccupantError if the settling
  /// fails.
  ///
  /// THE SEATED START. The settling is a dynamic relaxation: the equations of motion, integrated
  /// over settle_time with the histories updated every 5 ms and kinetic damping (every velocity
  /// zeroed when the kinetic energy has passed a peak, checked every 5 ms). SettleMethod::Implicit
  /// (the default) integrates them by backward Euler (hbm/sim/implicit.hpp) in steps of at most
  /// 1 ms, halved where Newton fails; SettleMethod::Integrator by config().integrator (before
  /// issue 23, with the explicit ARKODE ERK: the light cervical vertebrae and the joints'
  /// damping then held it at steps of about 1e-5 s, a minute of wall time). Both end in the same
  /// settled state to within the path's own spread: a seated body on friction has no unique
  /// equilibrium, and the relaxation's path decides which one it reaches (50M, NBDL set-up:
  /// H-point within 0.05 mm, head CG within 0.25 mm, T1 within 0.2 mm of the explicit ERK's).
  /// The result is deterministic; a process-wide cache of seated starts (32 entries) keyed by the
  /// config (without the integrator's options for the implicit method) and the model data's
  /// content (body::ModelData::fingerprint) hands the same state again to every later
  /// simulation with that key (settle_report().cached), bit-identical to what the settling
  /// would compute.
  ///
  /// SEATED-START STORES. A store is a directory of seated starts, one file per key
  /// (seated_start_file_name): magic "HBMSEATS", format version (u32), the key (u64), payload size
  /// (u64), payload (the SettleReport, then the settled OccupantState::serialize() bytes),
  /// FNV-1a 64 checksum of the payload (u64). On a miss of the process-wide cache the stores of
  /// options.read and then the model data's own (body::ModelData::root / "seated_starts", which
  /// the FMU ships in resources/ for the validation cases' set-ups, and which the data's
  /// fingerprint leaves out) are looked in: a file of the key whose contents fit this model
  /// (OccupantSimulation::restore's checks) is taken (settle_report().cached, .file); one that
  /// does not is passed over, and why is in settle_report().store_note. A start settled here is
  /// written to options.write if given (a failure to write is in store_note, not thrown). A
  /// stored start is what the build that wrote it settled: bit for bit what this build settles
  /// when both are the same build (a test checks the shipped ones against a fresh settling).
  explicit OccupantSimulation(std::shared_ptr<const OccupantModel> model,
                              const SeatedStartOptions& options = {});

  /// What the settling did (zeros without posture maintenance).
  struct SettleReport {
    double time = 0.0;                 // s, simulated settling time
    Vec3 h_point_move = Vec3::Zero();  // m, J211 sled frame: the H-point's move while settling
    double final_speed = 0.0;          // m/s, the fastest body origin's speed at its end
    std::string fastest;               // that body
    long steps = 0;                    // integrator steps taken
    long evaluations = 0;              // evaluations of the loads and accelerations
    long jacobians = 0;                // Jacobians built (implicit relaxation)
    bool cached = false;               // taken from the cache of seated starts or a store
                                       // (no work)
    std::string file;                  // the store file it was taken from (empty otherwise)
    std::string written;               // the store file it was written to (empty otherwise)
    std::string store_note;            // store files passed over and writes that failed, why
  };
  /// The key of this simulation's seated start (the config without the integrator's options for
  /// the implicit settling, and the model data's fingerprint); 0 without posture maintenance.
  std::uint64_t seated_start_key() const { return seated_start_key_; }
  const SettleReport& settle_report() const { return settle_; }
  ~OccupantSimulation();
  OccupantSimulation(const OccupantSimulation&) = delete;
  OccupantSimulation& operator=(const OccupantSimulation&) = delete;

  const OccupantModel& model() const { return *model_; }
  double time() const { return state_.time; }
  const OccupantState& state() const { return state_; }

  /// The sled acceleration (m/s^2, J211 sled frame) from now on, with its time derivative
  /// (m/s^3). Throws std::invalid_argument naming "sled.acc" if not finite.
  void set_sled_acceleration(const Vec3& acc, const Vec3& rate = Vec3::Zero());
  /// A port's force (N, J211 sled frame) from now on, with its time derivative (N/s). Throws
  /// std::invalid_argument naming "port.<name>.force" if not finite, or for a bad port.
  void set_port_force(int port, const Vec3& force, const Vec3& rate = Vec3::Zero());
  void set_port_force(std::string_view port, const Vec3& force, const Vec3& rate = Vec3::Zero());

  /// Integrates to t_end (s, >= time()); afterwards time() == t_end exactly. Throws
  /// std::invalid_argument for t_end < time() or non-finite, OccupantError on a numerical
  /// failure (the state is then unchanged).
  void advance_to(double t_end);

  /// A copy of the state; restore(save()) continues bit-identically.
  OccupantState save() const { return state_; }
  /// Continues from a state. Throws std::invalid_argument naming what does not match this model
  /// (model key, sizes, non-finite values).
  void restore(const OccupantState& s);

  /// The outputs at the current state (accelerations from the forward dynamics at the current
  /// inputs; joint loads from an inverse-dynamics pass, rnea, at those accelerations). Throws
  /// OccupantError naming the quantity if anything is not finite. With `with_energy` also the
  /// energy flows (energy(); has_energy set): a load evaluation per load group more, which a
  /// caller that does not read them (the FMU, until an energy.* output is asked for) skips.
  OccupantOutputs outputs(bool with_energy = true) const;
  /// The kinetic energy and the power of each load group at the current state and inputs (see
  /// OccupantEnergy). Throws OccupantError if a load is not finite.
  OccupantEnergy energy() const;
  /// The joint loads if the body were held still in its current configuration and velocity
  /// (qdd = 0): rnea at the current state and loads. For quasi-static checks.
  NeckLumbarLoads held_loads() const;

  /// The stiffness audit: the model linearised at the current state and inputs (forward
  /// differences, hbm/sim/implicit.hpp), the `count` eigenmodes of the first-order system
  /// d(dq, v, u)/dt of largest |lambda|, largest first, each with the coordinate and the load
  /// group it belongs to (LinearMode). The histories are held. Throws OccupantError if the loads
  /// are not finite. `undamped`: the velocity dependence of the loads (dampers, friction, the
  /// Hill curve) left out, d(dv/dt)/dv = 0 and the Maxwell states frozen: the frequencies of
  /// the springs and contacts alone, what limits a scheme that treats the damping implicitly.
  std::vector<LinearMode> modes(int count, bool undamped = false);

  /// The integrator's work since construction / the last restore (summed over advance_to).
  Integrator::Stats stats() const;

 private:
  struct Impl;
  void settle();
  void relax_to(double t_end);      // backward Euler to t_end, then the histories (settling)
  void advance_ros2(double t_end);  // integrator.method ros2 (advance_to's integration)
  // Throws std::invalid_argument (message prefixed by pre) if s does not fit this model.
  void check_state(const OccupantState& s, const std::string& pre) const;
  std::shared_ptr<const OccupantModel> model_;
  OccupantState state_;
  std::unique_ptr<Impl> impl_;
  SettleReport settle_;
  std::uint64_t seated_start_key_ = 0;
};

}  // namespace hbm::sim
