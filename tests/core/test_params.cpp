// SupervisorParams::validate (SR-09's core half): defaults valid; every range and consistency
// rule names the YAML key the config loader reports.
#include <cellguard/core/params.hpp>
#include <gtest/gtest.h>

#include <functional>

namespace {

using namespace cellguard::core;

TEST(Params, DefaultsAreValid) { EXPECT_TRUE(validate(SupervisorParams{}).ok()); }

TEST(Params, ShippedDefaultsAreThePapersAndTheSpecs_SR04) {
  const SupervisorParams p;
  EXPECT_DOUBLE_EQ(p.strategy.head_k_shape, 6.0);  // eq. 30's alpha
  EXPECT_DOUBLE_EQ(p.strategy.arm_c, 5.0);         // eq. 37's c (SPEC §7)
  EXPECT_DOUBLE_EQ(p.tracker.q_pos_m2, 10.0e-6);   // eq. 12's Q0 = 10 mm^2 in SI
  EXPECT_DOUBLE_EQ(p.tracker.q_vel_m2ps2, 10.0e-6);
  EXPECT_DOUBLE_EQ(p.tracker.sigma0_m, 0.010);     // eq. 11's sigma = 10 mm
  EXPECT_DOUBLE_EQ(p.strategy.head_v0_mps, 0.2);   // SPEC §7: v0 in m/s
  EXPECT_EQ(p.ssm.human_speed, HumanSpeedModel::kConstant);
  // The stopping time covers a stop from the top speed at the guaranteed deceleration.
  EXPECT_GE(p.ssm.t_s_s * p.ssm.a_stop_mps2, p.limits.max_tcp_speed_mps);
}

TEST(Params, EachViolationNamesItsKey_SR09) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<std::function<void(SupervisorParams&)>, const char*>> cases = {
      {[](SupervisorParams& p) { p.period_ns = 0; }, "loop.period_ms"},
      {[](SupervisorParams& p) { p.streams[0].max_age_ns = 1'000'000; }, "watchdog.camera.max_age_ms"},
      {[](SupervisorParams& p) { p.streams[2].required = false; }, "watchdog.robot.required"},
      {[](SupervisorParams& p) { p.recovery_holdoff_ns = -1; }, "watchdog.recovery_holdoff_ms"},
      {[nan](SupervisorParams& p) { p.tracker.sigma0_m = nan; }, "tracker.sigma0_m"},
      {[](SupervisorParams& p) { p.tracker.meas_sigma_m = 0.0; }, "tracker.meas_sigma_m"},
      {[](SupervisorParams& p) { p.tracker.sigma_accel_mps2 = 0.0; }, "tracker.sigma_accel_mps2"},
      {[](SupervisorParams& p) {
         p.tracker.noise_model = ProcessNoiseModel::kConstant;
         p.tracker.q_pos_m2 = 0.0;
         p.tracker.q_vel_m2ps2 = 0.0;
       },
       "tracker.q_pos_m2"},
      {[](SupervisorParams& p) { p.tracker.reinit_after_rejects = 0; }, "tracker.reinit_after_rejects"},
      {[](SupervisorParams& p) { p.tracker.joint_timeout_ns = 2'000'000'000; }, "tracker.joint_timeout_ms"},
      {[](SupervisorParams& p) { p.tracker.joint_timeout_ns = 50'000'000; }, "tracker.joint_timeout_ms"},
      {[](SupervisorParams& p) { p.danger.rho_m = 0.0; }, "danger.rho_m"},
      {[nan](SupervisorParams& p) { p.danger.f_head_mps = nan; }, "danger.f_head_mps"},
      {[](SupervisorParams& p) { p.danger.di_exit_ratio = 2.0; }, "danger.di_exit_ratio"},
      {[](SupervisorParams& p) { p.strategy.escape_distance_m = 0.9; }, "strategy.escape_distance_m"},
      {[](SupervisorParams& p) { p.strategy.head_k_shape = 0.0; }, "strategy.head_k_shape"},
      {[](SupervisorParams& p) { p.strategy.hold_off_ns = -5; }, "strategy.hold_off_ms"},
      {[](SupervisorParams& p) { p.ssm.a_stop_mps2 = 0.0; }, "ssm.a_stop_mps2"},
      {[](SupervisorParams& p) { p.ssm.t_r_s = -0.1; }, "ssm.t_r_s"},
      {[](SupervisorParams& p) { p.limits.max_tcp_speed_mps = 50.0; }, "limits.max_tcp_speed_mps"},
      // SSM terms that contradict each other (SPEC §7): stopping from the top speed faster
      // than the guaranteed deceleration allows; a near speed below the walking speed.
      {[](SupervisorParams& p) { p.ssm.t_s_s = 0.2; }, "ssm.t_s_s"},
      {[](SupervisorParams& p) { p.limits.max_tcp_speed_mps = 1.5; }, "ssm.t_s_s"},
      {[](SupervisorParams& p) { p.ssm.v_h_near_mps = 1.0; }, "ssm.v_h_near_mps"},
      {[](SupervisorParams& p) { p.ssm.human_speed = static_cast<HumanSpeedModel>(7); }, "ssm.human_speed"},
      {[nan](SupervisorParams& p) { p.ssm.k_sigma = nan; }, "ssm.k_sigma"},
      {[](SupervisorParams& p) { p.ssm.radius_body_m = -0.1; }, "ssm.radius_body_m"},
      {[](SupervisorParams& p) { p.ssm.new_track_ns = -1; }, "ssm.new_track_ms"},
      {[](SupervisorParams& p) { p.strategy.head_v0_mps = 0.0; }, "strategy.head_v0_mps"},
  };
  for (const auto& [edit, key] : cases) {
    SupervisorParams p;
    edit(p);
    const Status s = validate(p);
    EXPECT_FALSE(s.ok()) << key;
    EXPECT_STREQ(s.field, key);
    EXPECT_GT(std::string(s.reason).size(), 3U) << key;
  }
}

}  // namespace
