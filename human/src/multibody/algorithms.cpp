// Kinematics, ABA, RNEA and CRBA after Featherstone, Rigid Body Dynamics Algorithms (2008).
// Symbols follow the book: X_up = i_X_lambda(i), v, a, c, IA, pA, U, D, u, f.
#include "hbm/multibody/algorithms.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "joint.hpp"

namespace hbm {

using detail::joint_bias;
using detail::joint_transform;
using detail::S_column;
using detail::S_times;
using detail::St_times;
using detail::St_times_into;

void check_vector(const VectorXd& x, Eigen::Index expected, const char* what) {
  if (x.size() != expected) {
    std::ostringstream os;
    os << what << " has size " << x.size() << ", expected " << expected;
    throw std::invalid_argument(os.str());
  }
  if (!x.allFinite()) {
    Eigen::Index i = 0;
    while (i < x.size() && std::isfinite(x[i])) ++i;
    std::ostringstream os;
    os << what << "[" << i << "] is not finite (" << x[i] << ")";
    throw std::invalid_argument(os.str());
  }
}

void check_configuration(const Model& model, const VectorXd& q, double tol) {
  check_vector(q, model.nq, "q (configuration)");
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const int iq = detail::quaternion_index(model, k);
    if (iq < 0) continue;
    const double n = q.segment<4>(iq).norm();
    if (std::abs(n - 1.0) > tol) {
      std::ostringstream os;
      os << "q (configuration): quaternion of joint '" << model.joint_name[k] << "' (q[" << iq
         << ".." << iq + 3 << "]) has norm " << n << ", expected 1";
      throw std::invalid_argument(os.str());
    }
  }
}

namespace {

void kinematics_pose(const Model& model, Data& d, const VectorXd& q) {
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const Transform XJ = joint_transform(model, k, q);
    d.E_joint[k] = XJ.E;
    d.X_up[k] = XJ * model.joint_placement[k];
    const int p = model.parent[k];
    d.X_base[k] = p < 0 ? d.X_up[k] : d.X_up[k] * d.X_base[static_cast<size_t>(p)];
    d.R_base[k] = d.X_base[k].E.transpose();
    d.p_base[k] = d.X_base[k].r;
  }
}

// Velocities (and, with qdd, accelerations) from poses already computed.
void kinematics_motion(const Model& model, Data& d, const VectorXd& v, const VectorXd* qdd,
                       const Vec3& a0) {
  const Motion a_base{Vec3::Zero(), a0};
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const int p = model.parent[k];
    const Mat3& E = d.E_joint[k];
    d.vJ[k] = S_times(model, k, E, v);
    d.v[k] = p < 0 ? d.vJ[k] : d.X_up[k].apply(d.v[static_cast<size_t>(p)]) + d.vJ[k];
    d.c[k] = joint_bias(model, k, E, v) + cross(d.v[k], d.vJ[k]);
    if (qdd) {
      const Motion ap = p < 0 ? a_base : d.a[static_cast<size_t>(p)];
      d.a[k] = d.X_up[k].apply(ap) + S_times(model, k, E, *qdd) + d.c[k];
    }
  }
}

}  // namespace

void forward_kinematics(const Model& model, Data& data, const VectorXd& q) {
  check_configuration(model, q);
  kinematics_pose(model, data, q);
}

void forward_kinematics(const Model& model, Data& data, const VectorXd& q, const VectorXd& v) {
  check_configuration(model, q);
  check_vector(v, model.nv, "v (velocity)");
  kinematics_pose(model, data, q);
  kinematics_motion(model, data, v, nullptr, Vec3::Zero());
}

void forward_kinematics(const Model& model, Data& data, const VectorXd& q, const VectorXd& v,
                        const VectorXd& qdd, const Vec3& a0) {
  check_configuration(model, q);
  check_vector(v, model.nv, "v (velocity)");
  check_vector(qdd, model.nv, "qdd (acceleration)");
  kinematics_pose(model, data, q);
  kinematics_motion(model, data, v, &qdd, a0);
}

