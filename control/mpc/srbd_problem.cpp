// SPDX-License-Identifier: MIT
// SRBD NLP of paper eq. 22: objective, dynamics defects and their hand-written sparse Jacobian and Hessian.
#include "control/mpc/srbd_problem.hpp"

#include <algorithm>
#include <utility>

#include "control/mpc/srbd_math.hpp"

namespace strider::mpc {

namespace {

using core::Mat3;
using core::Vec3;
using detail::Quat4;

// Pattern pass: records (row, col) in emission order; for the Hessian it keeps the lower triangle.
struct PatternSink {
  std::vector<std::pair<int, int>>* out;
  bool lower;
  void Add(int i, int j, double /*v*/) {
    if (lower && j > i) std::swap(i, j);
    out->emplace_back(i, j);
  }
};

// Value pass: emission e goes to unique slot slot[e]; duplicates are summed.
struct ValueSink {
  const int* slot;
  double* values;
  int n = 0;
  void Add(int /*i*/, int /*j*/, double v) { values[slot[n++]] += v; }
};

void Compress(const std::vector<std::pair<int, int>>& emitted, std::vector<int>* rows, std::vector<int>* cols,
              std::vector<int>* slots) {
  std::vector<std::pair<int, int>> uniq = emitted;
  std::sort(uniq.begin(), uniq.end());
  uniq.erase(std::unique(uniq.begin(), uniq.end()), uniq.end());
  rows->resize(uniq.size());
  cols->resize(uniq.size());
  for (std::size_t e = 0; e < uniq.size(); ++e) {
    (*rows)[e] = uniq[e].first;
    (*cols)[e] = uniq[e].second;
  }
  slots->resize(emitted.size());
  for (std::size_t e = 0; e < emitted.size(); ++e) {
    (*slots)[e] = static_cast<int>(std::lower_bound(uniq.begin(), uniq.end(), emitted[e]) - uniq.begin());
  }
}

inline Vec3 V3(const double* p) { return Vec3(p[0], p[1], p[2]); }
inline Quat4 Q4(const double* p) { return Quat4(p[0], p[1], p[2], p[3]); }
inline Quat4 UnitQuat(int c) { return Quat4::Unit(c); }

constexpr int kFeet = core::kNumFeet;
constexpr int kPts = core::kMpcPointsPerFoot;

// Forces, arms and torque of one interval (shared by residuals, Jacobian and Hessian).
struct IntervalForces {
  Vec3 f[kFeet][kPts];   // W_ij
  Vec3 arm[kFeet][kPts]; // p_i + D_ij - r
  Vec3 f_foot[kFeet];
  Vec3 f_tot;
  Vec3 tau;              // world torque about the CoM
};

void EvalForces(const SrbdProblem::IntervalParams& ip, const double* xk, const double* uk, IntervalForces* out) {
  const Vec3 r = V3(xk + SrbdProblem::kR);
  out->f_tot.setZero();
  out->tau.setZero();
  for (int i = 0; i < kFeet; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    const Vec3 p = V3(xk + SrbdProblem::kP + 3 * i);
    out->f_foot[i].setZero();
    for (int j = 0; j < kPts; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const Eigen::Map<const Eigen::Vector4d> lam(uk + SrbdProblem::Lam(i, j, 0));
      out->f[i][j] = ip.ray_W[ui] * lam;
      out->arm[i][j] = p + ip.offset_W[ui][uj] - r;
      out->f_foot[i] += out->f[i][j];
      out->tau += out->arm[i][j].cross(out->f[i][j]);
    }
    out->f_tot += out->f_foot[i];
  }
}

}  // namespace

void SrbdProblem::Init(const MpcConfig& config) {
  cfg_ = config;
  inertia_ = config.inertia_B;
  inertia_inv_ = inertia_.inverse();
  // Neutral parameters: the pattern does not depend on them (emission never branches on values).
  params_ = Params{};
  std::vector<double> x(kNumVars, 0.0), mult(kNumRows, 0.0);
  for (int k = 0; k <= kN; ++k) x[static_cast<std::size_t>(X(k) + kQ + 3)] = 1.0;

  std::vector<std::pair<int, int>> emitted;
  PatternSink js{&emitted, false};
  EmitJacobian(x.data(), js);
  Compress(emitted, &jac_rows_, &jac_cols_, &jac_slot_);

  emitted.clear();
  PatternSink hs{&emitted, true};
  EmitHessian(x.data(), 1.0, mult.data(), hs);
  Compress(emitted, &hess_rows_, &hess_cols_, &hess_slot_);
}

void SrbdProblem::Bounds(double* x_l, double* x_u) const noexcept {
  constexpr double kInf = 1e20;
  for (int v = 0; v < kNumVars; ++v) {
    x_l[v] = -kInf;
    x_u[v] = kInf;
  }
  for (int c = 0; c < kNx; ++c) x_l[X(0) + c] = x_u[X(0) + c] = params_.x0[static_cast<std::size_t>(c)];
  for (int k = 1; k <= kN; ++k) {
    const NodeParams& np = params_.node[static_cast<std::size_t>(k)];
    for (int i = 0; i < kFeet; ++i) {
      if (!np.foot_fixed[static_cast<std::size_t>(i)]) continue;
      for (int a = 0; a < 3; ++a) x_l[X(k) + kPd + 3 * i + a] = x_u[X(k) + kPd + 3 * i + a] = 0.0;
    }
  }
  for (int k = 0; k < kN; ++k) {
    const IntervalParams& ip = params_.interval[static_cast<std::size_t>(k)];
    for (int i = 0; i < kFeet; ++i) {
      const bool stance = ip.stance[static_cast<std::size_t>(i)];
      for (int l = 0; l < kLamPerFoot; ++l) {
        const int v = U(k) + kLam + kLamPerFoot * i + l;
        x_l[v] = 0.0;                    // eq. 17: inside the pyramid
        x_u[v] = stance ? kInf : 0.0;    // eq. 18: no force while swinging
      }
    }
  }
}

double SrbdProblem::Objective(const double* x) const noexcept {
  const MpcWeights& w = cfg_.weights;
  const Vec3 g(0, 0, -cfg_.gravity);
  double f = 0.0;
  for (int k = 1; k <= kN; ++k) {
    const double* xk = x + X(k);
    const NodeParams& np = params_.node[static_cast<std::size_t>(k)];
    const double ez = xk[kR + 2] - np.com_z_ref;
    const double ex = xk[kR + 0] - np.com_xy_ref.x();
    const double ey = xk[kR + 1] - np.com_xy_ref.y();
    f += w.com_height * ez * ez + w.com_xy * (ex * ex + ey * ey);
    f += w.orientation * (Q4(xk + kQ) - np.quat_ref).squaredNorm();
    f += w.ang_vel * V3(xk + kW).squaredNorm();
    for (int i = 0; i < kFeet; ++i) {
      // eq. 15 summed over the two points of a rigid foot: c_ij - c_ij,ref = p_i - p_i,ref for both j.
      const Vec3 e = V3(xk + kP + 3 * i) - np.p_ref[static_cast<std::size_t>(i)];
      f += kPts * (w.foot_xy * (e.x() * e.x() + e.y() * e.y()) + w.foot_z * e.z() * e.z());
    }
  }
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* uk = x + U(k);
    IntervalForces fr;
    EvalForces(params_.interval[static_cast<std::size_t>(k)], xk, uk, &fr);
    f += w.com_acc * (fr.f_tot / cfg_.mass + g).squaredNorm();
    for (int i = 0; i < kFeet; ++i) {
      for (int j = 0; j < kPts; ++j) f += w.force * fr.f[i][j].squaredNorm();
      f += w.foot_acc * V3(uk + kA + 3 * i).squaredNorm();
    }
    for (int l = 0; l < 2 * kLamPerFoot; ++l) f += w.ray_reg * uk[kLam + l] * uk[kLam + l];
  }
  return f;
}

