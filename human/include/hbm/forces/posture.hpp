// Posture maintenance (Happee et al. 1998, POSTURE MAINTENANCE): "For the postures studied first a
// static simulation with locked joints and with gravity was performed. This simulation provided
// the muscular torques needed at the joints to counteract gravity. These torques were applied
// using Hill type muscle models ... implemented as joint actuators ... This torque is a
// non-linear function of the joint rotation velocity (see Winters and Stark, 1985) ... eccentric
// forces increasing asymptotically to 2.3 times the isometric force (Cole et al. 1996)."
//
// Model/Data style: a PostureActuators is constant (the actuated joints and the Hill curve); the
// torques the actuators hold and the phase (settling with locked joints, or active) are part of
// the simulation's state (PostureState).
//
// THE HILL FACTOR f(w), w the shortening velocity normalised by w_max (w > 0 concentric: the
// joint turns the way the actuator's torque pushes; w < 0 eccentric: it is forced the other way):
//   concentric, Hill's (1938) hyperbola with a/F0 = k:   f = (1 - w) / (1 + w / k),  0 for w >= 1
//   eccentric, rising asymptotically to f_e (2.3):        f = f_e - (f_e - 1) / (1 - w / b)
//   b = (f_e - 1) k / (1 + k), so that the slope is continuous at w = 0 (both -(1 + 1/k)).
// The actuator's generalized torque (the joint's rotational coordinates, body frame) is
//   tau = tau_0 f( (t . omega) / w_max ),  t = tau_0 / |tau_0|
// with tau_0 the held (isometric) torque and omega the joint's angular velocity (body frame).
// Sources of the constants: k = 0.25 (Hill 1938; Winters & Stark 1985 use 0.1-0.4 for the joints'
// muscle groups); f_e = 2.3 (Cole et al. 1996, as the paper adopts); w_max = 10 rad/s by default,
// the order of the maximal joint angular velocities of Winters & Stark (1985): an assumption.
//
// POSTURAL STIFFNESS (this project's addition, not the paper's). A held torque has no stiffness:
// a seated posture under gravity is then an unstable equilibrium (an inverted pendulum: the head
// over the neck, the trunk over the hips), and the body drifts from it within tenths of a second
// (measured: the head 8 cm forward in 0.5 s). Muscles do resist a change of length (short-range
// stiffness, reflexes); here each actuated joint adds
//   tau_p = -K_i phi_s tanh(|phi| / phi_s) phi / |phi|      (= -K_i phi for |phi| << phi_s)
//   K_i = alpha sum_k G_ik
// phi the rotation vector from the held posture (body frame). G is the gravitational
// destabilising stiffness of the chain: G_u = g max(0, M_s h_s, M_c h_c) for actuated joint u,
// from the side of the joint that stands above it: its subtree s (a spine joint carries what is
// above it) or the complement c, the rest of the body (a hip carries the pelvis and the trunk,
// which balance on the thighs, while the leg below it lies on the seat); M the mass of that side,
// h the height of its centre above the joint in the held posture. A pair of joints couples
// through the load they share (G_ik = G of the load contained in the other's; for two
// complements, the smaller). G approximates the Hessian of the gravitational potential of a chain
// of inverted pendulums (the spine: 25 joints in series), so that K - G is diagonally dominant
// (Gershgorin), hence the held posture stable, for any alpha > 1.
//   alpha = 15: stability alone (alpha = 1.5 was tried) left the trunk so soft that a 1 N m
//   change of the harness's pull, as its straps slid over the shoulders, moved the head by
//   centimetres. With alpha = 15 the trunk's driving-point stiffness at T8 with the pelvis held
//   (the series stiffness of the joints from T8 to S1, over the square of T8's height above S1)
//   is a few N/mm (test PostureActuators.TrunkStiffnessIsBelowTheActiveTrunk): below the
//   14.5 N/mm that Gardner-Morse & Stokes (2001, J Biomech 34:457) measured with a 20 %-of-
//   maximum extension preload, as a relaxed sitter's should be.
//   phi_s = 0.002 rad: active muscle shows its short-range stiffness over a small stretch only,
//   beyond which its force yields (Rack & Westbury 1974); 0.002 rad, a 0.1 mm stretch at a 5 cm
//   moment arm, is this project's assumption, chosen so that the stiffness holds the posture
//   against small disturbances (at rest the joints stay within a fraction of a milliradian) but
//   adds little in a crash: at most K_i phi_s, about 20 N m at the lowest lumbar joint and 1 to
//   3 N m in the neck (50M).
//
// HELD TORQUES THAT FOLLOW GRAVITY (issue 22; PostureMaintenanceConfig::follow_gravity). The
// locks' torques hold the settled posture against gravity and the seat; when the posture changes
// the muscles' task changes with it. With follow_gravity the held torque of actuated joint i is
//   tau_0,i(q) = tau_s,i + (G_i(q) - G_i(q_s))
// tau_s the locks' torque at the settled configuration q_s, G_i(q) the torque that holds the
// load of joint i against gravity at q (child body frame): for a joint whose load is its subtree
// (the spine: what stands above it), G = R^T ((c_s - o) x M_s g e_z); for one whose load is the
// complement (a hip: the pelvis and trunk over the thigh), G = -R^T ((c_c - o) x M_c g e_z); o
// the joint's centre, c and M the load's centre of mass and mass, e_z the model's up, R the child
// body's orientation (the side as for the postural stiffness below). The seat's support is in
// tau_s (it held the settled body); its change with the posture is not followed. Gravity only,
// not the sled's acceleration: the muscles hold the posture, they do not brace the crash.
//
// LOCKED JOINTS (the static simulation, before t = 0). While settling, each actuated joint is held
// at its initial rotation by a stiff spring-damper on its rotation vector,
//   tau = -K phi - D omega,  phi = rotation vector of the body relative to its initial rotation
// (joint frame), and every joint's translations stay free (so that the spine's translational
// resistance finds its own equilibrium: the paper's "initial compression" of the neck). When the
// body has come to rest, the locks' torques are the torques the muscles must hold: they become
// the actuators' tau_0. K_i = max(K_lock, the postural stiffness K_i at the initial posture)
// (OccupantModel): a lock no softer than the actuator that replaces it, so that what settles
// against the locks (the belts sliding over the shoulders, the seat's skin) is in equilibrium with
// a body as stiff as the one that continues; D_i = min(D_lock, 2 sqrt(K_i I_i)), at most critical
// for the child body's own inertia I_i.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "hbm/multibody/data.hpp"
#include "hbm/multibody/model.hpp"