const VectorXd& aba(const Model& model, Data& d, const VectorXd& q, const VectorXd& v,
                    const VectorXd& tau, const Vec3& a0) {
  check_configuration(model, q);
  check_vector(v, model.nv, "v (velocity)");
  // Pass 1 (RBDA table 7.1), its kinematics: velocities, velocity-product accelerations.
  kinematics_pose(model, d, q);
  kinematics_motion(model, d, v, nullptr, Vec3::Zero());
  return aba_after_kinematics(model, d, tau, a0);
}

const VectorXd& aba_after_kinematics(const Model& model, Data& d, const VectorXd& tau,
                                     const Vec3& a0) {
  check_vector(tau, model.nv, "tau (joint force)");
  if (!a0.allFinite()) throw std::invalid_argument("a0 (base acceleration) is not finite");
  const int n = model.nbodies;

  // Pass 1's bias forces.
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const Inertia& I = model.inertia[k];
    d.IA[k] = I.matrix();
    d.pA[k] = cross(d.v[k], I * d.v[k]) - d.f_ext[k];
  }

  // Pass 2: articulated inertias and bias forces, leaves to root.
  for (int i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const int iv = model.v_index[k];
    const Mat3& E = d.E_joint[k];
    Mat6& IA = d.IA[k];
    Mat6 Ia;
    Force pa;
    switch (model.joint_type[k]) {
      case JointType::Fixed:
        Ia = IA;
        pa = d.pA[k] + mul(IA, d.c[k]);
        break;
      case JointType::Revolute:
      case JointType::Prismatic: {
        const Vec6 s = S_column(model, k, E, 0).vec();
        const Vec6 U = IA * s;
        const double D = s.dot(U);
        const double u = tau[iv] - s.dot(d.pA[k].vec());
        d.U[k].col(0) = U;
        d.Dinv[k](0, 0) = 1.0 / D;
        d.u[k][0] = u;
        Ia = IA - U * U.transpose() / D;
        pa = d.pA[k] + mul(Ia, d.c[k]) + Force::from(U * (u / D));
        break;
      }
      case JointType::Spherical: {
        // S = [1; 0]: U = IA(:, 0:3), D = IA(0:3, 0:3).
        const Eigen::Matrix<double, 6, 3> U = IA.leftCols<3>();
        const Mat3 Dinv = IA.topLeftCorner<3, 3>().inverse();
        const Vec3 u = tau.segment<3>(iv) - d.pA[k].ang;
        d.U[k].leftCols<3>() = U;
        d.Dinv[k].topLeftCorner<3, 3>() = Dinv;
        d.u[k].head<3>() = u;
        const Eigen::Matrix<double, 6, 3> UDinv = U * Dinv;
        Ia = IA - UDinv * U.transpose();
        pa = d.pA[k] + mul(Ia, d.c[k]) + Force::from(UDinv * u);
        break;
      }
      case JointType::Free: {
        // S is 6x6 and invertible: U D^-1 U^T = IA, so Ia = 0, and pa = pA + U D^-1 u = S^-T tau:
        // the parent feels only the joint's own force.
        Ia.setZero();
        pa = Force{tau.segment<3>(iv + 3), E * tau.segment<3>(iv)};
        break;
      }
    }
    const int p = model.parent[k];
    if (p >= 0 && model.joint_type[k] != JointType::Free) {
      d.IA[static_cast<size_t>(p)] += transform_inertia_to_parent(Ia, d.X_up[k]);
    }
    if (p >= 0) d.pA[static_cast<size_t>(p)] += d.X_up[k].apply_inverse(pa);
  }

  // Pass 3: accelerations, root to leaves.
  const Motion a_base{Vec3::Zero(), a0};
  VectorXd& qdd = d.qdd;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const int p = model.parent[k];
    const int iv = model.v_index[k];
    const Mat3& E = d.E_joint[k];
    const Motion ap = d.X_up[k].apply(p < 0 ? a_base : d.a[static_cast<size_t>(p)]) + d.c[k];
    switch (model.joint_type[k]) {
      case JointType::Fixed:
        d.a[k] = ap;
        break;
      case JointType::Revolute:
      case JointType::Prismatic: {
        const double qa = d.Dinv[k](0, 0) * (d.u[k][0] - d.U[k].col(0).dot(ap.vec()));
        qdd[iv] = qa;
        d.a[k] = ap + S_column(model, k, E, 0) * qa;
        break;
      }
      case JointType::Spherical: {
        const Vec3 qa = d.Dinv[k].topLeftCorner<3, 3>() *
                        (d.u[k].head<3>() - d.U[k].leftCols<3>().transpose() * ap.vec());
        qdd.segment<3>(iv) = qa;
        d.a[k] = ap + Motion{qa, Vec3::Zero()};
        break;
      }
      case JointType::Free: {
        // a = IA^-1 (S^-T tau - pA); qdd = S^-1 (a - ap).
        const Vec6 rhs = (Force{tau.segment<3>(iv + 3), E * tau.segment<3>(iv)} - d.pA[k]).vec();
        d.a[k] = Motion::from(d.IA[k].llt().solve(rhs));
        const Motion da = d.a[k] - ap;
        qdd.segment<3>(iv) = E.transpose() * da.lin;
        qdd.segment<3>(iv + 3) = da.ang;
        break;
      }
    }
    d.f[k] = mul(d.IA[k], d.a[k]) + d.pA[k];
  }
  return qdd;
}

