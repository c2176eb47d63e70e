// `cellguard check-config` on clocks across hosts (issue 13): a file that loads but claims a
// shared clock its DDS configuration cannot have is accepted with a warning naming why; the
// shipped cell and a lab cell on loopback get none.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace {

struct Cli {
  int status{-1};
  std::string out;
};

Cli check(const std::string& yaml, const std::string& env = "", const std::string& options = "") {
  static int n = 0;
  const auto dir = std::filesystem::temp_directory_path() / ("cellguard-checkclock-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / ("cell" + std::to_string(n++) + ".yaml")).string();
  std::ofstream(path) << yaml;
  const std::string cmd = env + " " + std::string(CELLGUARD_EXE) + " check-config " + options + " " + path + " 2>&1";
  Cli r;
  std::FILE* p = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.out += buf;
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// Lab cells (link.security off): these tests are about the clocks' warnings, not the credentials
// check-config checks on a secured cell (issue 11's tests are).
const char* kBase =
    "cell: {name: clock}\nloop: {realtime_mode: permissive}\ncamera: {enabled: false}\nkinect: {enabled: false}\n"
    "watchdog: {camera: {required: false}, kinect: {required: false}}\n";

TEST(CheckConfigClock, SharedClockAcrossHostsIsAWarningNamingThePeers_SR15) {
  const Cli r = check(std::string(kBase) +
                      "link:\n  security: {enabled: false}\n  shared_clock: true\n  dds_config: '<General><Interfaces><NetworkInterface name=\"eth1\"/>"
                      "</Interfaces></General><Discovery><Peers><Peer address=\"10.0.0.2\"/></Peers></Discovery>'\n");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("warning: link.shared_clock: true, but the DDS configuration reaches other hosts"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("peer 10.0.0.2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("PTP"), std::string::npos) << r.out;
}

TEST(CheckConfigClock, TheShippedNetworkFileAndTheEnvironmentAreRead_SR15) {
  // The shipped example by file:// URI, with its ${CELLGUARD_DDS_INTERFACE:-eth0}.
  const Cli r = check(std::string(kBase) + "link:\n  security: {enabled: false}\n  shared_clock: true\n  dds_config: 'file://" CELLGUARD_SOURCE_DIR
                      "/config/dds/cell-network.xml'\n");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("interface eth0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("peer 10.42.0.3"), std::string::npos) << r.out;
  // CYCLONEDDS_URI when link.dds_config is empty; loopback only: no warning.
  const Cli lo = check(std::string(kBase) + "link:\n  security: {enabled: false}\n  shared_clock: true\n",
                       "CYCLONEDDS_URI='<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces></General>"
                       "<Discovery><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>'");
  EXPECT_EQ(lo.status, 0) << lo.out;
  EXPECT_EQ(lo.out.find("warning"), std::string::npos) << lo.out;
}

TEST(CheckConfigClock, RemoteNodeOnASharedClockAndAnUndatedTrackerAreWarned_SR01) {
  const Cli node = check(
      "cell: {name: clock}\nloop: {realtime_mode: permissive}\ncamera: {enabled: false}\nkinect: {enabled: false}\n"
      "watchdog: {kinect: {required: false}}\n"
      "link: {security: {enabled: false}, shared_clock: true, subscribe_obstacles: true, dds_config: '<General><Interfaces><NetworkInterface "
      "name=\"lo\"/></Interfaces></General>'}\n");
  EXPECT_EQ(node.status, 0) << node.out;
  EXPECT_NE(node.out.find("warning: link.shared_clock: true with a remote sensor node (link.subscribe_obstacles)"),
            std::string::npos) << node.out;
  const Cli tracker = check(std::string(kBase) + "link: {security: {enabled: false}, subscribe_external_skeletons: true}\n");
  EXPECT_EQ(tracker.status, 0) << tracker.out;
  EXPECT_NE(tracker.out.find("warning: link.subscribe_external_skeletons without link.shared_clock"),
            std::string::npos) << tracker.out;
  // The shipped default: no warning.
  const Cli shipped = check(std::string(kBase) + "link: {security: {enabled: false}}\n");
  EXPECT_EQ(shipped.status, 0) << shipped.out;
  EXPECT_EQ(shipped.out.find("warning"), std::string::npos) << shipped.out;
}

}  // namespace

// The systemd units and the deployment test write `check-config ... --role R FILE`: the file after
// a --role must stay the file, not become a second role (a vector option took every argument).
TEST(CheckConfigCli, TheFileAfterARoleIsTheFile_SR09) {
  const std::string lab = std::string(kBase) + "link:\n  security: {enabled: false}\n";
  for (const char* opts : {"--role none", "--quiet --role none", "--role controller,robot", "--role controller --role robot"}) {
    const Cli r = check(lab, "", opts);
    EXPECT_EQ(r.status, 0) << opts << ": " << r.out;
    EXPECT_EQ(r.out.find("is required"), std::string::npos) << opts << ": " << r.out;
  }
}
