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

constexpr int kFeet = core::kNumFeet;
constexpr int kPts = core::kMpcPointsPerFoot;

// Pattern pass of the fixed body part: records (row, col) in emission order; for the Hessian the lower triangle.
struct PatternSink {
  std::vector<std::pair<int, int>>* out;
  bool lower;
  void Add(int i, int j, double /*v*/) {
    if (lower && j > i) std::swap(i, j);
    out->emplace_back(i, j);
  }
};

// Pattern pass of the schedule-dependent part into preallocated arrays (entries unique by construction).
struct FixedPatternSink {
  int* rows;
  int* cols;
  int capacity;
  bool lower;
  int n = 0;
  void Add(int i, int j, double /*v*/) {
    if (lower && j > i) std::swap(i, j);
    if (n < capacity) {
      rows[n] = i;
      cols[n] = j;
    }
    ++n;
  }
};

// Value pass: emission e goes to values[slot[e]] (summing duplicates) or, without a map, to values[e].
struct ValueSink {
  const int* slot;
  double* values;
  int n = 0;
  void Add(int /*i*/, int /*j*/, double v) {
    if (slot != nullptr) {
      values[slot[n++]] += v;
    } else {
      values[n++] = v;
    }
  }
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
inline std::size_t Z(int i) { return static_cast<std::size_t>(i); }

// Forces, arms and torque of one interval (shared by residuals, Jacobian and Hessian).
struct IntervalForces {
  Vec3 f[kFeet][kPts];    // W_ij
  Vec3 arm[kFeet][kPts];  // F_s(i) + D_ij - r (the foothold term is absent for a swinging foot: its force is 0)
  Vec3 f_foot[kFeet];
  Vec3 f_tot;
  Vec3 tau;  // about the CoM, W
};

void EvalForces(const SrbdProblem::IntervalParams& ip, const double* x, int k, IntervalForces* out) {
  const double* xk = x + SrbdProblem::X(k);
  const double* uk = x + SrbdProblem::U(k);
  const Vec3 r = V3(xk + SrbdProblem::kR);
  out->f_tot.setZero();
  out->tau.setZero();
  for (int i = 0; i < kFeet; ++i) {
    const int s = ip.slot[Z(i)];
    const Vec3 p = (ip.stance[Z(i)] && s >= 0) ? V3(x + SrbdProblem::F(s)) : Vec3::Zero();
    out->f_foot[i].setZero();
    for (int j = 0; j < kPts; ++j) {
      const Eigen::Map<const Eigen::Vector4d> lam(uk + SrbdProblem::Lam(i, j, 0));
      out->f[i][j] = ip.ray_W[Z(i)] * lam;
      out->arm[i][j] = p + ip.offset_W[Z(i)][Z(j)] - r;
      out->f_foot[i] += out->f[i][j];
      out->tau += out->arm[i][j].cross(out->f[i][j]);
    }
    out->f_tot += out->f_foot[i];
  }
}

bool HasSlot(const SrbdProblem::IntervalParams& ip, int i) { return ip.stance[Z(i)] && ip.slot[Z(i)] >= 0; }

// The four edge rays (mu, mu, 1), (mu, -mu, 1), (-mu, mu, 1), (-mu, -mu, 1) of one point span R^3 with a 1-D null
// space n = (1, -1, -1, 1): n . lambda changes no force. Its weight is the only part of lambda the force costs do not
// see, so the regularisation acts on it alone (a plain sum lambda^2 would penalise horizontal forces ~4x more than
// vertical ones and bias the solution).
constexpr std::array<double, 4> kNullRay = {1.0, -1.0, -1.0, 1.0};
inline double NullRay(const double* lam4) { return lam4[0] - lam4[1] - lam4[2] + lam4[3]; }

}  // namespace