namespace hbm::forces {

/// Hill's force-velocity curve of a torque actuator (see the header comment).
struct HillCurve {
  double omega_max = 10.0;     // rad/s, w_max: the velocity scale (> 0)
  double k = 0.25;             // 1, Hill's a/F0 (> 0)
  double eccentric_max = 2.3;  // 1, f_e: the eccentric asymptote (> 1)
};

/// f(w) for the normalised shortening velocity w (see the header comment). In [0, f_e).
double hill_factor(double w, const HillCurve& c);

/// The phase of posture maintenance.
enum class PosturePhase : std::uint8_t {
  Off,     // no actuator torques
  Locked,  // settling: the actuated joints are held by the locks (before t = 0)
  Active,  // the actuators hold tau_0, scaled by the Hill factor
};

/// The actuators' part of the simulation state.
struct PostureState {
  PosturePhase phase = PosturePhase::Off;
  std::vector<Eigen::Vector3d> torque;   // N m, tau_0 per actuated joint (body frame of the joint's
                                         // child), PostureActuators order
  std::vector<Eigen::Vector4d> lock;     // unit quaternions (w, x, y, z): the locked rotations;
                                         // Active: the held posture (the settled rotations)
  std::vector<double> stiffness;         // N m/rad, Active: the postural stiffness per joint
  std::vector<Eigen::Vector3d> gravity;  // N m, Active with follow_gravity: G_i(q_s), the gravity
                                         // torques at the held posture (child body frame); empty:
                                         // the held torques stay tau_s
  double g = 0.0;                        // m/s^2, the gravity the held torques follow
  bool operator==(const PostureState&) const = default;
};

/// The actuated joints of a model (spherical or 6-DoF; their rotational coordinates).
class PostureActuators {
 public:
  PostureActuators() = default;
  /// Binds the joints by name. Throws std::invalid_argument naming a joint that does not exist or
  /// has no rotation (fixed, prismatic, revolute), or a curve out of range.
  PostureActuators(const Model& model, const std::vector<std::string>& joints, HillCurve curve,
                   double lock_stiffness, double lock_damping);
  /// While Locked, the root body's free joint (the pelvis) is also damped, c_lin on its
  /// translation rate (N s/m) and c_ang on its angular velocity (N m s/rad): the settling is a
  /// dynamic relaxation, so it comes to rest sooner.
  void set_settle_damping(double c_lin, double c_ang);
  /// Per-joint lock stiffnesses (N m/rad, PostureActuators order), each at least the constructor's
  /// lock_stiffness (which all joints have by default). A lock's damping is the constructor's
  /// lock_damping, at most critical for the joint's child body (its own largest principal moment
  /// of inertia about its centre of mass). Throws std::invalid_argument for a wrong size or value.
  void set_lock_stiffness(const std::vector<double>& k);

