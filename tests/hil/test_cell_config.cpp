// The per-scenario cell file the rig derives from the cell YAML (hil/cell_config.hpp): it must
// be accepted by the real config loader, switch the sources to the rig's segments / topic, give
// the run its own partition and output paths, carry the scenario's robot programme, and apply
// the scenario's controller_config — which the loader still checks (SR-09): a bad key in it is a
// rejected configuration, not a silently ignored one.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cellguard/config/config.hpp"
#include "cellguard/hil/cell_config.hpp"
#include "cellguard/hil/scenario.hpp"

namespace {

namespace fs = std::filesystem;

class HilCellConfig : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
    ASSERT_NE(src, nullptr);
    base_ = std::string(src) + "/config/cell.yaml";
    dir_ = fs::temp_directory_path() / ("cellguard-hil-cfg-" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  cellguard::hil::Scenario scenario(const std::string& extra) {
    auto r = cellguard::hil::parse_scenario_string(
        "duration_s: 5\nrobot: {start_m: [0.1, -0.2, 0.35], target_m: [0.2, 0.4, 0.35], speed_mps: 0.3, "
        "accel_mps2: 1.5}\n" + extra,
        "cfg.yaml");
    EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors.front().format());
    return *r.scenario;
  }
  cellguard::config::LoadResult derive_and_load(const cellguard::hil::Scenario& s, bool relay = false) {
    cellguard::hil::DeriveOptions o;
    o.camera_shm = "cellguard_hil_1_0_camera";
    o.kinect_shm = "cellguard_hil_1_0_kinect";
    o.partition = "cellguard-hil-1_0";
    o.robot_partition = relay ? "cellguard-hil-1_0-robot" : "";
    o.out_dir = dir_.string();
    derived_ = cellguard::hil::derive_cell_config(base_, s, o);
    EXPECT_TRUE(derived_.ok()) << derived_.error;
    const std::string path = (dir_ / "cell.yaml").string();
    std::ofstream(path) << derived_.controller_yaml;
    return cellguard::config::load_file(path);
  }
  std::string base_;
  fs::path dir_;
  cellguard::hil::DerivedConfig derived_;
};

TEST_F(HilCellConfig, SkeletonModeFileIsValidAndPointsAtTheRig) {
  const auto r = derive_and_load(scenario("controller_config:\n  camera: {plane_z_m: 0.4}\n"));
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  const auto& c = *r.config;
  EXPECT_EQ(c.camera.source, "shm:cellguard_hil_1_0_camera");
  EXPECT_DOUBLE_EQ(c.camera.plane_z_m, 0.4);  // merged from the scenario
  EXPECT_FALSE(c.kinect.enabled);
  EXPECT_TRUE(c.link.subscribe_external_skeletons);
  EXPECT_TRUE(c.supervisor.streams[static_cast<std::size_t>(cellguard::core::StreamId::kExternalSkeleton)].required);
  EXPECT_FALSE(c.supervisor.streams[static_cast<std::size_t>(cellguard::core::StreamId::kKinect)].required);
  EXPECT_EQ(c.link.partition, "cellguard-hil-1_0");
  EXPECT_TRUE(c.link.dds_config.empty());  // CYCLONEDDS_URI from the rig
  EXPECT_EQ(c.loop.record_path, (dir_ / "controller.rec").string());
  EXPECT_EQ(c.loop.evidence_path, (dir_ / "evidence.json").string());
  EXPECT_EQ(c.robot.trajectory_file, (dir_ / "robot_trajectory.csv").string());
  EXPECT_DOUBLE_EQ(c.robot.sim.start_m.y, -0.2);
  EXPECT_DOUBLE_EQ(c.robot.sim.target_m.y, 0.4);
  EXPECT_DOUBLE_EQ(c.robot.sim.nominal_speed_mps, 0.3);
  EXPECT_DOUBLE_EQ(c.robot.sim.accel_mps2, 1.5);
  EXPECT_FALSE(c.robot.sim.repeat);
  EXPECT_EQ(derived_.robot_yaml, derived_.controller_yaml);  // no relay: one file for both
}

TEST_F(HilCellConfig, DepthModeUsesTheKinectSegmentAndLearnsTheBackground) {
  const auto r = derive_and_load(scenario("kinect: depth\n"));
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  const auto& c = *r.config;
  EXPECT_TRUE(c.kinect.enabled);
  EXPECT_EQ(c.kinect.source.kind, cellguard::kinect::SourceKind::kShm);
  EXPECT_EQ(c.kinect.source.shm_name, "cellguard_hil_1_0_kinect");
  EXPECT_EQ(c.kinect.background.mode, cellguard::kinect::BackgroundMode::kLearn);
  EXPECT_FALSE(c.link.subscribe_external_skeletons);
}

TEST_F(HilCellConfig, RelayGivesTheRobotItsOwnPartition) {
  const auto r = derive_and_load(scenario(""), true);
  ASSERT_TRUE(r.ok());
  EXPECT_NE(derived_.robot_yaml, derived_.controller_yaml);
  EXPECT_NE(derived_.robot_yaml.find("cellguard-hil-1_0-robot"), std::string::npos);
}

TEST_F(HilCellConfig, ABadKeyInControllerConfigIsRejectedByTheLoader) {  // SR-09
  const auto r = derive_and_load(scenario("controller_config:\n  danger: {rho_metres: 0.5}\n"));
  ASSERT_FALSE(r.ok());
  bool named = false;
  for (const auto& e : r.errors) named = named || e.key.find("rho_metres") != std::string::npos;
  EXPECT_TRUE(named) << r.errors.front().format();
  EXPECT_GT(r.errors.front().line, 0);
}

TEST_F(HilCellConfig, AnUnreadableBaseFileIsAnError) {
  cellguard::hil::DeriveOptions o;
  o.out_dir = dir_.string();
  const auto d = cellguard::hil::derive_cell_config((dir_ / "missing.yaml").string(), scenario(""), o);
  EXPECT_FALSE(d.ok());
}

}  // namespace
