// SPDX-License-Identifier: MIT
// Controller parameter overrides (--config): values land in the parameters, everything else keeps its default, and
// bad input (unknown keys, out-of-range values, inconsistent bounds) is an error naming the field.
#include "firmware/loaders/params.hpp"

#include <gtest/gtest.h>

#include <string>

#include "control/core/status.hpp"
#include "tests/support/draco3_model.hpp"

namespace strider::firmware {
namespace {

std::string ErrorOf(const std::string& yaml) {
  ControllerParams p = DefaultParams(test::Draco3());
  try {
    ApplyParamsYaml(yaml, "p.yaml", &p);
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ParamsTest, OverridesApplyAndTheRestKeepsItsDefault) {
  const ControllerParams def = DefaultParams(test::Draco3());
  ControllerParams p = def;
  ApplyParamsYaml("control: {rate_hz: 800}\nmpc: {max_iter_warm: 50, mu: 0.6, w_tilt: 900, w_tilt_open_floor: 700,\n"
                  "     cold_start_after_failures: 2}\n"
                  "planner: {rd_y_max_m: 0.35, whole_body: false}\nwbc: {com_kp: [10, 20, 30]}\n"
                  "estimator: {load_trust: true, trust_load_hi_n: 250}\n"
                  "detour: {enabled: false, clearance_m: 0.7, merge_overlapping: true}\nwait: {enabled: false, max_steps: 4,\n"
                  "      retreat: true, retreat_margin_m: 0.3, retreat_step_time_s: 0.6}\n"
                  "gait: {swing_retarget_accel_mps2: 35, swing_mpc_foothold_check: false,\n"
                  "      swing_clamp_to_reach: false}\ngoal_walk: {sideways_out_m: 0.1}\n"
                  "capture: {viability: true, viability_open_floor: true, viability_back_m: 0.12, cop_y_m: 0.04,\n"
                  "          viability_timing: false, timing_cop_y_m: 0.02}\n",
                  "p.yaml", &p);
  EXPECT_DOUBLE_EQ(p.rate_hz, 800.0);
  EXPECT_EQ(p.mpc.solver.max_iter_warm, 50);
  EXPECT_DOUBLE_EQ(p.mpc.mu, 0.6);
  EXPECT_DOUBLE_EQ(p.mpc.weights.tilt, 900.0);
  EXPECT_DOUBLE_EQ(p.mpc.weights.tilt_open_floor, 700.0);  // each tilt weight is its own key
  EXPECT_DOUBLE_EQ(p.mpc.weights.orientation, def.mpc.weights.orientation);  // the heading weight is its own key
  EXPECT_EQ(p.mpc.solver.cold_start_after_failures, 2);
  EXPECT_DOUBLE_EQ(p.planner.rd_y_max_m, 0.35);
  EXPECT_FALSE(p.planner.whole_body);
  EXPECT_DOUBLE_EQ(p.wbc.com.kp.y(), 20.0);
  EXPECT_TRUE(p.estimator.load_trust);
  EXPECT_FALSE(def.estimator.load_trust);
  EXPECT_DOUBLE_EQ(p.estimator.trust_load_hi_n, 250.0);
  EXPECT_DOUBLE_EQ(p.estimator.trust_load_lo_n, def.estimator.trust_load_lo_n);
  EXPECT_TRUE(def.detour_enabled);
  EXPECT_FALSE(p.detour_enabled);
  EXPECT_DOUBLE_EQ(p.detour.clearance_m, 0.7);
  EXPECT_TRUE(p.detour.merge_overlapping);
  EXPECT_FALSE(def.detour.merge_overlapping);
  EXPECT_DOUBLE_EQ(p.detour.switch_gain_m, def.detour.switch_gain_m);
  EXPECT_TRUE(def.wait_enabled);
  EXPECT_FALSE(p.wait_enabled);
  EXPECT_EQ(p.wait_max_steps, 4);
  EXPECT_DOUBLE_EQ(p.wait_near_m, def.wait_near_m);
  EXPECT_FALSE(def.retreat.enabled);
  EXPECT_TRUE(p.retreat.enabled);
  EXPECT_DOUBLE_EQ(p.retreat.margin_m, 0.3);
  EXPECT_DOUBLE_EQ(p.retreat.step_time_s, 0.6);
  EXPECT_DOUBLE_EQ(p.retreat.max_m, def.retreat.max_m);
  EXPECT_DOUBLE_EQ(p.goal_sideways_out_m, 0.1);
  EXPECT_DOUBLE_EQ(p.swing_retarget_accel_mps2, 35.0);
  EXPECT_DOUBLE_EQ(def.swing_retarget_accel_mps2, 0.0);
  EXPECT_DOUBLE_EQ(p.swing_height_m, def.swing_height_m);
  EXPECT_TRUE(def.swing_mpc_foothold_check);
  EXPECT_FALSE(p.swing_mpc_foothold_check);
  EXPECT_TRUE(def.swing_clamp_to_reach);
  EXPECT_FALSE(p.swing_clamp_to_reach);
  EXPECT_TRUE(p.capture.viability);
  EXPECT_TRUE(p.capture.viability_open_floor);
  EXPECT_FALSE(def.capture.viability_open_floor);
  EXPECT_DOUBLE_EQ(p.capture.viability_back_m, 0.12);
  EXPECT_DOUBLE_EQ(p.capture.cop_y_m, 0.04);
  EXPECT_DOUBLE_EQ(p.capture.viability_front_m, def.capture.viability_front_m);
  EXPECT_TRUE(def.capture.viability_timing);
  EXPECT_FALSE(p.capture.viability_timing);
  EXPECT_DOUBLE_EQ(p.capture.timing_cop_y_m, 0.02);  // the timing check's own centre-of-pressure range
  EXPECT_DOUBLE_EQ(p.capture.timing_outside_m, def.capture.timing_outside_m);
  // Untouched fields of the same sections.
  EXPECT_DOUBLE_EQ(p.planner.rd_y_min_m, def.planner.rd_y_min_m);
  EXPECT_DOUBLE_EQ(p.planner.d_th_m, def.planner.d_th_m);
  EXPECT_DOUBLE_EQ(p.mpc.com_height, def.mpc.com_height);
  EXPECT_DOUBLE_EQ(p.wbc.mu, def.wbc.mu);
  EXPECT_EQ(ErrorOf(""), "p.yaml: the document must be a mapping of key: value");
}

TEST(ParamsTest, BadInputNamesTheFieldAndTheAllowedRange) {
  const auto unknown = ErrorOf("planner: {rd_z_max_m: 0.3}\n");
  EXPECT_NE(unknown.find("p.yaml: planner.rd_z_max_m: unknown key"), std::string::npos) << unknown;
  const auto range = ErrorOf("planner: {rd_y_max_m: 0.9}\n");
  EXPECT_NE(range.find("planner.rd_y_max_m = 0.9 is out of range [0.15, 0.6] m"), std::string::npos) << range;
  const auto cross = ErrorOf("planner: {rd_y_min_m: 0.2, rd_y_max_m: 0.2}\n");
  EXPECT_NE(cross.find("planner.rd_y_max_m"), std::string::npos) << cross;
  EXPECT_NE(cross.find("at least rd_y_min_m + 0.05 m"), std::string::npos) << cross;
  const auto trust = ErrorOf("estimator: {trust_load_lo_n: 100, trust_load_hi_n: 50}\n");
  EXPECT_NE(trust.find("estimator.trust_load_hi_n = 50 must be above trust_load_lo_n (100 N)"), std::string::npos)
      << trust;
  const auto detour = ErrorOf("detour: {spacing_m: 0.01}\n");
  EXPECT_NE(detour.find("detour.spacing_m = 0.01 is out of range [0.05, 1] m"), std::string::npos) << detour;
  const auto grid = ErrorOf("wait: {retreat_step_time_s: 0.5}\n");
  EXPECT_NE(grid.find("wait.retreat_step_time_s = 0.5 must be a whole number of MPC nodes (mpc dt 0.075 s)"),
            std::string::npos)
      << grid;
  const auto margin = ErrorOf("wait: {retreat_margin_m: -0.1}\n");
  EXPECT_NE(margin.find("wait.retreat_margin_m = -0.1 is out of range [0, 2] m"), std::string::npos) << margin;
  const auto swing = ErrorOf("gait: {swing_retarget_accel_mps2: -1}\n");
  EXPECT_NE(swing.find("gait.swing_retarget_accel_mps2 = -1 is out of range [0, 1000] m/s^2"), std::string::npos)
      << swing;
  const auto out = ErrorOf("goal_walk: {sideways_out_m: 0.2}\n");
  EXPECT_NE(out.find("goal_walk.sideways_out_m = 0.2 is out of range [0.06, 0.12] m"), std::string::npos) << out;
  const auto type = ErrorOf("mpc: {max_iter_warm: many}\n");
  EXPECT_NE(type.find("mpc.max_iter_warm must be an integer in [1, 100]"), std::string::npos) << type;
  const auto via = ErrorOf("capture: {cop_x_m: 0.2}\n");
  EXPECT_NE(via.find("capture.cop_x_m = 0.2 is out of range [0, 0.15] m"), std::string::npos) << via;
  const auto timing = ErrorOf("capture: {timing_outside_m: 0.6}\n");
  EXPECT_NE(timing.find("capture.timing_outside_m = 0.6 is out of range [0, 0.5] m"), std::string::npos) << timing;
  const auto tilt = ErrorOf("mpc: {w_tilt: -1}\n");
  EXPECT_NE(tilt.find("mpc.w_tilt = -1 is out of range [0, 1e+07]"), std::string::npos) << tilt;
  const auto open = ErrorOf("mpc: {w_tilt_open_floor: .nan}\n");
  EXPECT_NE(open.find("mpc.w_tilt_open_floor"), std::string::npos) << open;
  const auto cold = ErrorOf("mpc: {cold_start_after_failures: 0}\n");
  EXPECT_NE(cold.find("mpc.cold_start_after_failures"), std::string::npos) << cold;
  const auto section = ErrorOf("mcp: {mu: 0.5}\n");
  EXPECT_NE(section.find("mcp: unknown key"), std::string::npos) << section;
  EXPECT_THROW(
      {
        ControllerParams p = DefaultParams(test::Draco3());
        ApplyParamsFile("/nonexistent/params.yaml", &p);
      },
      core::ConfigError);
}

}  // namespace
}  // namespace strider::firmware
