#include "hbm/forces/joint_resistance.hpp"

#include <cmath>
#include <set>
#include <stdexcept>

namespace hbm::forces {

namespace {

// The log map of a quaternion q (of any positive norm: the formulas are ratios of its
// components, so q needs no normalisation), and the coefficient b of [phi]x^2 in
// Jr^-1(phi) = I + [phi]x / 2 + b [phi]x^2, b = 1/theta^2 - cot(theta/2) / (2 theta), from the
// quaternion itself: with q = (w, v), w >= 0 (-q is the same rotation), s = |v|,
// theta = 2 atan2(s, w) and cot(theta/2) = w / s, so b = (2 s - w theta) / (2 theta^2 s) and no
// tangent is evaluated.
struct LogMap {
  Vec3 phi;  // rad
  double b;  // 1/rad^2
};

// atan2(s, w) for s >= 0, w > 0 with s <= w / 10 (a rotation below 11.4 deg, most of the
// spine's): the Maclaurin series atan z = sum (-1)^n z^(2n+1) / (2n+1), z = s / w, to n = 8; the
// first term left out is below z^19 / 19 <= 5.3e-21 (relative 5.3e-20), under the rounding.
// Elsewhere std::atan2. A tenth of the joint resistance's cost was std::atan2 (issue 23).
double half_angle(double s, double w) {
  if (!(s <= 0.1 * w)) return std::atan2(s, w);
  const double z = s / w, z2 = z * z;
  double p = 1.0 / 17.0;
  for (const double c :
       {-1.0 / 15.0, 1.0 / 13.0, -1.0 / 11.0, 1.0 / 9.0, -1.0 / 7.0, 1.0 / 5.0, -1.0 / 3.0, 1.0})
    p = p * z2 + c;
  return z * p;
}

LogMap log_map(const Quat& q) {
  const double sign = q.w() < 0.0 ? -1.0 : 1.0;  // the angle in [0, pi]
  const double w = sign * q.w();
  const Vec3 v = sign * q.vec();
  const double s = v.norm();
  LogMap out;
  double theta;  // rad, |phi|
  if (s < 1e-8 * w) {
    // theta = 2 atan2(s, w) ~ 2 s / w (1 - s^2 / (3 w^2)); error O((s/w)^5).
    const double f = (2.0 / w) * (1.0 - s * s / (3.0 * w * w));
    theta = f * s;
    out.phi = f * v;
  } else {
    theta = 2.0 * half_angle(s, w);
    out.phi = v * (theta / s);
  }
  if (theta < 1e-2) {
    const double t2 = theta * theta;
    out.b = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;  // Taylor series, error O(theta^6)
  } else {
    out.b = (2.0 * s - w * theta) / (2.0 * theta * theta * s);
  }
  return out;
}

}  // namespace

Vec3 rotation_vector(const Quat& q_in) {
  return log_map(q_in).phi;
}

Mat3 inverse_right_jacobian(const Vec3& phi) {
  const double theta = phi.norm();
  const Mat3 P = skew(phi);
  double b;  // coefficient of [phi]x^2: 1/theta^2 - cot(theta/2) / (2 theta)
  if (theta < 1e-2) {
    const double t2 = theta * theta;
    b = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;  // Taylor series, error O(theta^6)
  } else {
    b = 1.0 / (theta * theta) - 1.0 / (2.0 * theta * std::tan(0.5 * theta));
  }
  return Mat3::Identity() + 0.5 * P + b * P * P;
}

// ---------------------------------------------------------------------------------------------
// JointResistance

int JointResistance::size() const {
  switch (kind) {
    case ResistanceKind::Revolute:
      return 1;
    case ResistanceKind::Spherical:
      return 3;
    case ResistanceKind::SixDof:
      return 6;
  }
  return 0;
}

void JointResistance::validate() const {
  if (static_cast<int>(axes.size()) != size())
    throw std::invalid_argument("joint resistance '" + joint + "': " + std::to_string(axes.size()) +
                                " laws given, " + std::to_string(size()) +
                                " expected for its kind");
  for (size_t i = 0; i < axes.size(); ++i)
    if (!std::isfinite(axes[i].offset))
      throw std::invalid_argument("joint resistance '" + joint + "': non-finite offset of law " +
                                  std::to_string(i));
  for (const auto& [name, q] : {std::pair{"frame", &frame}, std::pair{"reference", &reference}}) {
    if (!q->coeffs().allFinite() || std::abs(q->norm() - 1.0) > 1e-9)
      throw std::invalid_argument("joint resistance '" + joint + "': " + name +
                                  " is not a unit quaternion");
    if (kind == ResistanceKind::Revolute && q->coeffs() != Quat::Identity().coeffs())
      throw std::invalid_argument("joint resistance '" + joint + "': a revolute joint has no " +
                                  name + " (it must be the identity)");
  }
}

namespace {

int nq_of(ResistanceKind k) {
  switch (k) {
    case ResistanceKind::Revolute:
      return 1;
    case ResistanceKind::Spherical:
      return 4;
    case ResistanceKind::SixDof:
      return 7;
  }
  return 0;
}

Quat quat_from(const Eigen::Ref<const Eigen::VectorXd>& q, int i) {
  return Quat(q[i], q[i + 1], q[i + 2], q[i + 3]);
}

}  // namespace

namespace {

// The reference of a joint in use: C, and D = C^-1 S (see the header comment), normalised; whether
// both are the identity (then the plain formulas apply, bit for bit as without a reference).
using Ref = JointResistance::Frames;

Ref reference_of(const JointResistance& r) {
  return r.frames();
}

// phi = log(C R(q) C^-1 S) = log(C R(q) D).
Vec3 anatomical_rotation_vector(const Ref& f, const Quat& q) {
  if (f.identity) return rotation_vector(q);
  return rotation_vector(f.C * q.normalized() * f.D);
}

LogMap anatomical_log_map(const Ref& f, const Quat& q) {
  if (f.identity) return log_map(q);
  return log_map(f.C * q * f.D);  // C, D unit quaternions
}

}  // namespace

Eigen::VectorXd JointResistance::law_coordinates(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const Ref f = reference_of(*this);
  Eigen::VectorXd x(size());
  switch (kind) {
    case ResistanceKind::Revolute:
      x[0] = q[0];
      break;
    case ResistanceKind::Spherical:
      x = anatomical_rotation_vector(f, quat_from(q, 0));
      break;
    case ResistanceKind::SixDof:
      x.head<3>() = f.identity ? Vec3(q.head<3>()) : Vec3(f.C_m * q.head<3>());
      x.tail<3>() = anatomical_rotation_vector(f, quat_from(q, 3));
      break;
  }
  return x;
}

Eigen::VectorXd JointResistance::deflections(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Eigen::VectorXd x = law_coordinates(q);
  for (int i = 0; i < size(); ++i) x[i] -= axes[i].offset;
  return x;
}

JointResistance::Frames JointResistance::frames() const {
  Frames f;
  f.identity = frame.coeffs() == Quat::Identity().coeffs() &&
               reference.coeffs() == Quat::Identity().coeffs();
  f.C = frame.normalized();
  f.D = f.C.conjugate() * reference.normalized();
  f.C_m = f.C.toRotationMatrix();
  f.D_m = f.D.toRotationMatrix();
  return f;
}

void JointResistance::generalized_force(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& v,
                                        const JointHistory& h,
                                        Eigen::Ref<Eigen::VectorXd> tau) const {
  generalized_force(q, v, h, frames(), tau);
}

void JointResistance::generalized_force(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& v,
                                        const JointHistory& h, const Frames& f,
                                        Eigen::Ref<Eigen::VectorXd> tau) const {
  if (static_cast<int>(h.size()) != size())
    throw std::invalid_argument("joint resistance '" + joint + "': history has the wrong size");
  switch (kind) {
    case ResistanceKind::Revolute:
      tau[0] = -axes[0].law.resistance(q[0] - axes[0].offset, v[0], h[0]);
      return;
    case ResistanceKind::Spherical:
    case ResistanceKind::SixDof: {
      const int r0 = kind == ResistanceKind::SixDof ? 3 : 0;  // first rotational law
      const LogMap lm = anatomical_log_map(f, quat_from(q, r0));
      const Vec3& phi = lm.phi;
      // omega_A = D^T omega (the child's anatomical frame), phidot = Jr^-1 omega_A, and the
      // moment t = Jr^-T m, with Jr^-1 = I + [phi]x / 2 + b [phi]x^2 applied as cross products
      // ([phi]x^T = -[phi]x).
      const Vec3 w =
          f.identity ? Vec3(v.segment<3>(r0)) : Vec3(f.D_m.transpose() * v.segment<3>(r0));
      const Vec3 pw = phi.cross(w);
      const Vec3 phidot = w + 0.5 * pw + lm.b * phi.cross(pw);
      Vec3 m;
      for (int i = 0; i < 3; ++i) {
        const AxisLaw& a = axes[r0 + i];
        m[i] = a.law.resistance(phi[i] - a.offset, phidot[i], h[r0 + i]);
      }
      const Vec3 pm = phi.cross(m);
      const Vec3 t = m - 0.5 * pm + lm.b * phi.cross(pm);
      tau.segment<3>(r0) = f.identity ? Vec3(-t) : Vec3(-(f.D_m * t));
      if (r0 == 3) {
        // Translations read in P: x = C p, xdot = C pdot; tau_lin = -C^T R.
        const Vec3 p = f.identity ? Vec3(q.head<3>()) : Vec3(f.C_m * q.head<3>());
        const Vec3 pd = f.identity ? Vec3(v.head<3>()) : Vec3(f.C_m * v.head<3>());
        Vec3 r;
        for (int i = 0; i < 3; ++i)
          r[i] = axes[i].law.resistance(p[i] - axes[i].offset, pd[i], h[i]);
        tau.head<3>() = f.identity ? Vec3(-r) : Vec3(-(f.C_m.transpose() * r));
      }
      return;
    }
  }
}

void JointResistance::update_history(const Eigen::Ref<const Eigen::VectorXd>& q,
                                     JointHistory& h) const {
  if (static_cast<int>(h.size()) != size())
    throw std::invalid_argument("joint resistance '" + joint + "': history has the wrong size");
  const Eigen::VectorXd x = deflections(q);
  for (int i = 0; i < size(); ++i) axes[i].law.update_history(x[i], h[i]);
}

// ---------------------------------------------------------------------------------------------
// Scaling

namespace {

// One side with deflections times kd and loads times kg (stop stiffness times kg / kd).
Side scaled_side(const Side& s, double kd, double kg, const std::string& what) {
  std::vector<double> d = s.loading.deflection(), g = s.loading.load();
  for (double& x : d) x *= kd;
  for (double& x : g) x *= kg;
  Side o;
  o.loading = Curve(std::move(d), std::move(g), what);
  o.energy_fraction = s.energy_fraction;
  o.stop.onset = s.stop.onset * kd;
  o.stop.stiffness = s.stop.stiffness * (kg / kd);
  o.stop.width = s.stop.width * kd;
  return o;
}

}  // namespace

JointResistance scaled(const JointResistance& r, double lambda) {
  if (!std::isfinite(lambda) || lambda <= 0.0)
    throw std::invalid_argument("joint resistance '" + r.joint + "': length scale " +
                                std::to_string(lambda) + " is not a positive number");
  JointResistance o = r;
  if (lambda == 1.0) return o;
  const int n_lin = r.kind == ResistanceKind::SixDof ? 3 : 0;  // translational laws first
  for (int i = 0; i < static_cast<int>(o.axes.size()); ++i) {
    AxisLaw& a = o.axes[static_cast<size_t>(i)];
    const bool lin = i < n_lin;
    const double kd = lin ? lambda : 1.0;                                // deflection
    const double kg = lin ? lambda * lambda : lambda * lambda * lambda;  // load
    const double kc = kg * lambda / kd;  // damping: load x time (lambda_t = lambda) / deflection
    const std::string what = r.joint + " law " + std::to_string(i);
    a.law = Characteristic(scaled_side(a.law.positive(), kd, kg, what),
                           scaled_side(a.law.negative(), kd, kg, what), a.law.damping() * kc, what);
    a.offset *= kd;
  }
  return o;
}

void scale_axis_law(JointResistance& r, int axis, double stiffness, double damping,
                    double energy_fraction) {
  if (!std::isfinite(stiffness) || stiffness <= 0.0 || !std::isfinite(damping) || damping <= 0.0)
    throw std::invalid_argument("joint resistance '" + r.joint + "': scale factors " +
                                std::to_string(stiffness) + ", " + std::to_string(damping) +
                                " must be positive numbers");
  if (!std::isfinite(energy_fraction) || energy_fraction >= 1.0)
    throw std::invalid_argument("joint resistance '" + r.joint + "': hysteresis energy fraction " +
                                std::to_string(energy_fraction) +
                                " must be below 1 (negative: unchanged)");
  if (axis < 0 || axis >= static_cast<int>(r.axes.size()))
    throw std::invalid_argument("joint resistance '" + r.joint + "': no axis " +
                                std::to_string(axis));
  AxisLaw& a = r.axes[static_cast<size_t>(axis)];
  const std::string what = r.joint + " law " + std::to_string(axis);
  Side pos = scaled_side(a.law.positive(), 1.0, stiffness, what);
  Side neg = scaled_side(a.law.negative(), 1.0, stiffness, what);
  if (energy_fraction >= 0.0) pos.energy_fraction = neg.energy_fraction = energy_fraction;
  a.law = Characteristic(std::move(pos), std::move(neg), a.law.damping() * damping, what);
}

// ---------------------------------------------------------------------------------------------
// ResistanceSet

ResistanceSet::ResistanceSet(const Model& model, std::vector<JointResistance> resistances)
    : nq_(model.nq), nv_(model.nv) {
  std::set<std::string> seen;
  for (auto& r : resistances) {
    r.validate();
    if (!seen.insert(r.joint).second)
      throw std::invalid_argument("joint resistance '" + r.joint + "' given twice");
    int body = -1;
    for (int b = 0; b < model.nbodies; ++b)
      if (model.joint_name[b] == r.joint) body = b;
    if (body < 0)
      throw std::invalid_argument("joint resistance '" + r.joint + "': no joint of that name");
    const JointType t = model.joint_type[body];
    const bool ok = (r.kind == ResistanceKind::Revolute && t == JointType::Revolute) ||
                    (r.kind == ResistanceKind::Spherical && t == JointType::Spherical) ||
                    (r.kind == ResistanceKind::SixDof && t == JointType::Free);
    if (!ok)
      throw std::invalid_argument("joint resistance '" + r.joint + "': its kind does not match " +
                                  "the joint type '" + std::string(joint_type_name(t)) + "'");
    if (joint_nq(t) != nq_of(r.kind) || joint_nv(t) != r.size())
      throw std::invalid_argument("joint resistance '" + r.joint + "': coordinate count mismatch");
    const JointResistance::Frames fr = r.frames();
    entries_.push_back({std::move(r), fr, body, model.q_index[body], model.v_index[body]});
  }
}

ResistanceState ResistanceSet::initial_state() const {
  ResistanceState s;
  s.joints.reserve(entries_.size());
  for (const auto& e : entries_) s.joints.emplace_back(e.res.size());
  return s;
}

void ResistanceSet::add_generalized_forces(const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                                           const ResistanceState& state,
                                           Eigen::VectorXd& tau) const {
  if (q.size() != nq_ || v.size() != nv_ || tau.size() != nv_)
    throw std::invalid_argument("ResistanceSet: q, v or tau has the wrong size");
  if (state.joints.size() != entries_.size())
    throw std::invalid_argument("ResistanceSet: state has the wrong number of joints");
  Eigen::Matrix<double, 6, 1> t;
  for (size_t i = 0; i < entries_.size(); ++i) {
    const Entry& e = entries_[i];
    const int n = e.res.size();
    const int nq = nq_of(e.res.kind);
    e.res.generalized_force(q.segment(e.q_index, nq), v.segment(e.v_index, n), state.joints[i],
                            e.frames, t.head(n));
    tau.segment(e.v_index, n) += t.head(n);
  }
}

void ResistanceSet::update_history(const Eigen::VectorXd& q, ResistanceState& state) const {
  if (q.size() != nq_) throw std::invalid_argument("ResistanceSet: q has the wrong size");
  if (state.joints.size() != entries_.size())
    throw std::invalid_argument("ResistanceSet: state has the wrong number of joints");
  for (size_t i = 0; i < entries_.size(); ++i)
    entries_[i].res.update_history(q.segment(entries_[i].q_index, nq_of(entries_[i].res.kind)),
                                   state.joints[i]);
}

}  // namespace hbm::forces