void SrbdProblem::Init(const MpcConfig& config) {
  cfg_ = config;
  params_ = Params{};
  // The body pattern does not depend on values or schedule (emission never branches on them).
  std::vector<double> x(kNumVars, 0.0), mult(kNumRows, 0.0);
  for (int k = 0; k <= kN; ++k) x[Z(X(k) + kQ + 3)] = 1.0;
  std::vector<std::pair<int, int>> emitted;
  PatternSink js{&emitted, false};
  EmitBodyJacobian(x.data(), js);
  Compress(emitted, &jac_rows_, &jac_cols_, &jac_slot_);
  emitted.clear();
  PatternSink hs{&emitted, true};
  EmitBodyHessian(x.data(), 1.0, mult.data(), hs);
  Compress(emitted, &hess_rows_, &hess_cols_, &hess_slot_);
  // Foothold entries: per stance (interval, foot) 3x3 Jacobian and 3 x kLamPerFoot Hessian; 3 diagonal per slot.
  const int jac_cap = kN * kFeet * 9;
  const int hess_cap = kN * kFeet * 3 * kLamPerFoot + 3 * kSlots;
  jac_slot_rows_.assign(Z(jac_cap), 0);
  jac_slot_cols_.assign(Z(jac_cap), 0);
  hess_slot_rows_.assign(Z(hess_cap), 0);
  hess_slot_cols_.assign(Z(hess_cap), 0);
  Prepare();
}

void SrbdProblem::Prepare() noexcept {
  static const std::array<double, kNumVars> kZeroX = [] {
    std::array<double, kNumVars> z{};
    return z;
  }();
  static const std::array<double, kNumRows> kZeroMult{};
  FixedPatternSink js{jac_slot_rows_.data(), jac_slot_cols_.data(), static_cast<int>(jac_slot_rows_.size()), false};
  EmitSlotJacobian(kZeroX.data(), js);
  jac_slot_n_ = std::min(js.n, js.capacity);
  FixedPatternSink hs{hess_slot_rows_.data(), hess_slot_cols_.data(), static_cast<int>(hess_slot_rows_.size()), true};
  EmitSlotHessian(kZeroX.data(), 1.0, kZeroMult.data(), hs);
  hess_slot_n_ = std::min(hs.n, hs.capacity);
}

void SrbdProblem::Bounds(double* x_l, double* x_u) const noexcept {
  constexpr double kInf = 1e20;
  for (int v = 0; v < kNumVars; ++v) {
    x_l[v] = -kInf;
    x_u[v] = kInf;
  }
  for (int c = 0; c < kNx; ++c) x_l[X(0) + c] = x_u[X(0) + c] = params_.x0[Z(c)];
  for (int k = 0; k < kN; ++k) {
    const IntervalParams& ip = params_.interval[Z(k)];
    for (int i = 0; i < kFeet; ++i) {
      for (int l = 0; l < kLamPerFoot; ++l) {
        const int v = U(k) + kLamPerFoot * i + l;
        x_l[v] = 0.0;                           // eq. 17: inside the pyramid
        x_u[v] = ip.stance[Z(i)] ? kInf : 0.0;  // eq. 18: no force while swinging
      }
    }
  }
  for (int s = 0; s < kSlots; ++s) {
    const SlotParams& sp = params_.slot[Z(s)];
    if (sp.used && !sp.fixed) {
      if (sp.box > 0.0) {
        for (int a = 0; a < 2; ++a) {
          x_l[F(s) + a] = sp.ref[a] - sp.box;
          x_u[F(s) + a] = sp.ref[a] + sp.box;
        }
      }
      continue;
    }
    for (int a = 0; a < 3; ++a) x_l[F(s) + a] = x_u[F(s) + a] = sp.used ? sp.value[a] : 0.0;
  }
}

