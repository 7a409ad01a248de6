// Lumped joint resistance of whole joints: revolute, spherical (limbs) and 6-DoF (spine) joints of
// a Model, built from one 1-D Characteristic (characteristic.hpp) per joint coordinate.
//
// JOINT FRAME AND ANGLES. The joint frame J (hbm/multibody/model.hpp) is, for every joint here,
// x anterior, y left, z up in the neutral posture. The rotation of the body in J is decomposed into
// the rotation vector (log map) phi = theta * axis (rad), whose components are
//     phi_x: lateral bending; + = rotation about the anterior axis: right lateral bending for a
//            segment that points up (the cranial vertebra of a spine joint);
//     phi_y: flexion/extension; + = rotation about the left axis: FLEXION (forward bending) for a
//            segment that points up; for a hanging segment (thigh, shank, forearm) + moves its
//            distal end backwards (hip extension, knee flexion);
//     phi_z: axial rotation; + = rotation about the up axis (the anterior axis turns left).
// Why the rotation vector and not Cardan angles: it has no gimbal lock within |theta| < pi, treats
// the three axes alike (no sequence to choose), a rotation about one joint axis gives exactly that
// angle on that axis and zero on the others, and phi is the same in J and in body coordinates
// (R phi = phi). Spine joints (|theta| < 30 deg per level) see practically no difference between
// the choices; limb joints near the end of their range do, and the rotation vector keeps the
// decomposition symmetric in flexion and ab/adduction.
//
// MAPPING MOMENTS. Each axis i has a law R_i(phi_i, phidot_i) (the moment the tissue opposes, in
// "angle space"). The angle rates follow from the body angular velocity v = omega (body coords) by
//     phidot = Jr(phi)^-1 omega,
//     Jr^-1 = I + 1/2 [phi]x + (1/theta^2 - cot(theta/2) / (2 theta)) [phi]x^2
// (the inverse right Jacobian of SO(3), e.g. Sola, Deray & Atchuthan 2018, "A micro Lie theory for
// state estimation in robotics", arXiv:1812.01537; R^T dR/dt = [Jr(phi) phidot]x). The generalized
// joint force in the joint's v coordinates is then
//     tau = - Jr^-T [R_x, R_y, R_z]^T
// which makes tau . omega = - R . phidot: the power the laws absorb, so a conservative (elastic)
// law stays conservative in 3-D (tau = -grad of sum_i U_i(phi_i)) and damping always does negative
// work (tau . omega = - phidot^T C phidot <= 0).
//
// TRANSLATIONS (6-DoF Free joints only): p (m, the body origin in J) with components
//     p_x: anterior(+)/posterior shear, p_y: left(+)/right lateral shear,
//     p_z: axial; + = tension (elongation), - = compression;
// with laws R(p_i, pdot_i) acting directly: tau_lin = -R (N, in J coordinates, the joint's own
// first three v coordinates).
//
// OFFSETS. Each axis may have a neutral offset o_i (rad or m): the law sees x_i = phi_i - o_i
// (rotation) or p_i - o_i (translation), e.g. the equilibrium angle of a passive muscle group.
//
// REFERENCE (laws of anatomical angles on a joint whose neutral is not the anatomical posture).
// Limb data are functions of the ANATOMICAL rotation of the child segment in the parent's
// anatomical frame P (x anterior, y left, z up of the parent in the standing anatomical posture;
// zero = standing), while the joint's own zero (q = neutral) may be another posture (the seated
// one of the human model). Two constant unit quaternions carry the difference:
//     C = `frame`:     the orientation of J in P (rotates J coordinates into P coordinates);
//     S = `reference`: the anatomical rotation of the child in P at q = neutral.
// With R(q) the rotation of the body in J, the laws see
//     R_anat = C R(q) C^-1 S,    phi = log(R_anat)   (components in P; rotation-vector rules above)
// Derivation. Frames: P (parent anatomical, fixed in the parent), J (joint, fixed in the parent),
// B (body, = J at q = neutral), A (child anatomical, fixed in the body; A = P in the standing
// posture). Then R_P_A = R_P_J R_J_B R_B_A = C R(q) D with a constant D = R_B_A; at q = neutral
// R_P_A = S, so D = C^-1 S, and R_P_A = (C R(q) C^-1) S: the joint's rotation re-expressed in P,
// applied on top of the reference. Consequences: q = neutral gives phi = log(S) (the anatomical
// angles of the neutral posture); a rotation by a about a P axis u from neutral, q = C^-1 exp(a u)
// C, gives R_anat = exp(a u) S, i.e. phi = log(S) + a u EXACTLY when S is a rotation about u as
// well (e.g. a flexion of a segment lying in its parent's sagittal plane), and to first order in
// a otherwise. One quaternion alone would not do: S alone (phi = log(R(q) S)) reads the joint's
// rotation in J axes instead of P axes, wrong whenever J is not aligned with P (the human model's
// limb frames J are world-aligned while the parents' anatomical frames are tilted: the pelvis,
// a flexed thigh, ...).
// Rates and forces: dR_anat/dt = R_anat [D^-1 omega]x (omega: body angular velocity in B), so
// phidot = Jr^-1(phi) D^T omega and the generalized force is tau = -D Jr^-T R (power
// tau . omega = -R . phidot, as above). SixDof translations are read in P as well: the laws see
// C p (then minus the offsets) and tau_lin = -C^T R.
// Defaults C = S = identity: phi = log(R(q)), p in J, the laws referenced to the joint's own
// neutral (the spine data, which are referenced to each level's neutral posture; Revolute joints
// must keep the identity).
//
// SCALING (scaled()). The laws of a geometrically similar joint of length scale lambda_L, by
// dimensional analysis at equal density and equal elastic modulus (lambda_rho = lambda_E = 1), as
// used to scale impact response data and to specify the dummy family from one reference size:
// Mertz H.J. (1984), "A procedure for normalizing impact response data", SAE 840884; Mertz H.J.,
// Irwin A.L., Melvin J.W., Stalnaker R.L., Beebe M.S. (1989), "Size, weight and biomechanical
// impact response requirements for adult size small female and large male dummies", SAE 890756;
// Irwin A.L., Mertz H.J. (1997), "Biomechanical bases for the CRABI and Hybrid III child dummies",
// SAE 973317 (cited from general knowledge; the papers were not re-read in this project):
//     length lambda_L, time lambda_t = lambda_L sqrt(lambda_rho / lambda_E) = lambda_L,
//     angle 1, moment lambda_E lambda_L^3 = lambda_L^3, rotational stiffness lambda_L^3,
//     rotational damping (N m s/rad) lambda_L^3 lambda_t = lambda_L^4,
//     translation lambda_L, force lambda_E lambda_L^2 = lambda_L^2, translational stiffness
//     lambda_L, translational damping (N s/m) lambda_L^2 lambda_t / lambda_L = lambda_L^2,
//     hysteresis energy fraction 1 (dimensionless).
// Stops follow the same rules (onset and width: angle or translation; stiffness); offsets too.
// These keep every damping ratio c / (2 sqrt(k I)) unchanged (I ~ lambda_L^5, m ~ lambda_L^3).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hbm/forces/characteristic.hpp"
#include "hbm/multibody/model.hpp"

