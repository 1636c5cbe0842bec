// SPDX-License-Identifier: MIT
// Reader of the whole-body QPs captured from campaign ticks (tests/control/wbc/fixtures/README.md): the problem the
// controller built in one tick, as text (header "strider_wbc_qp 1", then "n m_eq m_in bounds", then H row by row, g,
// A_eq rows, b_eq, A_in rows, lower, upper, x_lower, x_upper; "inf"/"-inf" for unbounded sides). Test-side code.
#pragma once

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/control/wbc/qp_test_problems.hpp"

namespace strider::wbc::test {

/// Loads a captured QP into `qp`; false (and a message in *error) when the file is missing or malformed.
inline bool LoadWbcQpFixture(const std::string& path, DenseQp* qp, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = "cannot open " + path;
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const char* p = text.c_str();
  auto token = [&p](std::string* t) {
    while (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r') ++p;
    const char* b = p;
    while (*p != '\0' && *p != ' ' && *p != '\n' && *p != '\t' && *p != '\r') ++p;
    t->assign(b, p);
    return !t->empty();
  };
  std::string t;
  if (!token(&t) || t != "strider_wbc_qp" || !token(&t) || t != "1") {
    *error = path + ": not a strider_wbc_qp 1 file";
    return false;
  }
  bool ok = true;
  auto number = [&]() {
    std::string s;
    if (!token(&s)) {
      ok = false;
      return 0.0;
    }
    if (s == "inf") return kInf;
    if (s == "-inf") return -kInf;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == nullptr || *end != '\0') ok = false;
    return v;
  };
  const int n = static_cast<int>(number());
  const int m_eq = static_cast<int>(number());
  const int m_in = static_cast<int>(number());
  const bool bounds = number() != 0.0;
  if (!ok || n < 1 || m_eq < 0 || m_in < 0) {
    *error = path + ": bad sizes";
    return false;
  }
  auto matrix = [&](int rows, Eigen::MatrixXd* m) {
    m->resize(rows, n);
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < n; ++j) (*m)(i, j) = number();
  };
  auto vector = [&](int size, Eigen::VectorXd* v) {
    v->resize(size);
    for (int i = 0; i < size; ++i) (*v)[i] = number();
  };
  matrix(n, &qp->H);
  vector(n, &qp->g);
  matrix(m_eq, &qp->A_eq);
  vector(m_eq, &qp->b_eq);
  matrix(m_in, &qp->A_in);
  vector(m_in, &qp->lower);
  vector(m_in, &qp->upper);
  vector(bounds ? n : 0, &qp->x_lower);
  vector(bounds ? n : 0, &qp->x_upper);
  std::string rest;
  if (!ok || token(&rest)) {
    *error = path + ": truncated or trailing data";
    return false;
  }
  qp->duplicate_of.assign(static_cast<std::size_t>(m_in), -1);
  qp->name = path;
  return true;
}

}  // namespace strider::wbc::test
