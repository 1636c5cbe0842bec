// SPDX-License-Identifier: MIT
// The footstep problem of a FootstepOptimiser solve rebuilt in Ceres with the same residual blocks (analytic cost
// functors over footstep_terms.hpp): the reference solver of the tests and of BM_FootstepPlanCeres.
#pragma once

#include <ceres/ceres.h>

#include <array>

#include "control/footstep/footstep_optimiser.hpp"
#include "control/footstep/footstep_terms.hpp"

namespace strider::footstep::testing {

/// Writes a 2 x 2 Jacobian block row-major, as Ceres expects.
inline void WriteBlock(const Mat2& m, double* out) {
  out[0] = m(0, 0);
  out[1] = m(0, 1);
  out[2] = m(1, 0);
  out[3] = m(1, 1);
}

/// Prior (2 rows) on one contact.
class CeresPrior final : public ceres::SizedCostFunction<2, 2> {
 public:
  CeresPrior(const FootstepConfig& c, const ContactGeom& g) : c_(c), g_(g) {}
  bool Evaluate(double const* const* p, double* e, double** J) const override {
    Mat2 Jp;
    const Vec2 r = PriorResidual(c_, g_, Vec2(p[0][0], p[0][1]), &Jp);
    e[0] = r.x();
    e[1] = r.y();
    if (J != nullptr && J[0] != nullptr) WriteBlock(Jp, J[0]);
    return true;
  }

 private:
  const FootstepConfig& c_;
  ContactGeom g_;
};

/// Relative distance (eq. 4-5, 2 rows) of the pair (j-1, j); parameters: p_{j-1}, p_j.
class CeresRelativeDistance final : public ceres::SizedCostFunction<2, 2, 2> {
 public:
  CeresRelativeDistance(const FootstepConfig& c, const ContactGeom& prev) : c_(c), g_(prev) {}
  bool Evaluate(double const* const* p, double* e, double** J) const override {
    Mat2 Jp, Jn;
    const Vec2 r = RelativeDistanceResidual(c_, g_, Vec2(p[0][0], p[0][1]), Vec2(p[1][0], p[1][1]), &Jp, &Jn);
    e[0] = r.x();
    e[1] = r.y();
    if (J != nullptr && J[0] != nullptr) WriteBlock(Jp, J[0]);
    if (J != nullptr && J[1] != nullptr) WriteBlock(Jn, J[1]);
    return true;
  }

 private:
  const FootstepConfig& c_;
  ContactGeom g_;
};

/// Collision (eq. 6, 1 row) of one primitive of step j against one obstacle; parameters: p_j, p_{j-1}, p_{j-2}.
class CeresCollision final : public ceres::SizedCostFunction<1, 2, 2, 2> {
 public:
  CeresCollision(const FootstepConfig& c, Primitive k, const ContactGeom& gj, const ContactGeom& g1,
                 const ContactGeom& g2, const ObstacleFootprint& f)
      : c_(c), k_(k), gj_(gj), g1_(g1), g2_(g2), f_(f) {}
  bool Evaluate(double const* const* p, double* e, double** J) const override {
    Vec2 J0, J1, J2;
    e[0] = CollisionResidual(k_, c_, gj_, g1_, g2_, Vec2(p[0][0], p[0][1]), Vec2(p[1][0], p[1][1]),
                             Vec2(p[2][0], p[2][1]), f_, &J0, &J1, &J2);
    const Vec2* Js[3] = {&J0, &J1, &J2};
    for (int b = 0; b < 3; ++b) {
      if (J != nullptr && J[b] != nullptr) {
        J[b][0] = Js[b]->x();
        J[b][1] = Js[b]->y();
      }
    }
    return true;
  }