namespace hbm::forces {

/// The rotation vector (log map, rad) of a quaternion (w, x, y, z) of any positive norm;
/// |phi| in [0, pi].
Vec3 rotation_vector(const Quat& q);
/// The inverse right Jacobian Jr^-1(phi) (see the header comment): phidot = Jr^-1 omega_body.
Mat3 inverse_right_jacobian(const Vec3& phi);

/// Which kind of joint a JointResistance is for (must match the Model's JointType).
enum class ResistanceKind : std::uint8_t {
  Revolute,   // 1 law on the joint angle (rad)
  Spherical,  // 3 rotational laws on phi_x, phi_y, phi_z
  SixDof,     // 3 translational laws on p_x, p_y, p_z, then 3 rotational (Model JointType::Free)
};

/// One coordinate's law with its neutral offset.
struct AxisLaw {
  Characteristic law;   // the 1-D law (rad or m -> N m or N)
  double offset = 0.0;  // rad or m, neutral value of the coordinate: the law sees x - offset
  std::string source;   // where the numbers come from (kept for the data file; not used here)
};

/// The history of one joint: one HysteresisState per law, in the order of JointResistance::axes.
using JointHistory = std::vector<HysteresisState>;

/// The resistance of one joint: maps (q, v) of the joint to tau (its v coordinates).
struct JointResistance {
  std::string joint;  // the Model's joint name this applies to
  ResistanceKind kind = ResistanceKind::Spherical;
  std::string source;  // where the numbers come from (kept for the data file; not used here)
  // Reference of the rotational laws (see "REFERENCE" in the header comment); identity = the laws
  // are referenced to the joint's own neutral. Unit quaternions (w, x, y, z).
  Quat frame = Quat::Identity();      // C: orientation of J in the parent's anatomical frame P
                                      // (rotates J coordinates into P coordinates)
  Quat reference = Quat::Identity();  // S: anatomical rotation of the child in P at q = neutral
  // Revolute: 1 entry (the joint angle). Spherical: 3 entries (phi_x, phi_y, phi_z).
  // SixDof: 6 entries (p_x, p_y, p_z, phi_x, phi_y, phi_z) -- the order of the Free joint's v.
  std::vector<AxisLaw> axes;

