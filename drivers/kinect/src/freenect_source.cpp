#include "cellguard/kinect/freenect_source.hpp"
#include "cellguard/rt/clock.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

extern char** environ;

#ifndef CELLGUARD_KINECT_HOST_BUILD_PATH
#define CELLGUARD_KINECT_HOST_BUILD_PATH ""
#endif

namespace cellguard::kinect {

namespace {

constexpr const char* kHostName = "cellguard-kinect-host";
constexpr std::int64_t kKillGraceNs = 300'000'000;

bool executable(const std::string& path) { return !path.empty() && ::access(path.c_str(), X_OK) == 0; }

// Moves fd above the standard descriptors and fd 3, keeping it close-on-exec, so the
// helper's dup2() onto 0..3 never collides with it.
int lift_fd(int fd) noexcept {
  if (fd < 0 || fd > 9) {
    return fd;
  }
  const int hi = fcntl(fd, F_DUPFD_CLOEXEC, 10);
  ::close(fd);
  return hi;
}

void close_fd(int& fd) noexcept {
  if (fd >= 0) {
    ::close(fd);
    fd = -1;
  }
}

}  // namespace

std::string find_host_executable(const std::string& configured) {
  if (!configured.empty()) {
    return executable(configured) ? configured : std::string{};
  }
  if (const char* env = std::getenv("CELLGUARD_KINECT_HOST"); env != nullptr && executable(env)) {
    return env;
  }
  char self[PATH_MAX] = {};
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
  if (n > 0) {
    std::string dir(self, static_cast<std::size_t>(n));
    const std::size_t slash = dir.rfind('/');
    if (slash != std::string::npos) {
      const std::string beside = dir.substr(0, slash + 1) + kHostName;
      if (executable(beside)) {
        return beside;
      }
    }
  }
  const std::string built = CELLGUARD_KINECT_HOST_BUILD_PATH;
  return executable(built) ? built : std::string{};
}

FreenectSource::FreenectSource(const SourceParams& p)
    : p_(p),
      fakenect_(p.kind == SourceKind::kFakenect),
      payload_(std::make_unique<unsigned char[]>(host::kMaxPayloadBytes)) {}

FreenectSource::~FreenectSource() { close(); }

bool FreenectSource::open() {
  close();
  clear_error();
  loaded_.clear();
  frames_ = 0;
  log_len_ = 0;
  log_tail_[0] = '\0';
  if (p_.kind != SourceKind::kFreenect && p_.kind != SourceKind::kFakenect) {
    set_error("source kind %s is not a libfreenect source", to_string(p_.kind));
    return fail_open("kinect.source.kind");
  }
  if (fakenect_) {
    std::string why;
    DumpCheckOptions opt;
    opt.max_gap_ns = p_.max_index_gap_ns;
    if (!validate_dump(p_.fakenect_dump, opt, index_, why)) {
      set_error("%s", why.c_str());
      return fail_open("kinect.source.fakenect_dump");
    }
  }
  library_ = fakenect_ ? p_.fakenect_library : p_.freenect_library;
  const char* lib_key = fakenect_ ? "kinect.source.fakenect_library" : "kinect.source.freenect_library";
  char lib_real[PATH_MAX] = {};
  if (::realpath(library_.c_str(), lib_real) == nullptr) {
    set_error("libfreenect library %s not found: %s", library_.c_str(), std::strerror(errno));
    return fail_open(lib_key);
  }
  const std::string host = find_host_executable(p_.host_executable);
  if (host.empty()) {
    set_error("helper %s not found (set kinect.source.host_executable or CELLGUARD_KINECT_HOST)", kHostName);
    return fail_open("kinect.source.host_executable");
  }

  int msg[2] = {-1, -1};
  int log[2] = {-1, -1};
  if (::pipe2(msg, O_CLOEXEC) != 0 || ::pipe2(log, O_CLOEXEC) != 0) {
    set_error("pipe: %s", std::strerror(errno));
    close_fd(msg[0]);
    close_fd(msg[1]);
    return fail_open("kinect.source.kind");
  }
  for (int* fd : {&msg[0], &msg[1], &log[0], &log[1]}) {
    *fd = lift_fd(*fd);
  }
  fcntl(msg[0], F_SETFL, O_NONBLOCK);
  fcntl(log[0], F_SETFL, O_NONBLOCK);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, log[1], 1);
  posix_spawn_file_actions_adddup2(&fa, log[1], 2);
  posix_spawn_file_actions_adddup2(&fa, msg[1], host::kFrameFd);

