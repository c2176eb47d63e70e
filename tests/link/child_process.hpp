#pragma once
// Child processes for the link tests: fork/exec with PR_SET_PDEATHSIG (a crashed test never
// leaves orphans), stdout captured line by line with the local CLOCK_MONOTONIC arrival time,
// killed and reaped in the destructor.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cellguard/rt/clock.hpp"

namespace cellguard::test {

inline std::int64_t mono_ns() { return rt::monotonic_now_ns(); }

/// Cyclone DDS on loopback only (auto participant index, the loopback peer, no multicast): two
/// processes on this host find each other.
inline const char* loopback_dds_config() {
  return "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces><AllowMulticast>false</AllowMulticast>"
         "</General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20"
         "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>";
}

struct Line {
  std::int64_t t_ns;
  std::string text;
};

class ChildProcess {
 public:
  /// with_stderr: the child's stderr is captured into the same lines (start-up errors).
  ChildProcess(const std::vector<std::string>& argv, const std::vector<std::string>& env = {},
               bool with_stderr = false) {
    int fds[2];
    if (pipe(fds) != 0) return;
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);  // parent died before prctl took effect
      dup2(fds[1], STDOUT_FILENO);
      if (with_stderr) dup2(fds[1], STDERR_FILENO);
      close(fds[0]);
      close(fds[1]);
      for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    fd_ = fds[0];
    reader_ = std::thread([this] { read_loop(); });
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    if (reader_.joinable()) reader_.join();
    if (fd_ >= 0) close(fd_);
  }

  [[nodiscard]] pid_t pid() const { return pid_; }
  void signal(int sig) const { kill(pid_, sig); }
  /// Waits for the exit; returns the exit status (or -signal), nullopt on timeout.
  std::optional<int> wait_exit(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_) {
        reaped_ = true;
        // Everything it wrote is read before the exit is reported (the pipe ends with it).
        if (reader_.joinable()) reader_.join();
        return WIFEXITED(st) ? WEXITSTATUS(st) : -WTERMSIG(st);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return std::nullopt;
  }

  /// First line (from index `from`) for which pred holds, waiting up to timeout.
  std::optional<Line> wait_line(const std::function<bool(const std::string&)>& pred, std::chrono::milliseconds timeout,
                                std::size_t from = 0, std::size_t* index = nullptr) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (true) {
      {
        const std::lock_guard<std::mutex> lock(mu_);
        for (std::size_t i = from; i < lines_.size(); ++i) {
          if (pred(lines_[i].text)) {
            if (index != nullptr) *index = i;
            return lines_[i];
          }
        }
      }
      if (std::chrono::steady_clock::now() >= end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  std::vector<Line> lines() {
    const std::lock_guard<std::mutex> lock(mu_);
    return lines_;
  }
  [[nodiscard]] std::size_t line_count() {
    const std::lock_guard<std::mutex> lock(mu_);
    return lines_.size();
  }

 private:
  void read_loop() {
    std::string buf;
    char chunk[4096];
    while (true) {
      const ssize_t n = read(fd_, chunk, sizeof chunk);
      if (n <= 0) break;
      const std::int64_t t = mono_ns();
      buf.append(chunk, static_cast<std::size_t>(n));
      std::size_t pos = 0;
      while ((pos = buf.find('\n')) != std::string::npos) {
        const std::lock_guard<std::mutex> lock(mu_);
        lines_.push_back({t, buf.substr(0, pos)});
        buf.erase(0, pos + 1);
      }
    }
  }

  pid_t pid_{-1};
  int fd_{-1};
  bool reaped_{false};
  std::thread reader_;
  std::mutex mu_;
  std::vector<Line> lines_;
};

/// Integer field "key": N of a JSON line (the lines are flat and machine-written).
inline std::optional<long long> json_int(const std::string& line, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const auto p = line.find(k);
  if (p == std::string::npos) return std::nullopt;
  return std::stoll(line.substr(p + k.size()));
}
/// String field "key": "value" of a JSON line.
inline std::optional<std::string> json_str(const std::string& line, const std::string& key) {
  const std::string k = "\"" + key + "\": \"";
  const auto p = line.find(k);
  if (p == std::string::npos) return std::nullopt;
  const auto e = line.find('"', p + k.size());
  return line.substr(p + k.size(), e - p - k.size());
}
inline bool is_event(const std::string& line, const char* ev) {
  return line.find(std::string("\"event\": \"") + ev + "\"") != std::string::npos;
}

}  // namespace cellguard::test
