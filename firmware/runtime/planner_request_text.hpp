// SPDX-License-Identifier: MIT
// A footstep-planner request (locomotion::PlannerRequest) as a small YAML document: what strider-sim
// --dump-planner-requests writes and the fixtures of BM_FootstepPlanHard hold (reader: tests/bench/planner_fixture).
// Numbers are written with 17 significant digits (they read back bit for bit); infinities as .inf / -.inf.
//
//   # comment
//   planner_request: 1        # format version
//   id: 412
//   walk_seq: 1
//   t: 4.21
//   solve: {iterations: 14, inner_iterations: 37, modelled_us: 1080, wall_us: 310.2, safe: 1}   # informative
//   nominal:
//     seq: 7
//     swing_height: 0.08
//     count: 12
//     contacts:           # foot (0 left, 1 right), p_WS x y z [m], yaw [rad], t_touchdown, t_liftoff [s]
//       - [0, 0.0, 0.1, 0.0, 0.0, -.inf, 4.4]
//   obstacles:
//     t: 4.2
//     count: 2
//     list:               # id, shape (sphere|cylinder|box), p x y z [m], v x y z [m/s], size x y z [m]
//       - [3, sphere, 1.2, 0.1, 0.3, 0.0, -0.4, 0.0, 0.3, 0.0, 0.0]
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "control/locomotion/planner_client.hpp"

namespace strider::firmware {

/// Informative solve data written beside the request (not read back into the request).
struct PlannerRequestSolveInfo {
  int iterations = 0, inner_iterations = 0;
  double modelled_us = 0.0, wall_us = 0.0;
  bool safe = true;
};

inline std::string PlannerNumberText(double v) {
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  if (std::isnan(v)) return ".nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

inline const char* PlannerShapeText(core::ShapeType s) {
  return s == core::ShapeType::kSphere ? "sphere" : (s == core::ShapeType::kCylinder ? "cylinder" : "box");
}

/// The YAML document of `rq` (one document, no leading "---"). @rt init-only (allocates)
inline std::string PlannerRequestToText(const locomotion::PlannerRequest& rq, const PlannerRequestSolveInfo* info,
                                        const std::string& comment = "") {
  const auto N = PlannerNumberText;
  std::string s;
  if (!comment.empty()) s += "# " + comment + "\n";
  s += "planner_request: 1\n";
  s += "id: " + std::to_string(rq.id) + "\n";
  s += "walk_seq: " + std::to_string(rq.walk_seq) + "\n";
  s += "t: " + N(rq.t) + "\n";
  if (info != nullptr)
    s += "solve: {iterations: " + std::to_string(info->iterations) +
         ", inner_iterations: " + std::to_string(info->inner_iterations) + ", modelled_us: " + N(info->modelled_us) +
         ", wall_us: " + N(info->wall_us) + ", safe: " + (info->safe ? "1" : "0") + "}\n";
  const core::ContactPlan& p = rq.nominal;
  s += "nominal:\n";
  s += "  seq: " + std::to_string(p.seq) + "\n";
  s += "  swing_height: " + N(p.swing_height) + "\n";
  s += "  count: " + std::to_string(p.count) + "\n";
  s += "  contacts:  # foot (0 left, 1 right), p_WS x y z [m], yaw [rad], t_touchdown, t_liftoff [s]\n";
  for (int i = 0; i < p.count && i < core::kMaxContacts; ++i) {
    const core::Contact& c = p.contact[static_cast<std::size_t>(i)];
    s += "    - [" + std::to_string(int{c.foot}) + ", " + N(c.p_WS.x()) + ", " + N(c.p_WS.y()) + ", " +
         N(c.p_WS.z()) + ", " + N(c.yaw) + ", " + N(c.t_touchdown) + ", " + N(c.t_liftoff) + "]\n";
  }
  const core::ObstacleSet& o = rq.obstacles;
  s += "obstacles:\n";
  s += "  t: " + N(o.t) + "\n";
  s += "  count: " + std::to_string(o.count) + "\n";
  s += "  list:  # id, shape, p x y z [m], v x y z [m/s], size x y z [m]\n";
  for (int i = 0; i < o.count && i < core::kMaxObstacles; ++i) {
    const core::ObstacleState& b = o.obstacle[static_cast<std::size_t>(i)];
    s += "    - [" + std::to_string(int{b.id}) + ", " + PlannerShapeText(b.shape) + ", " + N(b.p_WO.x()) + ", " +
         N(b.p_WO.y()) + ", " + N(b.p_WO.z()) + ", " + N(b.v_WO.x()) + ", " + N(b.v_WO.y()) + ", " +
         N(b.v_WO.z()) + ", " + N(b.size.x()) + ", " + N(b.size.y()) + ", " + N(b.size.z()) + "]\n";
  }
  return s;
}

}  // namespace strider::firmware
