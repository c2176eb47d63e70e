#include "cellguard/hil/process.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <pthread.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include "cellguard/rt/clock.hpp"

extern char** environ;

namespace cellguard::hil {

namespace {

void sleep_ms(long ms) { rt::sleep_for_ns(static_cast<std::int64_t>(ms) * 1'000'000); }

// The thread that forks must outlive the children (PR_SET_PDEATHSIG fires when it exits).
// The main thread's tid equals the pid.
bool on_main_thread() { return static_cast<pid_t>(syscall(SYS_gettid)) == getpid(); }

}  // namespace

ChildProcess::ChildProcess(ChildProcess&& o) noexcept
    : stdin_fd_(o.stdin_fd_), pid_(o.pid_), reaped_(o.reaped_), status_(o.status_) {
  o.stdin_fd_ = -1;
  o.pid_ = -1;
  o.reaped_ = true;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& o) noexcept {
  if (this != &o) {
    if (!reaped_) (void)stop(200'000'000);
    close_stdin();
    stdin_fd_ = o.stdin_fd_;
    o.stdin_fd_ = -1;
    pid_ = o.pid_;
    reaped_ = o.reaped_;
    status_ = o.status_;
    o.pid_ = -1;
    o.reaped_ = true;
  }
  return *this;
}

ChildProcess::~ChildProcess() {
  if (!reaped_) (void)stop(500'000'000);
  close_stdin();
}

void ChildProcess::close_stdin() noexcept {
  if (stdin_fd_ >= 0) close(stdin_fd_);
  stdin_fd_ = -1;
}

bool ChildProcess::write_stdin(const std::string& text) noexcept {
  if (stdin_fd_ < 0) return false;
  // A child that closed its stdin must not kill the parent with SIGPIPE: blocked for the
  // write, a pending one consumed after it (EPIPE is the answer instead).
  sigset_t pipe_set;
  sigset_t old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  std::size_t done = 0;
  bool ok = true;
  while (done < text.size()) {
    const ssize_t n = ::write(stdin_fd_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      ok = false;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (!ok) {
    const timespec zero{0, 0};
    while (sigtimedwait(&pipe_set, nullptr, &zero) == SIGPIPE) {
    }
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  return ok;
}

bool ChildProcess::start(const ChildOptions& opt, std::string& error) {
  if (!reaped_) {
    error = "child already running";
    return false;
  }
  if (opt.argv.empty()) {
    error = "no executable";
    return false;
  }
  if (!on_main_thread()) {
    error = "children must be started from the main thread (PR_SET_PDEATHSIG is per thread)";
    return false;
  }
  // Everything the child needs is prepared before fork(): after it only async-signal-safe calls.
  std::map<std::string, std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string kv(*e);
    const auto eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (const std::string& kv : opt.env) {
    const auto eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  std::vector<std::string> env_strings;
  env_strings.reserve(env.size());
  for (const auto& [k, v] : env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> args = opt.argv;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string out_path = opt.stdout_path.empty() ? "/dev/null" : opt.stdout_path;
  const std::string err_path = opt.stderr_path.empty() ? out_path : opt.stderr_path;
  const bool same_file = err_path == out_path;
  int netns_fd = -1;
  if (!opt.netns_path.empty()) {
    netns_fd = open(opt.netns_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (netns_fd < 0) {
      error = "network namespace " + opt.netns_path + ": " + std::strerror(errno);
      return false;
    }
  }
  int in_pipe[2] = {-1, -1};
  if (opt.stdin_pipe && pipe2(in_pipe, O_CLOEXEC) != 0) {
    error = std::string("pipe: ") + std::strerror(errno);
    if (netns_fd >= 0) close(netns_fd);
    return false;
  }

  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    error = std::string("fork: ") + std::strerror(errno);
    if (netns_fd >= 0) close(netns_fd);
    if (in_pipe[0] >= 0) {
      close(in_pipe[0]);
      close(in_pipe[1]);
    }
    return false;
  }
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the rig died before prctl took effect
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (const int s : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGCHLD}) ::signal(s, SIG_DFL);
    // Scheduling of the child (best effort: refused without the privilege, which is fine).
    if (opt.nice != 0) setpriority(PRIO_PROCESS, 0, opt.nice);
    if (opt.fifo_priority > 0) {
      sched_param sp{};
      sp.sched_priority = opt.fifo_priority;
      sched_setscheduler(0, SCHED_FIFO, &sp);
    }
    // Entering the namespace is not best effort: a child on the wrong network is a wrong test.
    if (netns_fd >= 0 && setns(netns_fd, CLONE_NEWNET) != 0) _exit(125);
    const int in = in_pipe[0] >= 0 ? in_pipe[0] : open("/dev/null", O_RDONLY);
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    const int err = same_file ? out : open(err_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (in < 0 || out < 0 || err < 0) _exit(126);
    dup2(in, STDIN_FILENO);
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    // No inherited descriptors (the rig's DDS sockets, shared-memory fds).
    if (syscall(SYS_close_range, 3U, ~0U, 0U) != 0) {
      for (int fd = 3; fd < 4096; ++fd) close(fd);
    }
    execve(argv[0], argv.data(), envp.data());
    _exit(127);
  }
  setpgid(pid, pid);  // also from the parent: no window where a signal to the group misses it
  if (netns_fd >= 0) close(netns_fd);
  close_stdin();
  if (in_pipe[0] >= 0) {
    close(in_pipe[0]);
    stdin_fd_ = in_pipe[1];
  }
  pid_ = pid;
  reaped_ = false;
  status_.reset();
  return true;
}

void ChildProcess::reap_status(int raw) noexcept {
  reaped_ = true;
  if (WIFEXITED(raw)) {
    status_ = WEXITSTATUS(raw);
  } else if (WIFSIGNALED(raw)) {
    status_ = 128 + WTERMSIG(raw);
  } else {
    status_ = -1;
  }
}

bool ChildProcess::running() {
  if (reaped_) return false;
  int raw = 0;
  const pid_t r = waitpid(pid_, &raw, WNOHANG);
  if (r == pid_) {
    reap_status(raw);
    return false;
  }
  if (r < 0 && errno == ECHILD) {
    reaped_ = true;
    status_ = -1;
    return false;
  }
  return true;
}

bool ChildProcess::signal(int sig) const noexcept { return !reaped_ && kill(pid_, sig) == 0; }

bool ChildProcess::signal_group(int sig) const noexcept { return pid_ > 0 && kill(-pid_, sig) == 0; }

std::optional<int> ChildProcess::wait(std::int64_t timeout_ns) {
  const std::int64_t end = rt::monotonic_now_ns() + timeout_ns;
  for (;;) {
    if (!running()) return status_;
    if (rt::monotonic_now_ns() >= end) return std::nullopt;
    sleep_ms(2);
  }
}

int ChildProcess::stop(std::int64_t grace_ns) {
  if (pid_ <= 0) return status_.value_or(-1);
  if (!reaped_) {
    signal_group(SIGCONT);
    signal_group(SIGTERM);
    if (!wait(grace_ns)) {
      signal_group(SIGKILL);
      (void)wait(2'000'000'000);
    }
  }
  // The leader is gone; make sure nothing else of its group survives (helpers it started).
  signal_group(SIGKILL);
  return status_.value_or(-1);
}

int sweep_stale_segments(const std::string& prefix) {
  int removed = 0;
  DIR* d = opendir("/dev/shm");
  if (d == nullptr) return 0;
  while (const dirent* e = readdir(d)) {
    const std::string name(e->d_name);
    if (name.rfind(prefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0) continue;
    if (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      if (shm_unlink(("/" + name).c_str()) == 0) ++removed;
    }
  }
  closedir(d);
  return removed;
}

namespace {

// /proc/<pid>/stat: "pid (comm) state ppid ..."; comm may contain spaces and parentheses.
bool read_stat(pid_t pid, char& state, pid_t& ppid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(f, line)) return false;
  const auto close = line.rfind(')');
  if (close == std::string::npos) return false;
  std::istringstream rest(line.substr(close + 1));
  long pp = 0;
  rest >> state >> pp;
  ppid = static_cast<pid_t>(pp);
  return static_cast<bool>(rest);
}

}  // namespace

std::vector<pid_t> descendants(pid_t root) {
  std::multimap<pid_t, pid_t> children;
  DIR* d = opendir("/proc");
  if (d == nullptr) return {};
  while (const dirent* e = readdir(d)) {
    char* end = nullptr;
    const long pid = std::strtol(e->d_name, &end, 10);
    if (pid <= 0 || end == nullptr || *end != '\0') continue;
    char state = 0;
    pid_t ppid = 0;
    if (read_stat(static_cast<pid_t>(pid), state, ppid)) children.emplace(ppid, static_cast<pid_t>(pid));
  }
  closedir(d);
  std::vector<pid_t> out;
  std::vector<pid_t> todo{root};
  while (!todo.empty()) {
    const pid_t p = todo.back();
    todo.pop_back();
    const auto range = children.equal_range(p);
    for (auto it = range.first; it != range.second; ++it) {
      out.push_back(it->second);
      todo.push_back(it->second);
    }
  }
  return out;
}

bool process_alive(pid_t pid) {
  char state = 0;
  pid_t ppid = 0;
  if (!read_stat(pid, state, ppid)) return false;
  return state != 'Z' && state != 'X';
}

}  // namespace cellguard::hil
