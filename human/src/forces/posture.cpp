#include "hbm/forces/posture.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <stdexcept>

#include "hbm/forces/joint_resistance.hpp"
#include "hbm/multibody/algorithms.hpp"
#include "hbm/multibody/data.hpp"

namespace hbm::forces {

double hill_factor(double w, const HillCurve& c) {
  if (w >= 0.0) return w >= 1.0 ? 0.0 : (1.0 - w) / (1.0 + w / c.k);
  const double b = (c.eccentric_max - 1.0) * c.k / (1.0 + c.k);
  return c.eccentric_max - (c.eccentric_max - 1.0) / (1.0 - w / b);
}

PostureActuators::PostureActuators(const Model& model, const std::vector<std::string>& joints,
                                   HillCurve curve, double lock_stiffness, double lock_damping)
    : joints_(joints), curve_(curve), k_lock_(lock_stiffness), d_lock_(lock_damping) {
  if (!(curve.omega_max > 0.0) || !(curve.k > 0.0) || !(curve.eccentric_max > 1.0) ||
      !std::isfinite(curve.omega_max + curve.k + curve.eccentric_max))
    throw std::invalid_argument(
        "posture actuators: Hill curve out of range (omega_max > 0, k > 0, "
        "eccentric_max > 1)");
  if (!(lock_stiffness >= 0.0) || !(lock_damping >= 0.0))
    throw std::invalid_argument("posture actuators: lock stiffness and damping must be >= 0");
  root_free_ = model.nbodies > 0 && model.joint_type[0] == JointType::Free;
  for (const auto& j : joints) {
    int b = -1;
    for (int i = 0; i < model.nbodies; ++i)
      if (model.joint_name[static_cast<size_t>(i)] == j) b = i;
    if (b < 0) throw std::invalid_argument("posture actuators: no joint '" + j + "'");
    const auto k = static_cast<size_t>(b);
    int qr = 0, vr = 0;
    if (model.joint_type[k] == JointType::Free) {
      qr = model.q_index[k] + 3;
      vr = model.v_index[k] + 3;
    } else if (model.joint_type[k] == JointType::Spherical) {
      qr = model.q_index[k];
      vr = model.v_index[k];
    } else {
      throw std::invalid_argument("posture actuators: joint '" + j + "' is not spherical or 6-DoF");
    }
    body_.push_back(b);
    qr_.push_back(qr);
    vr_.push_back(vr);
    // The child body's own rotational inertia: its largest principal moment about its centre of
    // mass, about which it turns when its translations are free.
    const Mat3 Ic = model.inertia[k].inertia_about_com();
    inertia_.push_back(
        std::max(Eigen::SelfAdjointEigenSolver<Mat3>(Ic).eigenvalues().maxCoeff(), 0.0));
  }
  set_lock_stiffness(std::vector<double>(body_.size(), lock_stiffness));
}

void PostureActuators::set_lock_stiffness(const std::vector<double>& k) {
  if (k.size() != body_.size())
    throw std::invalid_argument("posture actuators: " + std::to_string(k.size()) +
                                " lock stiffnesses for " + std::to_string(body_.size()) +
                                " joints");
  k_joint_.clear();
  d_joint_.clear();
  for (size_t i = 0; i < k.size(); ++i) {
    if (!(k[i] >= k_lock_) || !std::isfinite(k[i]))
      throw std::invalid_argument("posture actuators: lock stiffness of '" + joints_[i] +
                                  "' = " + std::to_string(k[i]) +
                                  " N m/rad, must be finite and >= " + std::to_string(k_lock_));
    k_joint_.push_back(k[i]);
    // The lock's damping: the configured value, at most critical for the child body's own
    // inertia: a light vertebra between two locks (C1: about 2e-5 kg m^2) would otherwise be
    // overdamped many times over, a stiff mode that makes the explicit integrator take
    // microsecond steps.
    d_joint_.push_back(std::min(d_lock_, 2.0 * std::sqrt(k[i] * inertia_[i])));
  }
}

void PostureActuators::set_settle_damping(double c_lin, double c_ang) {
  if (!(c_lin >= 0.0) || !(c_ang >= 0.0))
    throw std::invalid_argument("posture actuators: settle damping must be >= 0");
  c_lin_ = c_lin;
  c_ang_ = c_ang;
}

PostureState PostureActuators::locked_state(const Eigen::VectorXd& q) const {
  PostureState s;
  s.phase = PosturePhase::Locked;
  s.torque.assign(body_.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < body_.size(); ++i) s.lock.push_back(q.segment<4>(qr_[i]));
  return s;
}

namespace {

Quat quat(const Eigen::Vector4d& v) {
  return Quat(v[0], v[1], v[2], v[3]).normalized();
}

// Each body's subtree mass (kg) and first moment (kg m, base coordinates: sum of m c) at data's
// configuration (after forward_kinematics); the root's are the whole body's.
void subtree_moments(const Model& model, const Data& d, std::vector<double>& mass,
                     std::vector<Vec3>& moment) {
  const auto nb = static_cast<size_t>(model.nbodies);
  mass.assign(nb, 0.0);
  moment.assign(nb, Vec3::Zero());
  for (int b = model.nbodies - 1; b >= 0; --b) {
    const auto k = static_cast<size_t>(b);
    const Inertia& I = model.inertia[k];
    mass[k] += I.m;
    moment[k] += I.m * (d.p_base[k] + d.R_base[k] * I.com());
    const int p = model.parent[k];
    if (p >= 0) {
      mass[static_cast<size_t>(p)] += mass[k];
      moment[static_cast<size_t>(p)] += moment[k];
    }
  }
}

}  // namespace

std::vector<Eigen::Vector3d> PostureActuators::lock_torques(const Eigen::VectorXd& q,
                                                            const Eigen::VectorXd& v,
                                                            const PostureState& s) const {
  std::vector<Eigen::Vector3d> out(body_.size());
  for (size_t i = 0; i < body_.size(); ++i) {
    // phi: the rotation from the locked orientation to the current one, in the body frame.
    const Quat rel = quat(s.lock[i]).conjugate() * quat(q.segment<4>(qr_[i]));
    const Vec3 phi = rotation_vector(rel);
    out[i] = -k_joint_[i] * phi - d_joint_[i] * v.segment<3>(vr_[i]);
  }
  return out;
}

void PostureActuators::activate(const Model& model, const Eigen::VectorXd& q, double g,
                                PostureState& s, bool follow_gravity) const {
  s.torque = lock_torques(q, Eigen::VectorXd::Zero(model.nv), s);
  s.lock.clear();
  for (size_t i = 0; i < body_.size(); ++i) s.lock.push_back(q.segment<4>(qr_[i]));
  s.stiffness = postural_stiffness(model, q, g);
  s.gravity.clear();
  s.g = 0.0;
  if (follow_gravity) {
    Data d(model);
    forward_kinematics(model, d, q);
    s.gravity = gravity_torques(model, d, g);
    s.g = g;
  }
  s.phase = PosturePhase::Active;
}

std::vector<Eigen::Vector3d> PostureActuators::gravity_torques(const Model& model, const Data& d,
                                                               double g) const {
  std::vector<double> mass;
  std::vector<Vec3> moment;  // kg m, base coordinates
  subtree_moments(model, d, mass, moment);
  const Vec3 up = g * Vec3::UnitZ();
  std::vector<Eigen::Vector3d> out(body_.size(), Eigen::Vector3d::Zero());
  for (size_t i = 0; i < body_.size(); ++i) {
    const auto k = static_cast<size_t>(body_[i]);
    const Vec3& o = d.p_base[k];
    // The side that stands above the joint, as for the postural stiffness: the subtree s or the
    // complement c (first moments about o: M (c - o)).
    const Vec3 ms = moment[k] - mass[k] * o;
    const Vec3 mc = (moment[0] - moment[k]) - (mass[0] - mass[k]) * o;
    const bool upward = ms.z() >= mc.z();
    const Vec3 hold = upward ? Vec3(ms.cross(up)) : Vec3(-mc.cross(up));
    out[i] = d.R_base[k].transpose() * hold;
  }
  return out;
}

std::vector<double> PostureActuators::postural_stiffness(const Model& model,
                                                         const Eigen::VectorXd& q, double g) const {
  // Subtree masses and first moments (base coordinates) at q, and the whole body's.
  Data d(model);
  forward_kinematics(model, d, q);
  std::vector<double> mass;
  std::vector<Vec3> moment;  // kg m
  subtree_moments(model, d, mass, moment);
  // G_u = g max(0, M_s h_s, M_c h_c): the gravitational destabilising stiffness of actuated joint
  // u, from the side of the joint that stands above it: the subtree s (the spine's joints carry
  // what is above them) or its complement c, the rest of the body (a hip carries the pelvis and
  // the trunk, which balance on the thighs; the leg below it hangs or lies on the seat).
  std::vector<double> G(body_.size(), 0.0);
  std::vector<bool> upward(body_.size(), true);  // the load is the subtree (else the complement)
  for (size_t i = 0; i < body_.size(); ++i) {
    const auto k = static_cast<size_t>(body_[i]);
    const double z = d.p_base[k].z();
    const double gs = mass[k] * g * (mass[k] > 0.0 ? moment[k].z() / mass[k] - z : 0.0);
    const double mc = mass[0] - mass[k];
    const double gc = mc > 0.0 ? mc * g * ((moment[0].z() - moment[k].z()) / mc - z) : 0.0;
    G[i] = std::max({0.0, gs, gc});
    upward[i] = gs >= gc;
  }
  const auto descends = [&](int b, int a) {  // b is a descendant of a (or a itself)
    for (int x = b; x >= 0; x = model.parent[static_cast<size_t>(x)])
      if (x == a) return true;
    return false;
  };
  // Whether the load of joint i contains the load of joint k: k's subtree lies in i's subtree
  // (both upward: k above i on its path) or in i's complement (i downward: the two subtrees are
  // disjoint). Two complements (the two hips) overlap without nesting.
  const auto contains = [&](size_t i, size_t k) {
    if (!upward[k]) return false;
    if (upward[i]) return descends(body_[k], body_[i]);
    return !descends(body_[k], body_[i]) && !descends(body_[i], body_[k]);
  };
  // K_i = alpha sum_k G_ik (Gershgorin: K - G is then diagonally dominant, hence positive
  // definite, for alpha > 1), G_ii = G_i and a pair coupling through the load they share: the
  // contained one's, or the smaller of two overlapping complements.
  std::vector<double> K(body_.size(), 0.0);
  for (size_t i = 0; i < body_.size(); ++i) {
    K[i] = kStiffnessRatio * G[i];
    for (size_t k = 0; k < body_.size(); ++k) {
      if (k == i) continue;
      double gik = 0.0;
      if (contains(i, k))
        gik = G[k];
      else if (contains(k, i))
        gik = G[i];
      else if (!upward[i] && !upward[k])
        gik = std::min(G[i], G[k]);
      K[i] += kStiffnessRatio * gik;
    }
  }
  return K;
}

void PostureActuators::add_generalized_forces(const Model& model, const Data& data,
                                              const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                              const PostureState& s, Eigen::VectorXd& tau) const {
  if (s.phase == PosturePhase::Off) return;
  if (s.phase == PosturePhase::Locked) {
    const auto t = lock_torques(q, v, s);
    for (size_t i = 0; i < body_.size(); ++i) tau.segment<3>(vr_[i]) += t[i];
    if (root_free_) {
      tau.head<3>() -= c_lin_ * v.head<3>();
      tau.segment<3>(3) -= c_ang_ * v.segment<3>(3);
    }
    return;
  }
  std::vector<Eigen::Vector3d> now;
  if (!s.gravity.empty()) now = gravity_torques(model, data, s.g);
  for (size_t i = 0; i < body_.size(); ++i) {
    const Eigen::Vector3d t0 =
        now.empty() ? s.torque[i] : Eigen::Vector3d(s.torque[i] + (now[i] - s.gravity[i]));
    if (!s.stiffness.empty() && s.stiffness[i] > 0.0) {
      // -K phi_s tanh(|phi| / phi_s) phi / |phi|: -K phi for small phi, at most K phi_s.
      const Quat rel = quat(s.lock[i]).conjugate() * quat(q.segment<4>(qr_[i]));
      const Vec3 phi = rotation_vector(rel);
      const double a = phi.norm();
      const double g = a < 1e-12 ? 1.0 : kShortRange * std::tanh(a / kShortRange) / a;
      tau.segment<3>(vr_[i]) -= s.stiffness[i] * g * phi;
    }
    const double n = t0.norm();
    if (n == 0.0) continue;
    const double w = (t0 / n).dot(v.segment<3>(vr_[i])) / curve_.omega_max;
    tau.segment<3>(vr_[i]) += hill_factor(w, curve_) * t0;
  }
}

}  // namespace hbm::forces