double SrbdProblem::Objective(const double* x) const noexcept {
  const MpcWeights& w = cfg_.weights;
  const Vec3 g(0, 0, -cfg_.gravity);
  double f = 0.0;
  for (int k = 1; k <= kN; ++k) {
    const double* xk = x + X(k);
    const NodeParams& np = params_.node[Z(k)];
    const double ez = xk[kR + 2] - np.com_z_ref;
    const double ex = xk[kR + 0] - np.com_xy_ref.x();
    const double ey = xk[kR + 1] - np.com_xy_ref.y();
    f += w.com_height * ez * ez + w.com_xy * (ex * ex + ey * ey);
    const Eigen::Vector4d eq = Q4(xk + kQ) - np.quat_ref;
    f += TiltWeight(w, params_.open_floor) * (eq[0] * eq[0] + eq[1] * eq[1]) +
         w.orientation * (eq[2] * eq[2] + eq[3] * eq[3]);
    f += w.ang_vel * V3(xk + kW).squaredNorm();
  }
  for (int k = 0; k < kN; ++k) {
    IntervalForces fr;
    EvalForces(params_.interval[Z(k)], x, k, &fr);
    f += w.com_acc * (fr.f_tot / cfg_.mass + g).squaredNorm();
    for (int i = 0; i < kFeet; ++i)
      for (int j = 0; j < kPts; ++j) f += w.force * fr.f[i][j].squaredNorm();
    const double* uk = x + U(k);
    for (int i = 0; i < kFeet; ++i)
      for (int j = 0; j < kPts; ++j) {
        const double nl = NullRay(uk + Lam(i, j, 0));
        f += w.ray_reg * nl * nl;
      }
  }
  for (int s = 0; s < kSlots; ++s) {
    const SlotParams& sp = params_.slot[Z(s)];
    if (!sp.used) continue;
    // eq. 15 at every stance node of the contact, both points: c_ij - c_ij,ref = F_s - p_ref for j = 1, 2.
    const Vec3 e = V3(x + F(s)) - sp.ref;
    f += sp.nodes * kPts * (w.foot_xy * (e.x() * e.x() + e.y() * e.y()) + w.foot_z * e.z() * e.z());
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
    const NodeParams& np = params_.node[Z(k)];
    gk[kR + 0] += 2 * w.com_xy * (xk[kR + 0] - np.com_xy_ref.x());
    gk[kR + 1] += 2 * w.com_xy * (xk[kR + 1] - np.com_xy_ref.y());
    gk[kR + 2] += 2 * w.com_height * (xk[kR + 2] - np.com_z_ref);
    for (int c = 0; c < 4; ++c) gk[kQ + c] += 2 * QuatWeight(w, c, params_.open_floor) * (xk[kQ + c] - np.quat_ref[c]);
    for (int a = 0; a < 3; ++a) gk[kW + a] += 2 * w.ang_vel * xk[kW + a];
  }
  for (int k = 0; k < kN; ++k) {
    const double* uk = x + U(k);
    double* gu = grad + U(k);
    const IntervalParams& ip = params_.interval[Z(k)];
    IntervalForces fr;
    EvalForces(ip, x, k, &fr);
    const Vec3 rdd = fr.f_tot / cfg_.mass + g;
    for (int i = 0; i < kFeet; ++i) {
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          const Vec3 e = ip.ray_W[Z(i)].col(r);
          const int l = Lam(i, j, r);
          gu[l] += 2 * w.com_acc * e.dot(rdd) / cfg_.mass + 2 * w.force * e.dot(fr.f[i][j]) +
                   2 * w.ray_reg * NullRay(uk + Lam(i, j, 0)) * kNullRay[Z(r)];
        }
      }
    }
  }
  for (int s = 0; s < kSlots; ++s) {
    const SlotParams& sp = params_.slot[Z(s)];
    if (!sp.used) continue;
    const Vec3 e = V3(x + F(s)) - sp.ref;
    grad[F(s) + 0] += 2 * sp.nodes * kPts * w.foot_xy * e.x();
    grad[F(s) + 1] += 2 * sp.nodes * kPts * w.foot_xy * e.y();
    grad[F(s) + 2] += 2 * sp.nodes * kPts * w.foot_z * e.z();
  }
}

void SrbdProblem::Constraints(const double* x, double* gout) const noexcept {
  const double dt = cfg_.dt;
  const Vec3 g(0, 0, -cfg_.gravity);
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* x1 = x + X(k + 1);
    double* c = gout + kNx * k;
    const IntervalParams& ip = params_.interval[Z(k)];
    IntervalForces fr;
    EvalForces(ip, x, k, &fr);
    const Vec3 rdd = fr.f_tot / cfg_.mass + g;
    const Vec3 v = V3(xk + kV);
    const Vec3 cr = V3(x1 + kR) - V3(xk + kR) - dt * v - 0.5 * dt * dt * rdd;
    const Vec3 cv = V3(x1 + kV) - v - dt * rdd;
    const Vec3 w0 = V3(xk + kW), w1 = V3(x1 + kW);
    detail::Increment inc;
    detail::EvalIncrement(0.25 * dt * (w0 + w1), false, &inc);
    const Quat4 cq = Q4(x1 + kQ) - detail::QuatMul(inc.h, Q4(xk + kQ));
    const Vec3 cw = w1 - w0 - dt * ip.inertia_W_inv * (fr.tau - w0.cross(ip.inertia_W * w0));
    for (int a = 0; a < 3; ++a) {
      c[kR + a] = cr[a];
      c[kV + a] = cv[a];
      c[kW + a] = cw[a];
    }
    for (int q = 0; q < 4; ++q) c[kQ + q] = cq[q];
  }
}