  // Environment: ours, with FAKENECT_PATH set for a dump and removed for a real device.
  std::vector<std::string> env_store;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    if (std::strncmp(*e, "FAKENECT_PATH=", 14) != 0) {
      env_store.emplace_back(*e);
    }
  }
  if (fakenect_) {
    env_store.push_back("FAKENECT_PATH=" + p_.fakenect_dump);
  }
  std::vector<char*> envp;
  for (auto& s : env_store) {
    envp.push_back(s.data());
  }
  envp.push_back(nullptr);

  std::string dev = std::to_string(p_.device_index);
  std::string ppid = std::to_string(static_cast<long>(::getpid()));
  std::string host_arg = host;
  std::string lib_arg = library_;
  std::string a_lib = "--lib";
  std::string a_dev = "--device";
  std::string a_ppid = "--parent-pid";
  char* argv[] = {host_arg.data(), a_lib.data(), lib_arg.data(), a_dev.data(), dev.data(),
                  a_ppid.data(), ppid.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, host.c_str(), &fa, nullptr, argv, envp.data());
  posix_spawn_file_actions_destroy(&fa);
  close_fd(msg[1]);
  close_fd(log[1]);
  if (rc != 0) {
    close_fd(msg[0]);
    close_fd(log[0]);
    set_error("cannot start %s: %s", host.c_str(), std::strerror(rc));
    return fail_open("kinect.source.host_executable");
  }
  pid_ = pid;
  msg_fd_ = msg[0];
  log_fd_ = log[0];
  hdr_got_ = 0;
  payload_got_ = 0;

  // Hello (or an error report) within the start timeout.
  const std::int64_t deadline = rt::monotonic_now_ns() + p_.start_timeout_ns;
  const Got got = pump(deadline);
  if (got == Got::kMessage && hdr_.type == host::MessageType::kHello) {
    loaded_.assign(reinterpret_cast<const char*>(payload_.get()), hdr_.payload_bytes);
    if (loaded_ != lib_real) {
      set_error("helper loaded %s instead of %s", loaded_.c_str(), lib_real);
      close();
      return fail_open(lib_key);
    }
    hdr_got_ = 0;
    payload_got_ = 0;
    return true;
  }
  if (got == Got::kMessage && hdr_.type == host::MessageType::kError) {
    const std::string text(reinterpret_cast<const char*>(payload_.get()), hdr_.payload_bytes);
    set_error("%s: %s", name(), text.c_str());
  } else if (got == Got::kNothing) {
    set_error("%s helper sent nothing within %lld ms", name(),
              static_cast<long long>(p_.start_timeout_ns / 1'000'000));
  } else {
    describe_exit("helper stopped during start-up");
  }
  close();
  return fail_open("kinect.source.start_timeout_ms");
}

void FreenectSource::append_log(const char* data, std::size_t n) noexcept {
  constexpr std::size_t kCap = sizeof(log_tail_) - 1;
  if (n >= kCap) {
    data += n - kCap;
    n = kCap;
  }
  if (log_len_ + n > kCap) {
    const std::size_t drop = log_len_ + n - kCap;
    std::memmove(log_tail_, log_tail_ + drop, log_len_ - drop);
    log_len_ -= drop;
  }
  std::memcpy(log_tail_ + log_len_, data, n);
  log_len_ += n;
  log_tail_[log_len_] = '\0';
}

void FreenectSource::drain_log() noexcept {
  if (log_fd_ < 0) {
    return;
  }
  char buf[512];
  for (;;) {
    const ssize_t r = ::read(log_fd_, buf, sizeof buf);
    if (r > 0) {
      append_log(buf, static_cast<std::size_t>(r));
      continue;
    }
    if (r == 0) {
      close_fd(log_fd_);  // helper closed its output (it exited)
    }
    return;
  }
}

FreenectSource::Got FreenectSource::pump(std::int64_t deadline_ns) {
  if (msg_fd_ < 0) {
    return Got::kClosed;
  }
  for (;;) {
    // Header first, then its payload; both may arrive in pieces.
    const std::size_t want_hdr = sizeof(host::MessageHeader);
    ssize_t r = 0;
    if (hdr_got_ < want_hdr) {
      r = ::read(msg_fd_, reinterpret_cast<unsigned char*>(&hdr_) + hdr_got_, want_hdr - hdr_got_);
      if (r > 0) {
        hdr_got_ += static_cast<std::size_t>(r);
        if (hdr_got_ == want_hdr) {
          const bool text = hdr_.type == host::MessageType::kHello || hdr_.type == host::MessageType::kError;
          const bool frame = hdr_.type == host::MessageType::kFrame;
          const bool end = hdr_.type == host::MessageType::kEnd;
          const std::uint32_t cap = text ? host::kMaxTextBytes : frame ? host::kMaxPayloadBytes : 0;
          if (hdr_.magic != host::kMagic || hdr_.version != host::kVersion || !(text || frame || end) ||
              hdr_.payload_bytes > cap) {
            set_error("%s helper broke the protocol (bad message header)", name());
            return Got::kBroken;
          }
          payload_got_ = 0;
        }
        continue;
      }
    } else if (payload_got_ < hdr_.payload_bytes) {
      r = ::read(msg_fd_, payload_.get() + payload_got_, hdr_.payload_bytes - payload_got_);
      if (r > 0) {
        payload_got_ += static_cast<std::size_t>(r);
        continue;
      }
    } else {
      return Got::kMessage;
    }
    if (r == 0) {
      drain_log();
      return Got::kClosed;
    }
    if (errno == EINTR) {
      continue;
    }
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      set_error("%s helper pipe: %s", name(), std::strerror(errno));
      return Got::kBroken;
    }
    const std::int64_t left = deadline_ns - rt::monotonic_now_ns();
    if (left <= 0) {
      drain_log();
      return Got::kNothing;
    }
    pollfd fds[2] = {{msg_fd_, POLLIN, 0}, {log_fd_, POLLIN, 0}};
    const int nfds = log_fd_ >= 0 ? 2 : 1;
    const int ms = static_cast<int>(left / 1'000'000) + 1;
    const int pr = ::poll(fds, static_cast<nfds_t>(nfds), ms);
    if (pr < 0 && errno != EINTR) {
      set_error("poll: %s", std::strerror(errno));
      return Got::kBroken;
    }
    if (nfds == 2 && (fds[1].revents & (POLLIN | POLLHUP)) != 0) {
      drain_log();
    }
  }
}