  /// Number of laws (1, 3 or 6) = the joint's nv.
  int size() const;
  /// Throws std::invalid_argument naming the joint if axes.size() does not match kind, an offset
  /// is not finite, frame or reference is not a unit quaternion (|norm - 1| > 1e-9), or a
  /// Revolute joint has a frame or reference other than the identity.
  void validate() const;
  /// The coordinates the laws see before the offsets: phi (rad) of R_anat, and for SixDof first
  /// C p (m); see the header comment. From the joint's own q (nq values: 1, 4 or 7).
  Eigen::VectorXd law_coordinates(const Eigen::Ref<const Eigen::VectorXd>& q_joint) const;
  /// The deflections the laws see (rad / m, offsets subtracted): law_coordinates() - offsets.
  Eigen::VectorXd deflections(const Eigen::Ref<const Eigen::VectorXd>& q_joint) const;
  /// tau (size() values) = the generalized joint force for the joint's q (nq) and v (nv) given the
  /// history h (size() states). Pure function.
  void generalized_force(const Eigen::Ref<const Eigen::VectorXd>& q_joint,
                         const Eigen::Ref<const Eigen::VectorXd>& v_joint, const JointHistory& h,
                         Eigen::Ref<Eigen::VectorXd> tau) const;

  /// The frame and reference as the laws use them (normalised; D = C^-1 S), computed once.
  struct Frames {
    Quat C = Quat::Identity(), D = Quat::Identity();
    Mat3 C_m = Mat3::Identity(), D_m = Mat3::Identity();  // the same as rotation matrices
    bool identity = true;                                 // frame and reference the identity
  };
  Frames frames() const;
  /// generalized_force with frames() given (what ResistanceSet keeps per joint): the same result.
  void generalized_force(const Eigen::Ref<const Eigen::VectorXd>& q_joint,
                         const Eigen::Ref<const Eigen::VectorXd>& v_joint, const JointHistory& h,
                         const Frames& f, Eigen::Ref<Eigen::VectorXd> tau) const;
  /// Record the accepted configuration in h (once per accepted step; see characteristic.hpp).
  void update_history(const Eigen::Ref<const Eigen::VectorXd>& q_joint, JointHistory& h) const;
};

/// The resistance of a geometrically similar joint of length scale lambda (> 0, finite; see
/// "SCALING" in the header comment): rotational laws keep their angles and have their moments
/// times lambda^3 and damping times lambda^4; translational laws have their deflections times
/// lambda, forces times lambda^2 and damping times lambda^2; frame and reference unchanged.
/// lambda = 1 returns the laws unchanged (bit for bit). Throws std::invalid_argument naming the
/// joint for a bad lambda.
JointResistance scaled(const JointResistance& r, double lambda);

/// The law of axis `axis` of r (AxisLaw order) with its loads times `stiffness` (loading curve
/// values and stop stiffness; deflections, stop onsets and widths unchanged) and its damping
/// times `damping`; with `energy_fraction` >= 0 both sides' hysteresis energy fraction eta is set
/// to it (negative: unchanged). Throws std::invalid_argument naming the joint if a factor is not
/// positive and finite, energy_fraction is not below 1 (or not finite), or the axis is out of
/// range.
void scale_axis_law(JointResistance& r, int axis, double stiffness, double damping,
                    double energy_fraction = -1.0);

/// The history of every joint of a ResistanceSet (Data style: apart from the constant set).
struct ResistanceState {
  std::vector<JointHistory> joints;  // one per ResistanceSet entry, same order
  bool operator==(const ResistanceState&) const = default;
};

/// The joint resistances of a whole model, each bound to its joint's q and v indices.
class ResistanceSet {
 public:
  /// Binds each resistance to the Model joint of that name. Throws std::invalid_argument naming the
  /// joint if: no joint has that name, two resistances name the same joint, the kind does not
  /// match the joint type (Revolute - revolute, Spherical - spherical, SixDof - free), or a
  /// resistance is malformed.
  ResistanceSet(const Model& model, std::vector<JointResistance> resistances);

  /// A state with empty history (the model at rest in its neutral posture).
  ResistanceState initial_state() const;
  /// ADDS the generalized joint forces of all joints to tau (size model.nv), so that it composes
  /// with the other loads of a MultibodySystem::Loads callback. q (nq), v (nv). Pure function.
  void add_generalized_forces(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                              const ResistanceState& state, Eigen::VectorXd& tau) const;
  /// Record the accepted state (q) in the history; call after each accepted step / advance_to.
  void update_history(const Eigen::VectorXd& q, ResistanceState& state) const;

  int size() const { return static_cast<int>(entries_.size()); }
  const JointResistance& resistance(int i) const { return entries_[i].res; }
  int body(int i) const { return entries_[i].body; }  // body index of the joint

 private:
  struct Entry {
    JointResistance res;
    JointResistance::Frames frames;  // res.frames()
    int body = -1;                   // body index whose joint this is
    int q_index = 0;                 // first q index of the joint
    int v_index = 0;                 // first v index of the joint
  };
  std::vector<Entry> entries_;
  int nq_ = 0, nv_ = 0;  // sizes of the model's q and v
};

}  // namespace hbm::forces