template <class Sink>
void SrbdProblem::EmitBodyJacobian(const double* x, Sink& s) const {
  const double dt = cfg_.dt;
  const double m = cfg_.mass;
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* x1 = x + X(k + 1);
    const int row = kNx * k, ck = X(k), cu = U(k), c1 = X(k + 1);
    const IntervalParams& ip = params_.interval[Z(k)];
    IntervalForces fr;
    EvalForces(ip, x, k, &fr);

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
            const double e = ip.ray_W[Z(i)](a, r) / m;
            s.Add(row + kR + a, col, -0.5 * dt * dt * e);
            s.Add(row + kV + a, col, -dt * e);
          }
        }
      }
    }

    // Quaternion rows: q1 - h(u) (x) q, u = dt/4 (w0 + w1), w in W (left multiplication).
    const Quat4 q = Q4(xk + kQ);
    const Vec3 w0 = V3(xk + kW), w1 = V3(x1 + kW);
    detail::Increment inc;
    detail::EvalIncrement(0.25 * dt * (w0 + w1), false, &inc);
    for (int c = 0; c < 4; ++c) s.Add(row + kQ + c, c1 + kQ + c, 1.0);
    for (int d = 0; d < 4; ++d) {
      const Quat4 col = detail::QuatMul(inc.h, UnitQuat(d));
      for (int c = 0; c < 4; ++c) s.Add(row + kQ + c, ck + kQ + d, -col[c]);
    }
    for (int a = 0; a < 3; ++a) {
      const Quat4 col = -0.25 * dt * detail::QuatMul(inc.dh.col(a), q);
      for (int c = 0; c < 4; ++c) {
        s.Add(row + kQ + c, ck + kW + a, col[c]);
        s.Add(row + kQ + c, c1 + kW + a, col[c]);
      }
    }

    // Angular rows: w1 - w0 - dt I^-1 (tau - w0 x I w0).
    const Mat3& I = ip.inertia_W;
    const Mat3 G = -dt * ip.inertia_W_inv;
    const Mat3 dw0 = -Mat3::Identity() - G * (detail::Skew(w0) * I - detail::Skew(I * w0));
    for (int a = 0; a < 3; ++a) {
      s.Add(row + kW + a, c1 + kW + a, 1.0);
      for (int b = 0; b < 3; ++b) s.Add(row + kW + a, ck + kW + b, dw0(a, b));
    }
    const Mat3 dr = G * detail::Skew(fr.f_tot);  // d tau / d r = [F]x
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s.Add(row + kW + a, ck + kR + b, dr(a, b));
    for (int i = 0; i < kFeet; ++i) {
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          const Vec3 col = G * fr.arm[i][j].cross(ip.ray_W[Z(i)].col(r));
          for (int a = 0; a < 3; ++a) s.Add(row + kW + a, cu + Lam(i, j, r), col[a]);
        }
      }
    }
  }
}

template <class Sink>
void SrbdProblem::EmitSlotJacobian(const double* x, Sink& s) const {
  const double dt = cfg_.dt;
  for (int k = 0; k < kN; ++k) {
    const IntervalParams& ip = params_.interval[Z(k)];
    IntervalForces fr;
    EvalForces(ip, x, k, &fr);
    const Mat3 G = -dt * ip.inertia_W_inv;
    for (int i = 0; i < kFeet; ++i) {
      if (!HasSlot(ip, i)) continue;
      const Mat3 dp = -G * detail::Skew(fr.f_foot[i]);  // d tau / d F = -[F_i]x
      const int col = F(ip.slot[Z(i)]);
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) s.Add(kNx * k + kW + a, col + b, dp(a, b));
    }
  }
}