ReadStatus FreenectSource::read(DepthFrame& out, std::int64_t timeout_ns) {
  if (pid_ == 0 || msg_fd_ < 0) {
    set_error("%s source not open", name());
    return ReadStatus::kError;
  }
  const Got got = pump(rt::monotonic_now_ns() + (timeout_ns > 0 ? timeout_ns : 0));
  if (got == Got::kNothing) {
    return ReadStatus::kNoFrame;
  }
  if (got == Got::kClosed) {
    describe_exit("helper exited");
    reap(true);
    return ReadStatus::kError;
  }
  if (got == Got::kBroken) {
    reap(true);
    return ReadStatus::kError;
  }
  const host::MessageHeader h = hdr_;
  hdr_got_ = 0;
  payload_got_ = 0;
  switch (h.type) {
    case host::MessageType::kFrame: {
      ++frames_;
      out.width = h.width;
      out.height = h.height;
      out.format = DepthFormat::kRaw11;
      out.stamp_ns = h.stamp_ns;
      out.seq = h.seq;
      out.device_timestamp = h.device_timestamp;
      out.source_time_ns = 0;
      if (fakenect_ && frames_ <= index_.depth.size()) {
        out.source_time_ns = std::llround(index_.entries[index_.depth[frames_ - 1]].time_s * 1e9);
      }
      const std::size_t pixels = static_cast<std::size_t>(h.width) * h.height;
      out.oversize = pixels > DepthFrame::capacity() || pixels * 2 != h.payload_bytes;
      if (!out.oversize) {
        std::memcpy(out.data(), payload_.get(), h.payload_bytes);
      }
      return ReadStatus::kFrame;
    }
    case host::MessageType::kEnd:
      if (fakenect_) {
        return ReadStatus::kEnd;
      }
      set_error("freenect_process_events failed (%d): device lost?", h.code);
      reap(true);
      return ReadStatus::kError;
    default:
      set_error("%s helper sent an unexpected message", name());
      reap(true);
      return ReadStatus::kError;
  }
}

void FreenectSource::describe_exit(const char* what) noexcept {
  reap(false);
  // Keep the helper's own last words (fakenect prints its errors to stdout).
  const char* tail = log_tail_;
  const std::size_t n = log_len_;
  const std::size_t keep = n > 400 ? n - 400 : 0;
  char status[64] = "still running";
  if (exit_status_ >= 0) {
    if (WIFEXITED(exit_status_)) {
      std::snprintf(status, sizeof status, "exit status %d", WEXITSTATUS(exit_status_));
    } else if (WIFSIGNALED(exit_status_)) {
      std::snprintf(status, sizeof status, "killed by signal %d", WTERMSIG(exit_status_));
    }
  }
  set_error("%s %s (%s)%s%s", name(), what, status, n > 0 ? ": " : "", tail + keep);
}

void FreenectSource::reap(bool force) noexcept {
  if (pid_ <= 0) {
    return;
  }
  int st = 0;
  pid_t r = ::waitpid(pid_, &st, WNOHANG);
  if (r == 0 && force) {
    ::kill(pid_, SIGTERM);
    const std::int64_t until = rt::monotonic_now_ns() + kKillGraceNs;
    while ((r = ::waitpid(pid_, &st, WNOHANG)) == 0 && rt::monotonic_now_ns() < until) {
      rt::sleep_for_ns(5'000'000);
    }
    if (r == 0) {
      ::kill(pid_, SIGKILL);
      r = ::waitpid(pid_, &st, 0);
    }
  } else if (r == 0) {
    // Not forced: give an exiting helper a moment to be reaped so its status is known.
    const std::int64_t until = rt::monotonic_now_ns() + 100'000'000;
    while ((r = ::waitpid(pid_, &st, WNOHANG)) == 0 && rt::monotonic_now_ns() < until) {
      rt::sleep_for_ns(2'000'000);
    }
  }
  if (r == pid_) {
    exit_status_ = st;
    pid_ = 0;
  }
}

void FreenectSource::close() {
  close_fd(msg_fd_);  // the helper's next write fails: it exits by itself
  reap(true);
  close_fd(log_fd_);
  hdr_got_ = 0;
  payload_got_ = 0;
}

}  // namespace cellguard::kinect