void SrbdProblem::Gradient(const double* x, double* grad) const noexcept {
  const MpcWeights& w = cfg_.weights;
  const Vec3 g(0, 0, -cfg_.gravity);
  for (int v = 0; v < kNumVars; ++v) grad[v] = 0.0;
  for (int k = 1; k <= kN; ++k) {
    const double* xk = x + X(k);
    double* gk = grad + X(k);
    const NodeParams& np = params_.node[static_cast<std::size_t>(k)];
    gk[kR + 0] += 2 * w.com_xy * (xk[kR + 0] - np.com_xy_ref.x());
    gk[kR + 1] += 2 * w.com_xy * (xk[kR + 1] - np.com_xy_ref.y());
    gk[kR + 2] += 2 * w.com_height * (xk[kR + 2] - np.com_z_ref);
    for (int c = 0; c < 4; ++c) gk[kQ + c] += 2 * w.orientation * (xk[kQ + c] - np.quat_ref[c]);
    for (int a = 0; a < 3; ++a) gk[kW + a] += 2 * w.ang_vel * xk[kW + a];
    for (int i = 0; i < kFeet; ++i) {
      const Vec3 e = V3(xk + kP + 3 * i) - np.p_ref[static_cast<std::size_t>(i)];
      gk[kP + 3 * i + 0] += 2 * kPts * w.foot_xy * e.x();
      gk[kP + 3 * i + 1] += 2 * kPts * w.foot_xy * e.y();
      gk[kP + 3 * i + 2] += 2 * kPts * w.foot_z * e.z();
    }
  }
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* uk = x + U(k);
    double* gu = grad + U(k);
    const IntervalParams& ip = params_.interval[static_cast<std::size_t>(k)];
    IntervalForces fr;
    EvalForces(ip, xk, uk, &fr);
    const Vec3 rdd = fr.f_tot / cfg_.mass + g;
    for (int i = 0; i < kFeet; ++i) {
      for (int a = 0; a < 3; ++a) gu[kA + 3 * i + a] += 2 * w.foot_acc * uk[kA + 3 * i + a];
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          const Vec3 e = ip.ray_W[static_cast<std::size_t>(i)].col(r);
          const int l = Lam(i, j, r);
          gu[l] += 2 * w.com_acc * e.dot(rdd) / cfg_.mass + 2 * w.force * e.dot(fr.f[i][j]) +
                   2 * w.ray_reg * uk[l];
        }
      }
    }
  }
}

