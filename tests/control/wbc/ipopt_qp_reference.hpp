// SPDX-License-Identifier: MIT
// Reference solutions of dense QPs by Ipopt (interior point, tight tolerances): the oracle of the QP solver tests.
#pragma once

#include <Eigen/Core>

#include "tests/control/wbc/qp_test_problems.hpp"

namespace strider::wbc::test {

struct IpoptResult {
  bool solved = false;      ///< Solve_Succeeded or Solved_To_Acceptable_Level
  bool infeasible = false;  ///< Ipopt reported the problem locally infeasible
  int status = 0;           ///< Ipopt::ApplicationReturnStatus
  int iterations = 0;
  Eigen::VectorXd x;
  Eigen::VectorXd y_eq;  ///< same sign convention as QpSolution (H x + g + A^T y + y_bound = 0)
  Eigen::VectorXd y_in;
  Eigen::VectorXd y_bound;
  double objective = 0.0;
};

/// Solves `qp` with Ipopt, tol = `tol` (also the constraint, dual and complementarity tolerances), no bound
/// relaxation, exact constant derivatives.
IpoptResult SolveWithIpopt(const DenseQp& qp, double tol = 1e-10);

}  // namespace strider::wbc::test
