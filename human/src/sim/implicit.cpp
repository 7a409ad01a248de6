// Implicit stepping and forward-difference linearisation; see hbm/sim/implicit.hpp.
#include "hbm/sim/implicit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>

namespace hbm::sim {

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Columns [c0, c1) of J (jacobian()'s layout) on `sys`, with the rates (a0, w0) at x.
bool jacobian_columns(MechanicalSystem& sys, double t, const MechanicalState& x, const VectorXd& a0,
                      const VectorXd& w0, int c0, int c1, MatrixXd& J) {
  const int nv = sys.nv(), na = sys.na();
  VectorXd a(nv), w(na), dq = VectorXd::Zero(nv), q(x.q.size()), v = x.v, u = x.u;
  for (int c = c0; c < c1; ++c) {
    double h = 0.0;  // the step actually taken (rounding)
    bool ok = false;
    if (c < nv) {
      h = kFdStep;  // rad or m about the current configuration
      dq[c] = h;
      sys.retract(x.q, dq, q);
      dq[c] = 0.0;
      ok = sys.rates(t, q, x.v, x.u, a, w);
    } else if (c < 2 * nv) {
      const int j = c - nv;
      v[j] = x.v[j] + kFdStep * (1.0 + std::abs(x.v[j]));
      h = v[j] - x.v[j];
      ok = sys.rates(t, x.q, v, x.u, a, w);
      v[j] = x.v[j];
    } else {
      const int j = c - 2 * nv;
      u[j] = x.u[j] + kFdStep * (1.0 + std::abs(x.u[j]));
      h = u[j] - x.u[j];
      ok = sys.rates(t, x.q, x.v, u, a, w);
      u[j] = x.u[j];
    }
    if (!ok) return false;
    J.col(c).head(nv) = (a - a0) / h;
    J.col(c).tail(na) = (w - w0) / h;
  }
  return true;
}

}  // namespace

bool jacobian(MechanicalSystem& sys, double t, const MechanicalState& x, MatrixXd& J) {
  return jacobian(sys, {}, t, x, J);
}

int jacobian_threads() {
  static const int n = [] {
    if (const char* e = std::getenv("HBM_JACOBIAN_THREADS")) {
      const int k = std::atoi(e);
      if (k >= 1 && k <= 8) return k;
    }
    return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 2u));
  }();
  return n;
}

bool jacobian(MechanicalSystem& sys, std::span<MechanicalSystem* const> helpers, double t,
              const MechanicalState& x, MatrixXd& J) {
  const int nv = sys.nv(), na = sys.na(), n = 2 * nv + na;
  J.resize(nv + na, n);
  VectorXd a0(nv), w0(na);
  if (!sys.rates(t, x.q, x.v, x.u, a0, w0)) return false;
  // Contiguous blocks of columns, one per system; each column is the same function of the same
  // arguments whichever system computes it, so J does not depend on the split.
  const int parts = 1 + static_cast<int>(helpers.size());
  const auto begin = [&](int k) { return static_cast<int>(static_cast<long>(n) * k / parts); };
  std::vector<char> ok(static_cast<size_t>(parts), 0);
  std::vector<std::thread> threads;
  for (int k = 1; k < parts; ++k)
    threads.emplace_back([&, k] {
      ok[static_cast<size_t>(k)] = jacobian_columns(*helpers[static_cast<size_t>(k - 1)], t, x, a0,
                                                    w0, begin(k), begin(k + 1), J);
    });
  ok[0] = jacobian_columns(sys, t, x, a0, w0, begin(0), begin(1), J);
  for (std::thread& th : threads) th.join();
  for (char k : ok)
    if (!k) return false;
  return J.allFinite();
}

ImplicitEuler::ImplicitEuler(MechanicalSystem& sys, Options options) : sys_(sys), opt_(options) {}

bool ImplicitEuler::step(double t, double h, MechanicalState& x) {
  const bool kept = have_jacobian_;
  if (attempt(t, h, x)) return true;
  ++stats_.failures;
  have_jacobian_ = false;
  if (kept) {
    // The kept Jacobian may be what failed: once more with a fresh one.
    if (attempt(t, h, x)) return true;
    ++stats_.failures;
    have_jacobian_ = false;
  }
  return false;
}

