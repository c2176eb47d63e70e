#pragma once
// Child processes of the HIL rig without orphans, whatever happens:
//   - each child leads its own process group, so the rig can signal the child and everything
//     it started (the controller's helper processes) at once;
//   - each child has PR_SET_PDEATHSIG(SIGKILL): if the rig dies (even kill -9), the kernel
//     kills the child. The death signal is tied to the thread that forked, so children are
//     started from the rig's main thread only (a documented rule, checked in start());
//   - stop() sends SIGCONT (a SIGSTOPped child cannot die of SIGTERM), SIGTERM to the group,
//     waits, then SIGKILL to the group, and reaps; the destructor does the same.
// Not real-time code.
#include <sys/types.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cellguard::hil {

struct ChildOptions {
  std::vector<std::string> argv;  ///< argv[0] is the executable path
  std::vector<std::string> env;   ///< "KEY=VALUE" set on top of the rig's environment
  std::string stdout_path;        ///< "" = /dev/null
  std::string stderr_path;        ///< "" = same file as stdout
  int nice{0};                    ///< nice value for the child (0 = inherit); best effort
  int fifo_priority{0};           ///< > 0: SCHED_FIFO at this priority for the child; best effort
  /// Network namespace the child runs in: a path such as /run/netns/<name> (tests/net), ""
  /// = the rig's own. Entering it is not best effort: the child exits 125 when it fails.
  std::string netns_path{};
  /// true: the child's stdin is a pipe the parent writes with write_stdin() (control lines);
  /// false: /dev/null.
  bool stdin_pipe{false};
};

class ChildProcess {
 public:
  ChildProcess() = default;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ChildProcess(ChildProcess&& o) noexcept;
  ChildProcess& operator=(ChildProcess&& o) noexcept;
  ~ChildProcess();

  /// Forks and execs. Returns false with a reason (exec failures are seen as exit code 127 by
  /// wait()). Must be called from the thread that created the rig (see above).
  bool start(const ChildOptions& options, std::string& error);

  [[nodiscard]] pid_t pid() const noexcept { return pid_; }
  /// True while the child has not been reaped and has not exited (reaps it if it has).
  bool running();
  /// Sends sig to the child only / to its whole process group. False when not running.
  bool signal(int sig) const noexcept;
  bool signal_group(int sig) const noexcept;
  /// Waits up to timeout_ns for the child to exit and reaps it. Returns the exit code, or
  /// 128 + signal number when it was killed; nullopt on timeout.
  std::optional<int> wait(std::int64_t timeout_ns);
  /// SIGCONT + SIGTERM to the group, wait up to grace_ns, then SIGKILL to the group; reaps.
  /// Returns the exit status as wait() does.
  int stop(std::int64_t grace_ns);
  /// Exit status once reaped.
  [[nodiscard]] std::optional<int> exit_status() const noexcept { return status_; }
  /// Writes text to the child's stdin (ChildOptions::stdin_pipe). False when there is no pipe
  /// or the child closed it.
  bool write_stdin(const std::string& text) noexcept;

 private:
  void reap_status(int raw) noexcept;
  void close_stdin() noexcept;

  int stdin_fd_{-1};
  pid_t pid_{-1};
  bool reaped_{true};
  std::optional<int> status_;
};

/// Removes POSIX shared-memory segments named <prefix><pid>_... whose rig process <pid> no
/// longer exists (left behind by a rig that was killed with -9). Returns how many were removed.
int sweep_stale_segments(const std::string& prefix);

/// Descendant pids of `root` (children, grandchildren, ...), from /proc. For tests and the
/// rig's own orphan check.
[[nodiscard]] std::vector<pid_t> descendants(pid_t root);

/// True when pid exists and is not a zombie.
[[nodiscard]] bool process_alive(pid_t pid);

}  // namespace cellguard::hil
