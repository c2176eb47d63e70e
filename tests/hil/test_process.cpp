// The rig's no-orphan guarantee at the process level (hil/process.hpp): a child and everything
// it started go when the rig stops it — even if the child ignores SIGTERM or is SIGSTOPped —
// and when the rig itself dies (PR_SET_PDEATHSIG); stale shared-memory segments of a dead rig
// are swept. The test process is a child subreaper, so an orphan would become its child and
// be seen here instead of vanishing into init.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "cellguard/hil/process.hpp"
#include "cellguard/rt/clock.hpp"

namespace {

using cellguard::hil::ChildOptions;
using cellguard::hil::ChildProcess;
using cellguard::hil::descendants;
using cellguard::hil::process_alive;

class HilProcess : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0); }
  void TearDown() override {
    // Reap anything re-parented to us.
    while (waitpid(-1, nullptr, WNOHANG) > 0) {
    }
  }
  static std::string tmp(const std::string& n) {
    return (std::filesystem::temp_directory_path() / ("cellguard-hil-proc-" + std::to_string(getpid()) + "-" + n))
        .string();
  }
  /// Waits until pred() or timeout; reaps re-parented orphans meanwhile (they are zombies of ours).
  template <class P>
  static bool eventually(P pred, double timeout_s) {
    const std::int64_t end = cellguard::rt::monotonic_now_ns() + static_cast<std::int64_t>(timeout_s * 1e9);
    while (cellguard::rt::monotonic_now_ns() < end) {
      while (waitpid(-1, nullptr, WNOHANG) > 0) {
      }
      if (pred()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return pred();
  }
  static pid_t read_pid(const std::string& path, double timeout_s) {
    pid_t pid = 0;
    eventually(
        [&] {
          std::ifstream f(path);
          return static_cast<bool>(f >> pid) && pid > 0;
        },
        timeout_s);
    return pid;
  }
};

TEST_F(HilProcess, StopTakesTheChildAndItsGrandchildren) {
  const std::string pidfile = tmp("grandchild.pid");
  ChildProcess c;
  std::string err;
  ASSERT_TRUE(c.start({{"/bin/sh", "-c", "sleep 60 & echo $! > " + pidfile + "; wait"}, {}, "", ""}, err)) << err;
  const pid_t grandchild = read_pid(pidfile, 5.0);
  ASSERT_GT(grandchild, 0);
  EXPECT_TRUE(process_alive(grandchild));
  const auto d = descendants(getpid());
  EXPECT_NE(std::find(d.begin(), d.end(), grandchild), d.end());
  c.stop(500'000'000);
  EXPECT_TRUE(eventually([&] { return !process_alive(grandchild); }, 3.0)) << "orphan " << grandchild;
  EXPECT_FALSE(c.running());
  std::filesystem::remove(pidfile);
}

TEST_F(HilProcess, AChildThatIgnoresSigtermIsKilledAfterTheGrace) {
  ChildProcess c;
  std::string err;
  ASSERT_TRUE(c.start({{"/bin/sh", "-c", "trap '' TERM; while true; do sleep 0.05; done"}, {}, "", ""}, err)) << err;
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::int64_t t0 = cellguard::rt::monotonic_now_ns();
  const int status = c.stop(300'000'000);
  const double took_s = static_cast<double>(cellguard::rt::monotonic_now_ns() - t0) * 1e-9;
  EXPECT_EQ(status, 128 + SIGKILL);
  EXPECT_GE(took_s, 0.25);
  EXPECT_LT(took_s, 3.0);
  EXPECT_TRUE(eventually([&] { return descendants(getpid()).empty(); }, 3.0));
}

TEST_F(HilProcess, AStoppedChildIsStillStopped) {
  ChildProcess c;
  std::string err;
  ASSERT_TRUE(c.start({{"/bin/sleep", "60"}, {}, "", ""}, err)) << err;
  ASSERT_TRUE(c.signal(SIGSTOP));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(c.stop(1'000'000'000), 128 + SIGTERM);  // SIGCONT first, so SIGTERM is taken
  EXPECT_FALSE(process_alive(c.pid()));
}

TEST_F(HilProcess, ExitStatusAndExecFailure) {
  ChildProcess c;
  std::string err;
  ASSERT_TRUE(c.start({{"/bin/sh", "-c", "exit 3"}, {}, "", ""}, err));
  EXPECT_EQ(c.wait(5'000'000'000), 3);
  ChildProcess bad;
  ASSERT_TRUE(bad.start({{"/nonexistent/cellguard-binary"}, {}, "", ""}, err));
  EXPECT_EQ(bad.wait(5'000'000'000), 127);
  ChildProcess none;
  EXPECT_FALSE(none.start({{}, {}, "", ""}, err));
}

TEST_F(HilProcess, EnvironmentAndOutputFiles) {
  const std::string out = tmp("out.txt");
  ChildProcess c;
  std::string err;
  ChildOptions o;
  o.argv = {"/bin/sh", "-c", "echo \"$CELLGUARD_HIL_TEST_VAR\"; echo oops >&2"};
  o.env = {"CELLGUARD_HIL_TEST_VAR=loopback"};
  o.stdout_path = out;
  ASSERT_TRUE(c.start(o, err)) << err;
  ASSERT_EQ(c.wait(5'000'000'000), 0);
  std::ifstream f(out);
  std::string a;
  std::string b;
  std::getline(f, a);
  std::getline(f, b);
  EXPECT_EQ(a, "loopback");
  EXPECT_EQ(b, "oops");
  std::filesystem::remove(out);
}

TEST_F(HilProcess, DestructorStopsARunningChild) {
  pid_t pid = 0;
  {
    ChildProcess c;
    std::string err;
    ASSERT_TRUE(c.start({{"/bin/sleep", "60"}, {}, "", ""}, err));
    pid = c.pid();
    EXPECT_TRUE(process_alive(pid));
  }
  EXPECT_FALSE(process_alive(pid));
}

TEST_F(HilProcess, ChildrenDieWithTheRigEvenWhenItIsKilled) {
  // A stand-in rig: a forked process that starts a child (with a grandchild), then we kill it
  // with SIGKILL. PR_SET_PDEATHSIG must take the child; the process-group kill cannot run.
  const std::string pidfile = tmp("rig-child.pid");
  const pid_t rig = fork();
  ASSERT_GE(rig, 0);
  if (rig == 0) {
    ChildProcess c;
    std::string err;
    if (!c.start({{"/bin/sh", "-c", "echo $$ > " + pidfile + "; exec sleep 60"}, {}, "", ""}, err)) _exit(1);
    pause();
    _exit(0);
  }
  const pid_t child = read_pid(pidfile, 5.0);
  ASSERT_GT(child, 0);
  EXPECT_TRUE(process_alive(child));
  ASSERT_EQ(kill(rig, SIGKILL), 0);
  ASSERT_EQ(waitpid(rig, nullptr, 0), rig);
  EXPECT_TRUE(eventually([&] { return !process_alive(child); }, 3.0)) << "orphan " << child;
  std::filesystem::remove(pidfile);
}

TEST_F(HilProcess, StaleSegmentsOfADeadRigAreSwept) {
  // A pid that no longer exists: a child that has exited and was reaped.
  const pid_t dead = fork();
  ASSERT_GE(dead, 0);
  if (dead == 0) _exit(0);
  ASSERT_EQ(waitpid(dead, nullptr, 0), dead);
  const std::string prefix = "cellguard_hiltest_";
  const std::string stale = prefix + std::to_string(dead) + "_0_camera";
  const std::string live = prefix + std::to_string(getpid()) + "_0_camera";
  for (const std::string& n : {stale, live}) {
    const int fd = shm_open(("/" + n).c_str(), O_CREAT | O_RDWR, 0600);
    ASSERT_GE(fd, 0);
    close(fd);
  }
  EXPECT_EQ(cellguard::hil::sweep_stale_segments(prefix), 1);
  EXPECT_FALSE(std::filesystem::exists("/dev/shm/" + stale));
  EXPECT_TRUE(std::filesystem::exists("/dev/shm/" + live));  // its rig (this test) is alive
  shm_unlink(("/" + live).c_str());
}

TEST_F(HilProcess, StartIsRefusedOffTheMainThread) {
  // PR_SET_PDEATHSIG follows the forking thread: a child forked by a thread that exits early
  // would be killed with it, so the rig refuses to fork elsewhere than on its main thread.
  bool ok = true;
  std::string err;
  std::thread t([&] {
    ChildProcess c;
    ok = c.start({{"/bin/true"}, {}, "", ""}, err);
  });
  t.join();
  EXPECT_FALSE(ok);
  EXPECT_NE(err.find("main thread"), std::string::npos) << err;
}

}  // namespace