template <class Sink>
void SrbdProblem::EmitBodyHessian(const double* x, double sigma, const double* mult, Sink& s) const {
  const MpcWeights& w = cfg_.weights;
  const double dt = cfg_.dt;
  const double m = cfg_.mass;
  // Objective, node terms (nodes 1..N; diagonal).
  for (int k = 1; k <= kN; ++k) {
    const int ck = X(k);
    s.Add(ck + kR + 0, ck + kR + 0, 2 * sigma * w.com_xy);
    s.Add(ck + kR + 1, ck + kR + 1, 2 * sigma * w.com_xy);
    s.Add(ck + kR + 2, ck + kR + 2, 2 * sigma * w.com_height);
    for (int c = 0; c < 4; ++c) s.Add(ck + kQ + c, ck + kQ + c, 2 * sigma * QuatWeight(w, c, params_.open_floor));
    for (int a = 0; a < 3; ++a) s.Add(ck + kW + a, ck + kW + a, 2 * sigma * w.ang_vel);
  }
  for (int k = 0; k < kN; ++k) {
    const double* xk = x + X(k);
    const double* x1 = x + X(k + 1);
    const int row = kNx * k, ck = X(k), cu = U(k), c1 = X(k + 1);
    const IntervalParams& ip = params_.interval[Z(k)];

    // Objective, input terms: the dense ray block of eq. 16 (r_ddot and W regularisation) + ray regularisation.
    for (int i1 = 0; i1 < kFeet; ++i1) {
      for (int j1 = 0; j1 < kPts; ++j1) {
        for (int r1 = 0; r1 < kRays; ++r1) {
          const int l1 = Lam(i1, j1, r1);
          const Vec3 e1 = ip.ray_W[Z(i1)].col(r1);
          for (int i2 = 0; i2 < kFeet; ++i2) {
            for (int j2 = 0; j2 < kPts; ++j2) {
              for (int r2 = 0; r2 < kRays; ++r2) {
                const int l2 = Lam(i2, j2, r2);
                if (l2 > l1) continue;
                const Vec3 e2 = ip.ray_W[Z(i2)].col(r2);
                double h = 2 * w.com_acc * e1.dot(e2) / (m * m);
                if (i1 == i2 && j1 == j2)
                  h += 2 * w.force * e1.dot(e2) + 2 * w.ray_reg * kNullRay[Z(r1)] * kNullRay[Z(r2)];
                s.Add(cu + l1, cu + l2, sigma * h);
              }
            }
          }
        }
      }
    }

    const Quat4 q = Q4(xk + kQ);
    const Vec3 w0 = V3(xk + kW), w1 = V3(x1 + kW);
    const Mat3& I = ip.inertia_W;

    // Angular rows, multipliers mu: nonlinear part -kappa . tau + kappa . (w0 x I w0), kappa = dt I^-1 mu.
    const Vec3 kappa = dt * ip.inertia_W_inv * V3(mult + row + kW);
    const Mat3 hww = -detail::Skew(kappa) * I + I * detail::Skew(kappa);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b <= a; ++b) s.Add(ck + kW + a, ck + kW + b, hww(a, b));
    for (int i = 0; i < kFeet; ++i) {
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          // d2(kappa . tau)/dr_a dlambda = -(E x kappa)_a ; the Lagrangian carries -kappa . tau.
          const Vec3 exk = ip.ray_W[Z(i)].col(r).cross(kappa);
          const int col = cu + Lam(i, j, r);
          for (int a = 0; a < 3; ++a) s.Add(col, ck + kR + a, exk[a]);
        }
      }
    }

    // Quaternion rows, multipliers eta: nonlinear part -eta . (h(u) (x) q), u = dt/4 (w0 + w1).
    const Quat4 eta = Q4(mult + row + kQ);
    detail::Increment inc;
    detail::EvalIncrement(0.25 * dt * (w0 + w1), true, &inc);
    const double c1f = 0.25 * dt;
    for (int c = 0; c < 4; ++c) {
      for (int a = 0; a < 3; ++a) {
        const double h = -c1f * eta.dot(detail::QuatMul(inc.dh.col(a), UnitQuat(c)));
        s.Add(ck + kW + a, ck + kQ + c, h);
        s.Add(c1 + kW + a, ck + kQ + c, h);
      }
    }
    Mat3 hbar = Mat3::Zero();  // eta . (d2h/du du (x) q)
    for (int c = 0; c < 4; ++c) hbar += eta.dot(detail::QuatMul(UnitQuat(c), q)) * inc.d2h[Z(c)];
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