void SrbdProblem::Constraints(const double* x, double* gout) const noexcept {
  const double dt = cfg_.dt;
  const Vec3 g(0, 0, -cfg_.gravity);
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* uk = x + U(k);
    const double* x1 = x + X(k + 1);
    double* c = gout + kNx * k;
    IntervalForces fr;
    EvalForces(params_.interval[static_cast<std::size_t>(k)], xk, uk, &fr);
    const Vec3 rdd = fr.f_tot / cfg_.mass + g;
    const Vec3 v = V3(xk + kV);
    const Vec3 cr = V3(x1 + kR) - V3(xk + kR) - dt * v - 0.5 * dt * dt * rdd;
    const Vec3 cv = V3(x1 + kV) - v - dt * rdd;
    const Vec3 w0 = V3(xk + kW), w1 = V3(x1 + kW);
    detail::Increment inc;
    detail::EvalIncrement(0.25 * dt * (w0 + w1), false, &inc);
    const Quat4 cq = Q4(x1 + kQ) - detail::QuatMul(Q4(xk + kQ), inc.h);
    const Mat3 R = detail::RotHom(Q4(xk + kQ));
    const Vec3 cw = w1 - w0 - dt * inertia_inv_ * (R.transpose() * fr.tau - w0.cross(inertia_ * w0));
    for (int a = 0; a < 3; ++a) {
      c[kR + a] = cr[a];
      c[kV + a] = cv[a];
      c[kW + a] = cw[a];
    }
    for (int q = 0; q < 4; ++q) c[kQ + q] = cq[q];
    for (int i = 0; i < kFeet; ++i) {
      for (int a = 0; a < 3; ++a) {
        const int o = 3 * i + a;
        c[kP + o] = x1[kP + o] - xk[kP + o] - dt * xk[kPd + o] - 0.5 * dt * dt * uk[kA + o];
        c[kPd + o] = x1[kPd + o] - xk[kPd + o] - dt * uk[kA + o];
      }
    }
  }
}