 private:
  const FootstepConfig& c_;
  Primitive k_;
  ContactGeom gj_, g1_, g2_;
  ObstacleFootprint f_;
};

/// Ceres options equivalent to the optimiser's stopping rule (LM, same tolerances, iterations and initial radius;
/// dense normal Cholesky, one thread).
inline ceres::Solver::Options CeresOptionsFor(const FootstepConfig& c) {
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  o.max_num_iterations = c.max_iterations;
  o.function_tolerance = c.function_tolerance;
  o.gradient_tolerance = c.gradient_tolerance;
  o.parameter_tolerance = c.parameter_tolerance;
  o.initial_trust_region_radius = c.initial_trust_radius;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

/// The problem of `opt`'s last Solve as a ceres::Problem, built once (parameter blocks, residual blocks, the
/// fixed contacts held constant); Solve() may be called again and again from positions set by SetPositions(), as a
/// benchmark's timed loop does. `opt` must outlive it and not solve another problem meanwhile (the cost functors
/// refer to its config). Not copyable or movable (Ceres holds pointers into x_).
template <class Optimiser>
class CeresReferenceProblem {
 public:
  static constexpr int kMC = Optimiser::kMaxContacts;
  using Positions = std::array<Vec2, kMC>;

  explicit CeresReferenceProblem(const Optimiser& opt) : n_(opt.num_contacts()), ff_(opt.first_free()) {
    const FootstepConfig& c = opt.config();
    for (int j = 0; j < n_; ++j) {
      const Vec2 p = opt.initial_guess(j);
      x_[Idx(j)] = {p.x(), p.y()};
      problem_.AddParameterBlock(x_[Idx(j)].data(), 2);
      if (j < ff_) problem_.SetParameterBlockConstant(x_[Idx(j)].data());
    }
    for (int j = ff_; j < n_; ++j) {
      double* pj = x_[Idx(j)].data();
      double* p1 = x_[Idx(j - 1)].data();
      double* p2 = x_[Idx(j - 2)].data();
      problem_.AddResidualBlock(new CeresPrior(c, opt.contact_geom(j)), nullptr, pj);
      problem_.AddResidualBlock(new CeresRelativeDistance(c, opt.contact_geom(j - 1)), nullptr, p1, pj);
      for (int o = 0; o < opt.num_obstacles(); ++o)
        for (int k = 0; k < NumPrimitives(c); ++k)
          problem_.AddResidualBlock(new CeresCollision(c, static_cast<Primitive>(k), opt.contact_geom(j),
                                                       opt.contact_geom(j - 1), opt.contact_geom(j - 2),
                                                       opt.footprint(j, o)),
                                    nullptr, pj, p1, p2);
    }
  }
  CeresReferenceProblem(const CeresReferenceProblem&) = delete;
  CeresReferenceProblem& operator=(const CeresReferenceProblem&) = delete;

  /// Sets the free contacts' positions (the fixed ones keep theirs). Allocation-free.
  template <class P>
  void SetPositions(const P& p) {
    for (int j = ff_; j < n_; ++j) x_[Idx(j)] = {p[Idx(j)].x(), p[Idx(j)].y()};
  }
  /// Current positions of all contacts (after Solve: Ceres' solution).
  template <class P>
  void GetPositions(P* p) const {
    for (int j = 0; j < n_; ++j) (*p)[Idx(j)] = Vec2(x_[Idx(j)][0], x_[Idx(j)][1]);
  }
  void Solve(const ceres::Solver::Options& options, ceres::Solver::Summary* summary) {
    ceres::Solve(options, &problem_, summary);
  }
  ceres::Problem& problem() { return problem_; }

 private:
  static constexpr std::size_t Idx(int i) { return static_cast<std::size_t>(i); }
  int n_, ff_;
  std::array<std::array<double, 2>, kMC> x_{};
  ceres::Problem problem_;
};

/// Solves the problem of `opt`'s last Solve with Ceres, starting from positions `p` (all contacts, W; the fixed
/// ones are held constant), and writes the solution back to `p` (the problem is built inside: one-off use).
template <class Optimiser, class Positions>
ceres::Solver::Summary SolveWithCeres(const Optimiser& opt, const ceres::Solver::Options& options, Positions* p) {
  CeresReferenceProblem<Optimiser> problem(opt);
  problem.SetPositions(*p);
  ceres::Solver::Summary summary;
  problem.Solve(options, &summary);
  std::array<Vec2, Optimiser::kMaxContacts> q{};
  problem.GetPositions(&q);
  for (int j = opt.first_free(); j < opt.num_contacts(); ++j)
    (*p)[static_cast<std::size_t>(j)] = q[static_cast<std::size_t>(j)];
  return summary;
}

}  // namespace strider::footstep::testing
