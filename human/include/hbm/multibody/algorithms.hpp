// Rigid-multibody algorithms as free functions of (Model, Data, state, ...), after Featherstone's
// Rigid Body Dynamics Algorithms (RBDA, 2008). They read the Model, write the Data.
//
// The base acceleration a0 (m/s^2, base coordinates) is the linear acceleration of the base frame
// relative to an inertial frame, minus gravity: a0 = a_sled - g. For a base at rest under gravity
// g = (0, 0, -9.81) it is (0, 0, +9.81). Gravity and the sled pulse thus enter as one uniform
// fictitious acceleration (RBDA section 5.3), and the body is simulated in the base's frame.
//
// Every function checks its vector sizes and quaternions at entry and throws std::invalid_argument
// with a message that names the argument, the expected and the actual size, or the joint.
#pragma once

#include "hbm/multibody/data.hpp"
#include "hbm/multibody/model.hpp"

namespace hbm {

using VectorXd = Eigen::VectorXd;
using MatrixXd = Eigen::MatrixXd;

/// Base acceleration from gravity g and the sled's acceleration, both in base coordinates.
inline Vec3 base_acceleration(const Vec3& gravity, const Vec3& sled_acc = Vec3::Zero()) {
  return sled_acc - gravity;
}

/// Poses of all bodies (X_up, X_base, R_base, p_base, E_joint).
void forward_kinematics(const Model& model, Data& data, const VectorXd& q);
/// Poses and spatial velocities (v, vJ, c).
void forward_kinematics(const Model& model, Data& data, const VectorXd& q, const VectorXd& v);
/// Poses, velocities and spatial accelerations a (including the base acceleration a0).
void forward_kinematics(const Model& model, Data& data, const VectorXd& q, const VectorXd& v,
                        const VectorXd& qdd, const Vec3& a0 = Vec3::Zero());

/// Articulated-body algorithm (RBDA table 7.1): data.qdd = forward dynamics for joint forces tau,
/// base acceleration a0 and the external forces in data.f_ext. Also fills data.f, the wrench each
/// joint transmits (f_i = IA_i a_i + pA_i).
const VectorXd& aba(const Model& model, Data& data, const VectorXd& q, const VectorXd& v,
                    const VectorXd& tau, const Vec3& a0);
/// The same with the poses and velocities already in `data`, from forward_kinematics(model,
/// data, q, v) with these q and v and nothing changed since but data.f_ext (the caller's
/// promise: not checked): the kinematics are not computed again. The same result, bit for bit.
const VectorXd& aba_after_kinematics(const Model& model, Data& data, const VectorXd& tau,
                                     const Vec3& a0);

/// Recursive Newton-Euler (RBDA table 5.1): data.tau = inverse dynamics for qdd, a0 and data.f_ext;
/// data.f = the wrench each joint transmits to its body.
const VectorXd& rnea(const Model& model, Data& data, const VectorXd& q, const VectorXd& v,
                     const VectorXd& qdd, const Vec3& a0);

/// The bias forces h(q, v) = C(q, v) v + g(q) - J^T f_ext: rnea with qdd = 0.
VectorXd nonlinear_effects(const Model& model, Data& data, const VectorXd& q, const VectorXd& v,
                           const Vec3& a0);

/// Composite-rigid-body algorithm (RBDA table 6.2): data.M = M(q), symmetric positive definite.
const MatrixXd& crba(const Model& model, Data& data, const VectorXd& q);

/// Jacobian (3 x nv) of the base-frame linear velocity of a point fixed on a body (point in body
/// coordinates, m). Needs forward_kinematics(q) first.
MatrixXd point_jacobian(const Model& model, const Data& data, int body, const Vec3& point);

/// Position (m, base coordinates) of a point on a body. Needs forward_kinematics(q). Inline: the
/// contact's inner loops call it for every skin node they look at.
inline Vec3 point_position(const Data& data, int body, const Vec3& point) {
  const auto k = static_cast<size_t>(body);
  return data.p_base[k] + data.R_base[k] * point;
}
/// Velocity (m/s, base coordinates) of a point on a body. Needs forward_kinematics(q, v).
Vec3 point_velocity(const Data& data, int body, const Vec3& point);
/// Acceleration (m/s^2, base coordinates) of a point on a body, relative to the base frame (a0
/// removed). Needs forward_kinematics(q, v, qdd, a0) or a dynamics call that fills data.a.
Vec3 point_acceleration(const Data& data, int body, const Vec3& point, const Vec3& a0);

/// Position, velocity and acceleration (base coordinates, relative to the base) of a named
/// landmark, by its index in model.landmarks (Model::landmark_index). Same prerequisites as the
/// point_* functions.
Vec3 landmark_position(const Model& model, const Data& data, int landmark);
Vec3 landmark_velocity(const Model& model, const Data& data, int landmark);
Vec3 landmark_acceleration(const Model& model, const Data& data, int landmark, const Vec3& a0);

/// Adds a force (N, base coordinates) applied at a point on a body (m, body coordinates) to
/// data.f_ext. Needs forward_kinematics(q).
void add_point_force(Data& data, int body, const Vec3& point, const Vec3& force_base);
/// Sets all external forces to zero.
void clear_external_forces(Data& data);

/// dq/dt for velocities v (quaternion rates 0.5 q (x) (0, w)); qdot has size nq.
void configuration_rate(const Model& model, const VectorXd& q, const VectorXd& v, VectorXd& qdot);
/// q (+) v dt on the configuration manifold (exact exponential map for quaternions).
VectorXd integrate_configuration(const Model& model, const VectorXd& q, const VectorXd& v,
                                 double dt);
/// Normalises every quaternion in q in place (projection onto the unit sphere).
void normalize_configuration(const Model& model, VectorXd& q);
/// Largest | |quat| - 1 | over the joints of q.
double max_quaternion_norm_error(const Model& model, const VectorXd& q);

/// Kinetic energy (J). Needs forward_kinematics(q, v).
double kinetic_energy(const Model& model, const Data& data);
/// Potential energy (J) of the bodies in the field of the base acceleration a0 (for gravity,
/// a0 = -g): V = sum m_i a0 . c_i. Needs forward_kinematics(q).
double potential_energy(const Model& model, const Data& data, const Vec3& a0);
/// Total spatial momentum about the base origin in base coordinates [angular; linear]
/// (kg m^2/s, kg m/s). Needs forward_kinematics(q, v).
Force spatial_momentum(const Model& model, const Data& data);
/// Centre of mass of the whole tree (m, base coordinates). Needs forward_kinematics(q).
Vec3 center_of_mass(const Model& model, const Data& data);

/// Checks sizes of q (nq) and finite values and unit quaternions (to `tol`); throws
/// std::invalid_argument naming the argument and the joint.
void check_configuration(const Model& model, const VectorXd& q, double tol = 1e-6);
/// Checks a vector's size and finite entries; `what` names it in the message.
void check_vector(const VectorXd& x, Eigen::Index expected, const char* what);

}  // namespace hbm