template <class Sink>
void SrbdProblem::EmitJacobian(const double* x, Sink& s) const {
  const double dt = cfg_.dt;
  const double m = cfg_.mass;
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* uk = x + U(k);
    const double* x1 = x + X(k + 1);
    const int row = kNx * k, ck = X(k), cu = U(k), c1 = X(k + 1);
    const IntervalParams& ip = params_.interval[static_cast<std::size_t>(k)];
    IntervalForces fr;
    EvalForces(ip, xk, uk, &fr);

    // Translational rows (linear).
    for (int a = 0; a < 3; ++a) {
      s.Add(row + kR + a, c1 + kR + a, 1.0);
      s.Add(row + kR + a, ck + kR + a, -1.0);
      s.Add(row + kR + a, ck + kV + a, -dt);
      s.Add(row + kV + a, c1 + kV + a, 1.0);
      s.Add(row + kV + a, ck + kV + a, -1.0);
    }
    for (int i = 0; i < kFeet; ++i) {
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          const int col = cu + Lam(i, j, r);
          for (int a = 0; a < 3; ++a) {
            const double e = ip.ray_W[static_cast<std::size_t>(i)](a, r) / m;
            s.Add(row + kR + a, col, -0.5 * dt * dt * e);
            s.Add(row + kV + a, col, -dt * e);
          }
        }
      }
      for (int a = 0; a < 3; ++a) {
        const int o = 3 * i + a;
        s.Add(row + kP + o, c1 + kP + o, 1.0);
        s.Add(row + kP + o, ck + kP + o, -1.0);
        s.Add(row + kP + o, ck + kPd + o, -dt);
        s.Add(row + kP + o, cu + kA + o, -0.5 * dt * dt);
        s.Add(row + kPd + o, c1 + kPd + o, 1.0);
        s.Add(row + kPd + o, ck + kPd + o, -1.0);
        s.Add(row + kPd + o, cu + kA + o, -dt);
      }
    }

    // Quaternion rows: q1 - q (x) h(u), u = dt/4 (w0 + w1).
    const Quat4 q = Q4(xk + kQ);
    const Vec3 w0 = V3(xk + kW), w1 = V3(x1 + kW);
    detail::Increment inc;
    detail::EvalIncrement(0.25 * dt * (w0 + w1), false, &inc);
    for (int c = 0; c < 4; ++c) s.Add(row + kQ + c, c1 + kQ + c, 1.0);
    for (int d = 0; d < 4; ++d) {
      const Quat4 col = detail::QuatMul(UnitQuat(d), inc.h);
      for (int c = 0; c < 4; ++c) s.Add(row + kQ + c, ck + kQ + d, -col[c]);
    }
    for (int a = 0; a < 3; ++a) {
      const Quat4 col = -0.25 * dt * detail::QuatMul(q, inc.dh.col(a));
      for (int c = 0; c < 4; ++c) {
        s.Add(row + kQ + c, ck + kW + a, col[c]);
        s.Add(row + kQ + c, c1 + kW + a, col[c]);
      }
    }

    // Angular rows: w1 - w0 - dt I^-1 (R^T tau - w0 x I w0).
    const Mat3 R = detail::RotHom(q);
    const Mat3& I = inertia_;
    const Mat3 G = -dt * inertia_inv_;  // common left factor
    const Mat3 dw0 = -Mat3::Identity() - G * (detail::Skew(w0) * I - detail::Skew(I * w0));
    for (int a = 0; a < 3; ++a) {
      s.Add(row + kW + a, c1 + kW + a, 1.0);
      for (int b = 0; b < 3; ++b) s.Add(row + kW + a, ck + kW + b, dw0(a, b));
    }
    for (int c = 0; c < 4; ++c) {
      const Vec3 col = G * (detail::RotHomDeriv(q, c).transpose() * fr.tau);
      for (int a = 0; a < 3; ++a) s.Add(row + kW + a, ck + kQ + c, col[a]);
    }
    const Mat3 GRt = G * R.transpose();
    const Mat3 dr = GRt * detail::Skew(fr.f_tot);  // d tau / d r = [F]x
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s.Add(row + kW + a, ck + kR + b, dr(a, b));
    for (int i = 0; i < kFeet; ++i) {
      const Mat3 dp = -GRt * detail::Skew(fr.f_foot[i]);  // d tau / d p_i = -[F_i]x
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) s.Add(row + kW + a, ck + kP + 3 * i + b, dp(a, b));
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          const Vec3 col = GRt * fr.arm[i][j].cross(ip.ray_W[static_cast<std::size_t>(i)].col(r));
          for (int a = 0; a < 3; ++a) s.Add(row + kW + a, cu + Lam(i, j, r), col[a]);
        }
      }
    }
  }
}

