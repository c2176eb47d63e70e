// The HIL rig across the network lab, end to end (issue 13): the overhead camera on a sensor node
// (`cellguard node` on host "sensor", reading the rig's rendered frames), the controller on host
// "controller", the robot interface on host "robot", Cyclone with the shipped
// config/dds/cell-network.xml; the rig itself (scene, Kinect-side skeletons, monitor) on the
// sensor host. The shipped scenarios judge it as on loopback: §5.2.1's umbrella through the
// remote camera (SR-06), and the camera faults -- drop, freeze, delay, corrupt -- through the node
// into the controller's stale/frozen stop (SR-01). Release builds only (timing verdicts).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cellguard/hil/process.hpp"
#include "netlab.hpp"

namespace cellguard::net {
namespace {

std::string read_text(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(NetHil, SensorNodeAcrossHostsInTheShippedScenarios_SR01_SR06_SR15) {
  std::string error;
  const auto lab = NetLab::create(cell_hosts(), error);
  ASSERT_NE(lab, nullptr) << "the network lab could not be built (this test needs root): " << error;
  const std::string src = CELLGUARD_SOURCE_DIR;
  const std::string out = CELLGUARD_NET_HIL_OUT;
  std::filesystem::remove_all(out);
  hil::ChildProcess rig;
  hil::ChildOptions o;
  o.argv = {CELLGUARD_HIL_EXE, "run", src + "/hil/scenarios/02_umbrella_in_path.yaml",
            src + "/hil/scenarios/08_stale_camera.yaml", "--config", src + "/config/cell.yaml", "--out", out,
            "--no-plots", "--no-progress", "--sensor-node", "--netns-controller", lab->ns_path("controller"),
            "--netns-robot", lab->ns_path("robot"), "--netns-node", lab->ns_path("sensor"), "--dds-config",
            "file://" + src + "/config/dds/cell-network.xml"};
  o.netns_path = lab->ns_path("sensor");
  o.stdout_path = out + ".log";
  ASSERT_TRUE(rig.start(o, error)) << error;
  const auto status = rig.wait(600'000'000'000);
  ASSERT_TRUE(status.has_value()) << "the rig did not finish";
  EXPECT_EQ(*status, 0) << read_text(out + ".log");
  for (const char* name : {"umbrella_in_path", "stale_camera"}) {
    const std::string dir = out + "/" + name;
    const nlohmann::json report = nlohmann::json::parse(read_text(dir + "/report.json"), nullptr, false);
    ASSERT_FALSE(report.is_discarded()) << dir;
    EXPECT_EQ(report.value("verdict", std::string()), "pass") << name << ": " << report.dump(1).substr(0, 3000);
    // It really ran across the hosts: the controller took its camera from the node, and the node
    // published frames.
    EXPECT_NE(read_text(dir + "/cell.yaml").find("subscribe_obstacles: true"), std::string::npos);
    const std::string node_log = read_text(dir + "/node.log");
    EXPECT_NE(node_log.find("publishing obstacles"), std::string::npos) << node_log;
    const auto p = node_log.find("frames published ");
    ASSERT_NE(p, std::string::npos) << node_log;
    EXPECT_GT(std::stoll(node_log.substr(p + 17)), 100) << node_log;
  }
}

}  // namespace
}  // namespace cellguard::net