const VectorXd& rnea(const Model& model, Data& d, const VectorXd& q, const VectorXd& v,
                     const VectorXd& qdd, const Vec3& a0) {
  check_configuration(model, q);
  check_vector(v, model.nv, "v (velocity)");
  check_vector(qdd, model.nv, "qdd (acceleration)");
  if (!a0.allFinite()) throw std::invalid_argument("a0 (base acceleration) is not finite");
  kinematics_pose(model, d, q);
  kinematics_motion(model, d, v, &qdd, a0);
  const int n = model.nbodies;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const Inertia& I = model.inertia[k];
    d.f[k] = I * d.a[k] + cross(d.v[k], I * d.v[k]) - d.f_ext[k];
  }
  for (int i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    St_times(model, k, d.E_joint[k], d.f[k], d.tau);
    const int p = model.parent[k];
    if (p >= 0) d.f[static_cast<size_t>(p)] += d.X_up[k].apply_inverse(d.f[k]);
  }
  return d.tau;
}

VectorXd nonlinear_effects(const Model& model, Data& data, const VectorXd& q, const VectorXd& v,
                           const Vec3& a0) {
  return rnea(model, data, q, v, VectorXd::Zero(model.nv), a0);
}

const MatrixXd& crba(const Model& model, Data& d, const VectorXd& q) {
  check_configuration(model, q);
  kinematics_pose(model, d, q);
  const int n = model.nbodies;
  for (int i = 0; i < n; ++i) d.Ic[static_cast<size_t>(i)] = model.inertia[static_cast<size_t>(i)];
  for (int i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const int p = model.parent[k];
    if (p >= 0) d.Ic[static_cast<size_t>(p)] += d.Ic[k].transformed_to_parent(d.X_up[k]);
  }
  // M(j-block, i-block) = S_j^T (j_X_i^* Ic_i S_i), walking from i to the root (RBDA table 6.2).
  MatrixXd& M = d.M;
  M.setZero();
  Force F[6];
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const int nvi = joint_nv(model.joint_type[k]);
    if (nvi == 0) continue;
    const int iv = model.v_index[k];
    for (int c = 0; c < nvi; ++c) F[c] = d.Ic[k] * S_column(model, k, d.E_joint[k], c);
    for (int c = 0; c < nvi; ++c) St_times_into(model, k, d.E_joint[k], F[c], &M(iv, iv + c));
    size_t j = k;
    while (model.parent[j] >= 0) {
      for (int c = 0; c < nvi; ++c) F[c] = d.X_up[j].apply_inverse(F[c]);
      j = static_cast<size_t>(model.parent[j]);
      const int jv = model.v_index[j];
      for (int c = 0; c < nvi; ++c) St_times_into(model, j, d.E_joint[j], F[c], &M(jv, iv + c));
    }
  }
  // Only the upper triangle (rows of ancestors) was written: mirror it.
  M.triangularView<Eigen::StrictlyLower>() = M.transpose();
  return M;
}