template <class Sink>
void SrbdProblem::EmitHessian(const double* x, double sigma, const double* mult, Sink& s) const {
  const MpcWeights& w = cfg_.weights;
  const double dt = cfg_.dt;
  const double m = cfg_.mass;
  // Objective, node terms (nodes 1..N; diagonal).
  for (int k = 1; k <= kN; ++k) {
    const int ck = X(k);
    s.Add(ck + kR + 0, ck + kR + 0, 2 * sigma * w.com_xy);
    s.Add(ck + kR + 1, ck + kR + 1, 2 * sigma * w.com_xy);
    s.Add(ck + kR + 2, ck + kR + 2, 2 * sigma * w.com_height);
    for (int c = 0; c < 4; ++c) s.Add(ck + kQ + c, ck + kQ + c, 2 * sigma * w.orientation);
    for (int a = 0; a < 3; ++a) s.Add(ck + kW + a, ck + kW + a, 2 * sigma * w.ang_vel);
    for (int i = 0; i < kFeet; ++i) {
      s.Add(ck + kP + 3 * i + 0, ck + kP + 3 * i + 0, 2 * sigma * kPts * w.foot_xy);
      s.Add(ck + kP + 3 * i + 1, ck + kP + 3 * i + 1, 2 * sigma * kPts * w.foot_xy);
      s.Add(ck + kP + 3 * i + 2, ck + kP + 3 * i + 2, 2 * sigma * kPts * w.foot_z);
    }
  }
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* uk = x + U(k);
    const double* x1 = x + X(k + 1);
    const int row = kNx * k, ck = X(k), cu = U(k), c1 = X(k + 1);
    const IntervalParams& ip = params_.interval[static_cast<std::size_t>(k)];

    // Objective, input terms: foot accelerations (diagonal) and the dense ray block of eq. 16.
    for (int o = 0; o < 6; ++o) s.Add(cu + kA + o, cu + kA + o, 2 * sigma * w.foot_acc);
    for (int i1 = 0; i1 < kFeet; ++i1) {
      for (int j1 = 0; j1 < kPts; ++j1) {
        for (int r1 = 0; r1 < kRays; ++r1) {
          const int l1 = Lam(i1, j1, r1);
          const Vec3 e1 = ip.ray_W[static_cast<std::size_t>(i1)].col(r1);
          for (int i2 = 0; i2 < kFeet; ++i2) {
            for (int j2 = 0; j2 < kPts; ++j2) {
              for (int r2 = 0; r2 < kRays; ++r2) {
                const int l2 = Lam(i2, j2, r2);
                if (l2 > l1) continue;
                const Vec3 e2 = ip.ray_W[static_cast<std::size_t>(i2)].col(r2);
                double h = 2 * w.com_acc * e1.dot(e2) / (m * m);
                if (i1 == i2 && j1 == j2) h += 2 * w.force * e1.dot(e2) + (r1 == r2 ? 2 * w.ray_reg : 0.0);
                s.Add(cu + l1, cu + l2, sigma * h);
              }
            }
          }
        }
      }
    }

    IntervalForces fr;
    EvalForces(ip, xk, uk, &fr);
    const Quat4 q = Q4(xk + kQ);
    const Vec3 w0 = V3(xk + kW), w1 = V3(x1 + kW);
    const Mat3& I = inertia_;

    // Angular rows, multipliers mu: nonlinear part  -kappa^T R^T tau + kappa^T (w0 x I w0),  kappa = dt I^-1 mu.
    const Vec3 mu_w = V3(mult + row + kW);
    const Vec3 kappa = dt * inertia_inv_ * mu_w;
    const Mat3 hww = -detail::Skew(kappa) * I + I * detail::Skew(kappa);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b <= a; ++b) s.Add(ck + kW + a, ck + kW + b, hww(a, b));
    std::array<Mat3, 4> dR;
    std::array<Vec3, 4> nu_c;  // dR_c kappa
    for (int c = 0; c < 4; ++c) {
      dR[static_cast<std::size_t>(c)] = detail::RotHomDeriv(q, c);
      nu_c[static_cast<std::size_t>(c)] = dR[static_cast<std::size_t>(c)] * kappa;
    }
    for (int c = 0; c < 4; ++c) {
      for (int d = 0; d <= c; ++d) {
        // S = tau^T R(q) kappa ; d2S/dq_c dq_d = tau^T dR_c(e_d) kappa
        const double h = fr.tau.dot(detail::RotHomDeriv(UnitQuat(d), c) * kappa);
        s.Add(ck + kQ + c, ck + kQ + d, -h);
      }
    }
    for (int c = 0; c < 4; ++c) {
      const Vec3& nu = nu_c[static_cast<std::size_t>(c)];
      const Vec3 hr = nu.cross(fr.f_tot);  // d/dr_a of nu . tau = (nu x F)_a
      for (int a = 0; a < 3; ++a) s.Add(ck + kQ + c, ck + kR + a, -hr[a]);
      for (int i = 0; i < kFeet; ++i) {
        const Vec3 hp = nu.cross(fr.f_foot[i]);
        for (int a = 0; a < 3; ++a) s.Add(ck + kQ + c, ck + kP + 3 * i + a, hp[a]);
        for (int j = 0; j < kPts; ++j) {
          for (int r = 0; r < kRays; ++r) {
            const Vec3 e = ip.ray_W[static_cast<std::size_t>(i)].col(r);
            s.Add(ck + kQ + c, cu + Lam(i, j, r), -nu.dot(fr.arm[i][j].cross(e)));
          }
        }
      }
    }
    const Vec3 nu = detail::RotHom(q) * kappa;
    for (int i = 0; i < kFeet; ++i) {
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          const Vec3 exn = ip.ray_W[static_cast<std::size_t>(i)].col(r).cross(nu);
          const int col = cu + Lam(i, j, r);
          for (int a = 0; a < 3; ++a) {
            s.Add(col, ck + kR + a, exn[a]);
            s.Add(col, ck + kP + 3 * i + a, -exn[a]);
          }
        }
      }
    }

    // Quaternion rows, multipliers eta: nonlinear part -eta . (q (x) h(u)), u = dt/4 (w0 + w1).
    const Quat4 eta = Q4(mult + row + kQ);
    detail::Increment inc;
    detail::EvalIncrement(0.25 * dt * (w0 + w1), true, &inc);
    const double c1f = 0.25 * dt;
    for (int c = 0; c < 4; ++c) {
      for (int a = 0; a < 3; ++a) {
        const double h = -c1f * eta.dot(detail::QuatMul(UnitQuat(c), inc.dh.col(a)));
        s.Add(ck + kW + a, ck + kQ + c, h);
        s.Add(c1 + kW + a, ck + kQ + c, h);
      }
    }
    Mat3 hbar = Mat3::Zero();  // eta . (q (x) d2h/du du)
    const Quat4 ltq = [&] {
      // (L(q)^T eta)_c = eta . (q (x) e_c)
      Quat4 v;
      for (int c = 0; c < 4; ++c) v[c] = eta.dot(detail::QuatMul(q, UnitQuat(c)));
      return v;
    }();
    for (int c = 0; c < 4; ++c) hbar += ltq[c] * inc.d2h[static_cast<std::size_t>(c)];
    hbar *= -c1f * c1f;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b <= a; ++b) {
        s.Add(ck + kW + a, ck + kW + b, hbar(a, b));
        s.Add(c1 + kW + a, c1 + kW + b, hbar(a, b));
      }
      for (int b = 0; b < 3; ++b) s.Add(c1 + kW + a, ck + kW + b, hbar(a, b));
    }
  }
}