template <class Sink>
void SrbdProblem::EmitSlotHessian(const double* /*x*/, double sigma, const double* mult, Sink& s) const {
  const MpcWeights& w = cfg_.weights;
  const double dt = cfg_.dt;
  for (int k = 0; k < kN; ++k) {
    const IntervalParams& ip = params_.interval[Z(k)];
    const Vec3 kappa = dt * ip.inertia_W_inv * V3(mult + kNx * k + kW);
    for (int i = 0; i < kFeet; ++i) {
      if (!HasSlot(ip, i)) continue;
      const int col = F(ip.slot[Z(i)]);
      for (int j = 0; j < kPts; ++j) {
        for (int r = 0; r < kRays; ++r) {
          const Vec3 exk = ip.ray_W[Z(i)].col(r).cross(kappa);
          for (int a = 0; a < 3; ++a) s.Add(U(k) + Lam(i, j, r), col + a, -exk[a]);
        }
      }
    }
  }
  for (int sl = 0; sl < kSlots; ++sl) {
    const SlotParams& sp = params_.slot[Z(sl)];
    if (!sp.used) continue;
    const double wn = 2 * sigma * sp.nodes * kPts;
    s.Add(F(sl) + 0, F(sl) + 0, wn * w.foot_xy);
    s.Add(F(sl) + 1, F(sl) + 1, wn * w.foot_xy);
    s.Add(F(sl) + 2, F(sl) + 2, wn * w.foot_z);
  }
}

void SrbdProblem::JacobianStructure(int* rows, int* cols) const noexcept {
  const auto nb = static_cast<std::ptrdiff_t>(jac_rows_.size());
  std::copy(jac_rows_.begin(), jac_rows_.end(), rows);
  std::copy(jac_cols_.begin(), jac_cols_.end(), cols);
  std::copy(jac_slot_rows_.begin(), jac_slot_rows_.begin() + jac_slot_n_, rows + nb);
  std::copy(jac_slot_cols_.begin(), jac_slot_cols_.begin() + jac_slot_n_, cols + nb);
}

void SrbdProblem::JacobianValues(const double* x, double* values) const noexcept {
  std::fill(values, values + jac_rows_.size(), 0.0);
  ValueSink s{jac_slot_.data(), values};
  EmitBodyJacobian(x, s);
  ValueSink t{nullptr, values + jac_rows_.size()};
  EmitSlotJacobian(x, t);
}

void SrbdProblem::HessianStructure(int* rows, int* cols) const noexcept {
  const auto nb = static_cast<std::ptrdiff_t>(hess_rows_.size());
  std::copy(hess_rows_.begin(), hess_rows_.end(), rows);
  std::copy(hess_cols_.begin(), hess_cols_.end(), cols);
  std::copy(hess_slot_rows_.begin(), hess_slot_rows_.begin() + hess_slot_n_, rows + nb);
  std::copy(hess_slot_cols_.begin(), hess_slot_cols_.begin() + hess_slot_n_, cols + nb);
}

void SrbdProblem::HessianValues(const double* x, double obj_factor, const double* mult, double* values) const noexcept {
  std::fill(values, values + hess_rows_.size(), 0.0);
  ValueSink s{hess_slot_.data(), values};
  EmitBodyHessian(x, obj_factor, mult, s);
  ValueSink t{nullptr, values + hess_rows_.size()};
  EmitSlotHessian(x, obj_factor, mult, t);
}

core::Vec3 SrbdProblem::PointForce(const double* x, int k, int foot, int point) const noexcept {
  const Eigen::Map<const Eigen::Vector4d> lam(x + U(k) + Lam(foot, point, 0));
  return params_.interval[Z(k)].ray_W[Z(foot)] * lam;
}

}  // namespace strider::mpc