bool ImplicitEuler::attempt(double t, double h, MechanicalState& x) {
  const int nv = sys_.nv(), na = sys_.na(), n = nv + na;
  if (!have_jacobian_) {
    const long before = stats_.evaluations;
    if (!jacobian(sys_, helpers_, t, x, J_)) return false;
    stats_.evaluations = before + 2 * nv + na + 1;
    ++stats_.jacobians;
    have_jacobian_ = true;
    h_factored_ = 0.0;
  }
  if (h != h_factored_) {
    N_ = -h * J_.rightCols(nv + na);  // columns v and u
    N_.leftCols(nv) -= h * h * J_.leftCols(nv);
    N_.diagonal().array() += 1.0;
    lu_.compute(N_);
    ++stats_.factorizations;
    h_factored_ = h;
  }
  v1_ = x.v;
  u1_ = x.u;
  r_.resize(n);
  double prev = 0.0;
  for (int it = 0; it < opt_.max_iterations; ++it) {
    hv_ = h * v1_;
    sys_.retract(x.q, hv_, q1_);
    ++stats_.evaluations;
    if (!sys_.rates(t + h, q1_, v1_, u1_, a_, w_)) return false;
    r_.head(nv) = v1_ - x.v - h * a_;
    r_.tail(na) = u1_ - x.u - h * w_;
    dx_ = lu_.solve(r_);
    if (!dx_.allFinite()) return false;
    v1_ -= dx_.head(nv);
    u1_ -= dx_.tail(na);
    double s = 0.0;
    for (int i = 0; i < n; ++i) {
      const double xi = i < nv ? v1_[i] : u1_[i - nv];
      const double e = dx_[i] / (opt_.rtol * std::abs(xi) + opt_.atol);
      s += e * e;
    }
    const double norm = std::sqrt(s / n);
    if (it > 0) {
      if (norm > 0.9 * prev) return false;  // not contracting
    }
    prev = norm;
    if (norm <= 1.0) {
      hv_ = h * v1_;
      sys_.retract(x.q, hv_, q1_);
      x.q = q1_;
      x.v = v1_;
      x.u = u1_;
      // Slow convergence: the Jacobian no longer describes the system; rebuild it at the next
      // step's start (a Jacobian costs about 2 nv evaluations, an iteration one).
      if (it >= opt_.slow_iterations) have_jacobian_ = false;
      ++stats_.steps;
      return true;
    }
  }
  return false;
}

void Ros2::set_jacobian(const MatrixXd& J) {
  J_ = J;
  Jqf_ = J_.leftCols(sys_.nv()).cast<float>();
  lus_.clear();
}

const Ros2::LU& Ros2::factor(double h) {
  for (const auto& [hh, lu] : lus_)
    if (hh == h) return lu;
  const int nv = sys_.nv(), na = sys_.na();
  const double gh = kGamma * h;
  MatrixXd N = -gh * J_.rightCols(nv + na);
  N.leftCols(nv) -= gh * gh * J_.leftCols(nv);
  N.diagonal().array() += 1.0;
  if (static_cast<int>(lus_.size()) >= kFactorizations) lus_.erase(lus_.begin());
  lus_.emplace_back(h, LU(N.cast<float>()));
  ++factorizations_;
  return lus_.back().second;
}

void Ros2::solve(const LU& lu, double gh, const VectorXd& F, VectorXd& k) {
  // F = (F_q, F_v, F_u): k_vu = N^-1 (F_vu + gh J_q F_q), k_q = F_q + gh k_v; J_q and N^-1 in
  // single precision (see the header).
  const int nv = sys_.nv(), na = sys_.na();
  Fqf_ = F.head(nv).cast<float>();
  rhsf_.noalias() = Jqf_ * Fqf_;
  rhsf_ = (F.tail(nv + na) + gh * rhsf_.cast<double>()).cast<float>();
  kf_ = lu.solve(rhsf_);
  k.resize(2 * nv + na);
  k.tail(nv + na) = kf_.cast<double>();
  k.head(nv) = F.head(nv) + gh * k.segment(nv, nv);
}

bool Ros2::step(double t, double h, const MechanicalState& x, MechanicalState& out, double rtol,
                double atol, double& err) {
  const int nv = sys_.nv(), na = sys_.na(), n = 2 * nv + na;
  const auto& lu = factor(h);
  const double gh = kGamma * h;
  // Stage 1 at z_n.
  F_.resize(n);
  ++evaluations_;
  if (!sys_.rates(t, x.q, x.v, x.u, a_, w_)) return false;
  F_ << x.v, a_, w_;
  solve(lu, gh, F_, k1_);
  if (!k1_.allFinite()) return false;
  // Stage 2 at z_n + h k1.
  dq_ = h * k1_.head(nv);
  sys_.retract(x.q, dq_, x2_.q);
  x2_.v = x.v + h * k1_.segment(nv, nv);
  x2_.u = x.u + h * k1_.tail(na);
  ++evaluations_;
  if (!sys_.rates(t + h, x2_.q, x2_.v, x2_.u, a_, w_)) return false;
  v_ = x2_.v;
  sys_.tangent_rate(dq_, v_);
  F_ << v_, a_, w_;
  F_ -= 2.0 * k1_;
  solve(lu, gh, F_, k2_);
  if (!k2_.allFinite()) return false;
  // The solution and the error estimate.
  dq_ = h * (1.5 * k1_.head(nv) + 0.5 * k2_.head(nv));
  sys_.retract(x.q, dq_, out.q);
  out.v = x.v + h * (1.5 * k1_.segment(nv, nv) + 0.5 * k2_.segment(nv, nv));
  out.u = x.u + h * (1.5 * k1_.tail(na) + 0.5 * k2_.tail(na));
  // The error estimate, filtered: W^-1 (h (k1 + k2) / 2) (see the header).
  e_ = 0.5 * h * (k1_ + k2_);
  solve(lu, gh, e_, ef_);
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double e = ef_[i];
    double scale = 1.0;
    if (i >= nv && i < 2 * nv)
      scale = std::max(std::abs(x.v[i - nv]), std::abs(out.v[i - nv]));
    else if (i >= 2 * nv)
      scale = std::max(std::abs(x.u[i - 2 * nv]), std::abs(out.u[i - 2 * nv]));
    const double r = e / (atol + rtol * scale);
    s += r * r;
  }
  err = std::sqrt(s / n);
  return std::isfinite(err) && out.q.allFinite() && out.v.allFinite() && out.u.allFinite();
}

}  // namespace hbm::sim