void SrbdProblem::JacobianStructure(int* rows, int* cols) const noexcept {
  std::copy(jac_rows_.begin(), jac_rows_.end(), rows);
  std::copy(jac_cols_.begin(), jac_cols_.end(), cols);
}

void SrbdProblem::JacobianValues(const double* x, double* values) const noexcept {
  std::fill(values, values + jac_rows_.size(), 0.0);
  ValueSink s{jac_slot_.data(), values};
  EmitJacobian(x, s);
}

void SrbdProblem::HessianStructure(int* rows, int* cols) const noexcept {
  std::copy(hess_rows_.begin(), hess_rows_.end(), rows);
  std::copy(hess_cols_.begin(), hess_cols_.end(), cols);
}

void SrbdProblem::HessianValues(const double* x, double obj_factor, const double* mult,
                                double* values) const noexcept {
  std::fill(values, values + hess_rows_.size(), 0.0);
  ValueSink s{hess_slot_.data(), values};
  EmitHessian(x, obj_factor, mult, s);
}

core::Vec3 SrbdProblem::PointForce(const double* x, int k, int foot, int point) const noexcept {
  const Eigen::Map<const Eigen::Vector4d> lam(x + U(k) + Lam(foot, point, 0));
  return params_.interval[static_cast<std::size_t>(k)].ray_W[static_cast<std::size_t>(foot)] * lam;
}

}  // namespace strider::mpc