Vec3 point_velocity(const Data& data, int body, const Vec3& point) {
  const auto k = static_cast<size_t>(body);
  const Motion& v = data.v[k];
  return data.R_base[k] * (v.lin + v.ang.cross(point));
}

Vec3 point_acceleration(const Data& data, int body, const Vec3& point, const Vec3& a0) {
  const auto k = static_cast<size_t>(body);
  const Motion& v = data.v[k];
  const Motion& a = data.a[k];
  const Vec3 vp = v.lin + v.ang.cross(point);
  const Vec3 classical = a.lin + a.ang.cross(point) + v.ang.cross(vp);
  return data.R_base[k] * classical - a0;
}

namespace {
const Landmark& landmark_at(const Model& model, int i) {
  if (i < 0 || i >= static_cast<int>(model.landmarks.size())) {
    std::ostringstream os;
    os << "landmark index " << i << " out of range [0, " << model.landmarks.size() << ")";
    throw std::invalid_argument(os.str());
  }
  return model.landmarks[static_cast<size_t>(i)];
}
}  // namespace

Vec3 landmark_position(const Model& model, const Data& data, int landmark) {
  const Landmark& l = landmark_at(model, landmark);
  return point_position(data, l.body, l.point);
}

Vec3 landmark_velocity(const Model& model, const Data& data, int landmark) {
  const Landmark& l = landmark_at(model, landmark);
  return point_velocity(data, l.body, l.point);
}

Vec3 landmark_acceleration(const Model& model, const Data& data, int landmark, const Vec3& a0) {
  const Landmark& l = landmark_at(model, landmark);
  return point_acceleration(data, l.body, l.point, a0);
}

MatrixXd point_jacobian(const Model& model, const Data& data, int body, const Vec3& point) {
  if (body < 0 || body >= model.nbodies) {
    std::ostringstream os;
    os << "point_jacobian: body index " << body << " out of range [0, " << model.nbodies << ")";
    throw std::invalid_argument(os.str());
  }
  MatrixXd J = MatrixXd::Zero(3, model.nv);
  const Vec3 pw = point_position(data, body, point);
  for (int j = body; j >= 0; j = model.parent[static_cast<size_t>(j)]) {
    const auto k = static_cast<size_t>(j);
    const int nvj = joint_nv(model.joint_type[k]);
    for (int c = 0; c < nvj; ++c) {
      const Motion s = data.X_base[k].apply_inverse(S_column(model, k, data.E_joint[k], c));
      J.col(model.v_index[k] + c) = s.lin + s.ang.cross(pw);
    }
  }
  return J;
}

void add_point_force(Data& data, int body, const Vec3& point, const Vec3& force_base) {
  const auto k = static_cast<size_t>(body);
  const Vec3 fb = data.R_base[k].transpose() * force_base;
  data.f_ext[k] += Force{point.cross(fb), fb};
}

void clear_external_forces(Data& data) {
  for (auto& f : data.f_ext) f = Force::Zero();
}

namespace {

// 0.5 q (x) (0, w) for a quaternion stored (w, x, y, z) at q[i..i+4).
Eigen::Vector4d quat_rate(const VectorXd& q, int i, const Vec3& w) {
  const double qw = q[i], qx = q[i + 1], qy = q[i + 2], qz = q[i + 3];
  return 0.5 * Eigen::Vector4d(
                   -qx * w.x() - qy * w.y() - qz * w.z(), qw * w.x() + qy * w.z() - qz * w.y(),
                   qw * w.y() - qx * w.z() + qz * w.x(), qw * w.z() + qx * w.y() - qy * w.x());
}

void quat_integrate(VectorXd& q, int i, const Vec3& w, double dt) {
  const Quat cur(q[i], q[i + 1], q[i + 2], q[i + 3]);
  const double angle = w.norm() * dt;
  Quat dq = Quat::Identity();
  if (angle != 0.0) dq = Quat(Eigen::AngleAxisd(angle, w.normalized()));
  Quat r = cur * dq;
  r.normalize();
  q[i] = r.w();
  q[i + 1] = r.x();
  q[i + 2] = r.y();
  q[i + 3] = r.z();
}

}  // namespace

