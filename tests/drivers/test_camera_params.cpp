// camera.* parameters: defaults valid; every invalid value is rejected with its YAML key path
// (SR-09: an invalid configuration is rejected with the key and a reason).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "cellguard/camera/params.hpp"

using cellguard::camera::CameraParams;
using cellguard::camera::ThresholdPolicy;

TEST(CameraParams, DefaultsAreValidAndAsDocumented_SR09) {
  const CameraParams p;
  const auto st = p.validate();
  EXPECT_TRUE(st.ok()) << st.field << ": " << st.reason;
  EXPECT_EQ(p.pyramid_levels, 1);
  EXPECT_EQ(p.background_frames, 30U);
  EXPECT_EQ(p.threshold_policy, ThresholdPolicy::kOtsu);
  EXPECT_EQ(p.table.count, 3U);
  EXPECT_EQ(p.table.threshold[0], 90.0);  // paper Table 1: 2 lights
  EXPECT_EQ(p.table.threshold[1], 86.0);  // 3 lights
  EXPECT_EQ(p.table.threshold[2], 78.0);  // 4 lights
}

TEST(CameraParams, EachInvalidValueNamesItsKey_SR09) {
  const double nan = std::nan("");
  const std::vector<std::pair<std::function<void(CameraParams&)>, std::string>> cases = {
      {[](CameraParams& p) { p.pyramid_levels = -1; }, "camera.pyramid_levels"},
      {[](CameraParams& p) { p.pyramid_levels = 5; }, "camera.pyramid_levels"},
      {[](CameraParams& p) { p.background_frames = 0; }, "camera.background.frames"},
      {[](CameraParams& p) { p.background_frames = 1001; }, "camera.background.frames"},
      {[](CameraParams& p) { p.background_stride = 0; }, "camera.background.stride"},
      {[](CameraParams& p) { p.background_skip = 10001; }, "camera.background.skip"},
      {[](CameraParams& p) { p.threshold_policy = static_cast<ThresholdPolicy>(9); }, "camera.threshold.policy"},
      {[](CameraParams& p) { p.fixed_threshold = 0.0; }, "camera.threshold.fixed"},
      {[nan](CameraParams& p) { p.fixed_threshold = nan; }, "camera.threshold.fixed"},
      {[](CameraParams& p) { p.otsu_floor = 300.0; }, "camera.threshold.otsu_floor"},
      {[nan](CameraParams& p) { p.otsu_floor = nan; }, "camera.threshold.otsu_floor"},
      {[](CameraParams& p) { p.otsu_ceiling = 20.0; }, "camera.threshold.otsu_ceiling"},  // below the floor
      {[nan](CameraParams& p) { p.otsu_ceiling = nan; }, "camera.threshold.otsu_ceiling"},
      {[](CameraParams& p) { p.background_update_rate = -0.1; }, "camera.background.update_rate"},
      {[](CameraParams& p) { p.background_update_rate = 0.9; }, "camera.background.update_rate"},
      {[nan](CameraParams& p) { p.background_update_rate = nan; }, "camera.background.update_rate"},
      {[](CameraParams& p) { p.background_guard_px = -1; }, "camera.background.guard_px"},
      {[](CameraParams& p) { p.background_guard_px = 40; }, "camera.background.guard_px"},
      {[](CameraParams& p) { p.lighting_agreement = 1.5; }, "camera.lighting.agreement"},
      {[nan](CameraParams& p) { p.lighting_agreement = nan; }, "camera.lighting.agreement"},
      {[](CameraParams& p) { p.lighting_global_fraction = 0.0; }, "camera.lighting.global_fraction"},
      {[](CameraParams& p) { p.lighting_global_fraction = 1.1; }, "camera.lighting.global_fraction"},
      {[](CameraParams& p) { p.table.count = 0; }, "camera.threshold.table.brightness_max"},  // the list whose length is wrong
      {[](CameraParams& p) { p.table.count = 9; }, "camera.threshold.table.brightness_max"},
      {[](CameraParams& p) { p.table.brightness_max[1] = 50.0; }, "camera.threshold.table.brightness_max"},
      {[](CameraParams& p) { p.table.brightness_max[2] = 200.0; }, "camera.threshold.table.brightness_max"},
      {[nan](CameraParams& p) { p.table.brightness_max[0] = nan; }, "camera.threshold.table.brightness_max"},
      {[](CameraParams& p) { p.table.threshold[1] = 0.0; }, "camera.threshold.table.threshold"},
      {[nan](CameraParams& p) { p.table.threshold[2] = nan; }, "camera.threshold.table.threshold"},
      {[](CameraParams& p) { p.morph_kernel_px = 4; }, "camera.morphology.kernel_px"},
      {[](CameraParams& p) { p.morph_kernel_px = 0; }, "camera.morphology.kernel_px"},
      {[](CameraParams& p) { p.morph_shape = static_cast<cellguard::camera::KernelShape>(7); }, "camera.morphology.shape"},
      {[](CameraParams& p) { p.morph_iterations = -1; }, "camera.morphology.iterations"},
      {[](CameraParams& p) { p.min_area_px = -5; }, "camera.min_area_px"},
      {[nan](CameraParams& p) { p.plane_z_m = nan; }, "camera.plane_z_m"},
      {[](CameraParams& p) { p.plane_z_m = 1000.0; }, "camera.plane_z_m"},
      {[](CameraParams& p) { p.capture_latency_ms = -1.0; }, "camera.capture_latency_ms"},
      {[](CameraParams& p) { p.frozen_frames_limit = 0; }, "camera.health.frozen_frames"},
      {[](CameraParams& p) { p.empty_frames_limit = 0; }, "camera.health.empty_frames"},
      {[](CameraParams& p) { p.stall_timeout_ns = 1; }, "camera.health.stall_timeout_ms"},
      {[](CameraParams& p) { p.reopen_backoff_min_ns = 0; }, "camera.health.reopen_backoff_min_ms"},
      {[](CameraParams& p) { p.reopen_backoff_max_ns = 1'000'000; }, "camera.health.reopen_backoff_max_ms"},
  };
  for (const auto& [mutate, key] : cases) {
    CameraParams p;
    mutate(p);
    const auto st = p.validate();
    EXPECT_FALSE(st.ok()) << key;
    EXPECT_EQ(std::string(st.field), key);
    EXPECT_GT(std::string(st.reason).size(), 0U) << key;
  }
}

TEST(CameraParams, NamesParse) {
  ThresholdPolicy p{};
  EXPECT_TRUE(cellguard::camera::parse_threshold_policy("table", p));
  EXPECT_EQ(p, ThresholdPolicy::kTable);
  EXPECT_FALSE(cellguard::camera::parse_threshold_policy("Otsu", p));  // exact names only
  EXPECT_STREQ(cellguard::camera::to_string(ThresholdPolicy::kFixed), "fixed");
  cellguard::camera::KernelShape k{};
  EXPECT_TRUE(cellguard::camera::parse_kernel_shape("ellipse", k));
  EXPECT_FALSE(cellguard::camera::parse_kernel_shape("disc", k));
}