  int size() const { return static_cast<int>(body_.size()); }
  const std::vector<std::string>& joints() const { return joints_; }
  const HillCurve& curve() const { return curve_; }

  /// The state at t = 0 before settling: phase Locked at the configuration q (nq), zero torques.
  PostureState locked_state(const Eigen::VectorXd& q) const;
  /// Adds the actuators' (Active) or the locks' (Locked) generalized forces to tau (nv). With
  /// s.gravity set (follow_gravity) `data` must hold forward_kinematics at q.
  void add_generalized_forces(const Model& model, const Data& data, const Eigen::VectorXd& q,
                              const Eigen::VectorXd& v, const PostureState& s,
                              Eigen::VectorXd& tau) const;
  /// The locks' torques at (q, v) (Locked phase): the actuators' tau_0 once at rest.
  std::vector<Eigen::Vector3d> lock_torques(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                            const PostureState& s) const;
  /// Switches a Locked state to Active at the configuration q (at rest): tau_0 = the locks'
  /// torques, the held posture = q's rotations, the postural stiffness from the model's masses at
  /// q under gravity g (m/s^2) along the model's -z (see the header comment).
  /// With follow_gravity the held torques follow the gravity torques (see the header comment).
  void activate(const Model& model, const Eigen::VectorXd& q, double g, PostureState& s,
                bool follow_gravity = false) const;
  /// G_i (N m, child body frame) per actuated joint at data's configuration (after
  /// forward_kinematics) under gravity g along the model's -z: see the header comment.
  std::vector<Eigen::Vector3d> gravity_torques(const Model& model, const Data& data,
                                               double g) const;
  /// The postural stiffness K_i (N m/rad) per actuated joint at the configuration q under gravity
  /// g (m/s^2, along the model's -z); see the header comment.
  std::vector<double> postural_stiffness(const Model& model, const Eigen::VectorXd& q,
                                         double g) const;
  static constexpr double kStiffnessRatio = 15.0;  // alpha (1), see the header comment
  static constexpr double kShortRange = 0.002;     // rad, phi_s, see the header comment

 private:
  std::vector<std::string> joints_;
  std::vector<int> body_, qr_, vr_;  // per joint: body, first rotational q (quaternion w), v
  HillCurve curve_;
  double k_lock_ = 0.0, d_lock_ = 0.0;  // N m/rad, N m s/rad
  std::vector<double> inertia_;         // kg m^2, per joint: the child's largest principal moment
  std::vector<double> k_joint_;         // N m/rad, per joint: the lock's stiffness
  std::vector<double> d_joint_;         // N m s/rad, per joint: the lock's damping
  double c_lin_ = 0.0, c_ang_ = 0.0;    // N s/m, N m s/rad: the root's damping while Locked
  bool root_free_ = false;              // the root body (index 0) is on a free joint
};

}  // namespace hbm::forces