void configuration_rate(const Model& model, const VectorXd& q, const VectorXd& v, VectorXd& qdot) {
  check_vector(q, model.nq, "q (configuration)");
  check_vector(v, model.nv, "v (velocity)");
  qdot.resize(model.nq);
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const int iq = model.q_index[k], iv = model.v_index[k];
    switch (model.joint_type[k]) {
      case JointType::Fixed:
        break;
      case JointType::Revolute:
      case JointType::Prismatic:
        qdot[iq] = v[iv];
        break;
      case JointType::Spherical:
        qdot.segment<4>(iq) = quat_rate(q, iq, v.segment<3>(iv));
        break;
      case JointType::Free:
        qdot.segment<3>(iq) = v.segment<3>(iv);
        qdot.segment<4>(iq + 3) = quat_rate(q, iq + 3, v.segment<3>(iv + 3));
        break;
    }
  }
}

VectorXd integrate_configuration(const Model& model, const VectorXd& q, const VectorXd& v,
                                 double dt) {
  check_vector(q, model.nq, "q (configuration)");
  check_vector(v, model.nv, "v (velocity)");
  VectorXd out = q;
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const int iq = model.q_index[k], iv = model.v_index[k];
    switch (model.joint_type[k]) {
      case JointType::Fixed:
        break;
      case JointType::Revolute:
      case JointType::Prismatic:
        out[iq] += v[iv] * dt;
        break;
      case JointType::Spherical:
        quat_integrate(out, iq, v.segment<3>(iv), dt);
        break;
      case JointType::Free:
        out.segment<3>(iq) += v.segment<3>(iv) * dt;
        quat_integrate(out, iq + 3, v.segment<3>(iv + 3), dt);
        break;
    }
  }
  return out;
}

void normalize_configuration(const Model& model, VectorXd& q) {
  check_vector(q, model.nq, "q (configuration)");
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const int iq = detail::quaternion_index(model, k);
    if (iq < 0) continue;
    const double nrm = q.segment<4>(iq).norm();
    if (nrm > 0.0) q.segment<4>(iq) /= nrm;
  }
}

double max_quaternion_norm_error(const Model& model, const VectorXd& q) {
  double e = 0.0;
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const int iq = detail::quaternion_index(model, k);
    if (iq < 0) continue;
    e = std::max(e, std::abs(q.segment<4>(iq).norm() - 1.0));
  }
  return e;
}

double kinetic_energy(const Model& model, const Data& data) {
  double T = 0.0;
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    T += 0.5 * dot(data.v[k], model.inertia[k] * data.v[k]);
  }
  return T;
}

double potential_energy(const Model& model, const Data& data, const Vec3& a0) {
  double V = 0.0;
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const Inertia& I = model.inertia[k];
    V += I.m * a0.dot(point_position(data, i, I.com()));
  }
  return V;
}

Force spatial_momentum(const Model& model, const Data& data) {
  Force h;
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    h += data.X_base[k].apply_inverse(model.inertia[k] * data.v[k]);
  }
  return h;
}

Vec3 center_of_mass(const Model& model, const Data& data) {
  Vec3 s = Vec3::Zero();
  double m = 0.0;
  for (int i = 0; i < model.nbodies; ++i) {
    const auto k = static_cast<size_t>(i);
    const Inertia& I = model.inertia[k];
    s += I.m * point_position(data, i, I.com());
    m += I.m;
  }
  return m > 0.0 ? Vec3(s / m) : Vec3::Zero();
}

}  // namespace hbm
