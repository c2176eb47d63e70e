#include "netlab.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <stdexcept>

namespace cellguard::net {

namespace {

constexpr const char* kPrefix = "cgnet";
constexpr const char* kSwitch = "switch";

std::string join(const std::vector<std::string>& argv) {
  std::string s;
  for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
  return s;
}

bool valid_host_name(const std::string& n) {
  if (n.empty() || n.size() > 10 || n == kSwitch) return false;
  for (const char c : n) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'))) return false;
  }
  return true;
}

bool valid_ipv4(const std::string& a) {
  static const std::regex re(R"(^(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3})$)");
  std::smatch m;
  if (!std::regex_match(a, m, re)) return false;
  for (std::size_t i = 1; i <= 4; ++i) {
    if (std::stoi(m[i].str()) > 255) return false;
  }
  return true;
}

std::string lab_prefix() {
  static std::atomic<int> counter{0};
  return std::string(kPrefix) + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

}  // namespace

std::vector<HostSpec> cell_hosts() {
  return {{"controller", "10.42.0.1"}, {"robot", "10.42.0.2"}, {"sensor", "10.42.0.3"}};
}

CmdResult run_command(const std::string& netns_path, const std::vector<std::string>& argv,
                      const std::string& stdin_text) {
  CmdResult r;
  if (argv.empty()) return r;
  int ns_fd = -1;
  if (!netns_path.empty()) {
    ns_fd = open(netns_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (ns_fd < 0) {
      r.output = netns_path + ": " + std::strerror(errno);
      return r;
    }
  }
  int out[2];
  int in[2];
  if (pipe2(out, O_CLOEXEC) != 0 || pipe2(in, O_CLOEXEC) != 0) {
    r.output = std::string("pipe: ") + std::strerror(errno);
    if (ns_fd >= 0) close(ns_fd);
    return r;
  }
  std::vector<std::string> args = argv;
  std::vector<char*> cargv;
  for (auto& a : args) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    r.output = std::string("fork: ") + std::strerror(errno);
    for (const int fd : {out[0], out[1], in[0], in[1], ns_fd}) {
      if (fd >= 0) close(fd);
    }
    return r;
  }
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (ns_fd >= 0 && setns(ns_fd, CLONE_NEWNET) != 0) {
      const char msg[] = "setns failed\n";
      (void)!write(out[1], msg, sizeof msg - 1);
      _exit(125);
    }
    dup2(in[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    execvp(cargv[0], cargv.data());
    const char msg[] = "exec failed (not installed? toolchain/setup.sh installs it)\n";
    (void)!write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  if (ns_fd >= 0) close(ns_fd);
  close(out[1]);
  close(in[0]);
  // Small inputs only (nft scripts): written before reading, well below the pipe buffer.
  sigset_t pipe_set;
  sigset_t old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  if (!stdin_text.empty()) (void)!write(in[1], stdin_text.data(), stdin_text.size());
  close(in[1]);
  const timespec zero{0, 0};
  while (sigtimedwait(&pipe_set, nullptr, &zero) == SIGPIPE) {
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  char buf[4096];
  for (;;) {
    const ssize_t n = read(out[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  close(out[0]);
  int st = 0;
  while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1;
  return r;
}

int sweep_stale_labs() {
  int removed = 0;
  DIR* d = opendir("/run/netns");
  if (d == nullptr) return 0;
  std::vector<std::string> stale;
  while (const dirent* e = readdir(d)) {
    const std::string name(e->d_name);
    if (name.rfind(kPrefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + std::strlen(kPrefix), nullptr, 10);
    if (pid <= 0) continue;
    if (kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) stale.push_back(name);
  }
  closedir(d);
  for (const auto& n : stale) {
    if (run_command("", {"ip", "netns", "del", n}).ok()) ++removed;
  }
  return removed;
}

std::unique_ptr<NetLab> NetLab::create(const std::vector<HostSpec>& hosts, std::string& error) {
  if (hosts.empty()) {
    error = "a lab needs at least one host";
    return nullptr;
  }
  for (const auto& h : hosts) {
    if (!valid_host_name(h.name)) {
      error = "host name '" + h.name + "': must be 1-10 characters a-z, 0-9 (and not 'switch')";
      return nullptr;
    }
    if (!valid_ipv4(h.address)) {
      error = "host " + h.name + ": address '" + h.address + "' is not an IPv4 address";
      return nullptr;
    }
  }
  (void)sweep_stale_labs();
  std::unique_ptr<NetLab> lab(new NetLab());
  lab->prefix_ = lab_prefix();
  lab->hosts_ = hosts;
  if (!lab->build(error)) return nullptr;  // the destructor removes what was created
  return lab;
}

NetLab::~NetLab() {
  for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
    (void)run_command("", {"ip", "netns", "del", *it});
  }
}

const HostSpec& NetLab::host(const std::string& name) const {
  for (const auto& h : hosts_) {
    if (h.name == name) return h;
  }
  throw std::invalid_argument("NetLab: no host '" + name + "'");
}

std::string NetLab::ns_name(const std::string& host) const { return prefix_ + "-" + host; }
std::string NetLab::ns_path(const std::string& host) const { return "/run/netns/" + ns_name(host); }

CmdResult NetLab::run(const std::string& host, const std::vector<std::string>& argv,
                      const std::string& stdin_text) const {
  return run_command(ns_path(host), argv, stdin_text);
}

bool NetLab::build(std::string& error) {
  auto step = [&](const std::vector<std::string>& argv, const std::string& ns = "") {
    const CmdResult r = run_command(ns.empty() ? "" : ns_path(ns), argv);
    if (!r.ok()) {
      error = "network lab: `" + join(argv) + "`" + (ns.empty() ? "" : " on " + ns) + " failed (status " +
              std::to_string(r.status) + "): " + r.output;
      if (r.output.find("Operation not permitted") != std::string::npos ||
          r.output.find("Permission denied") != std::string::npos) {
        error += " -- the network tests need root (CAP_NET_ADMIN and CAP_SYS_ADMIN)";
      }
      return false;
    }
    return true;
  };
  const std::string sw = ns_name(kSwitch);
  if (!step({"ip", "netns", "add", sw})) return false;
  created_.push_back(sw);
  if (!step({"ip", "link", "add", "br0", "type", "bridge"}, kSwitch)) return false;
  if (!step({"ip", "link", "set", "br0", "up"}, kSwitch)) return false;
  if (!step({"ip", "link", "set", "lo", "up"}, kSwitch)) return false;
  for (const HostSpec& h : hosts_) {
    const std::string ns = ns_name(h.name);
    if (!step({"ip", "netns", "add", ns})) return false;
    created_.push_back(ns);
    // The veth is created inside the host's namespace with its peer moved to the switch: it
    // never exists in this machine's own namespace.
    if (!step({"ip", "link", "add", kHostInterface, "type", "veth", "peer", "name", h.name, "netns", sw}, h.name)) {
      return false;
    }
    if (!step({"ip", "link", "set", h.name, "master", "br0"}, kSwitch)) return false;
    if (!step({"ip", "link", "set", h.name, "up"}, kSwitch)) return false;
    if (!step({"ip", "addr", "add", h.address + "/24", "dev", kHostInterface}, h.name)) return false;
    if (!step({"ip", "link", "set", kHostInterface, "up"}, h.name)) return false;
    if (!step({"ip", "link", "set", "lo", "up"}, h.name)) return false;
  }
  // Link filters on the switch (bridge family): one chain per direction of every link, so a
  // drop there is a loss in the network, invisible to the sender (a drop at the sender's own
  // egress would fail its send call instead). IPv4 only: ARP keeps working, so a fault ends
  // when the test ends it, not when a neighbour entry happens to be re-learnt.
  std::string nft = "add table bridge cgnet\n"
                    "add chain bridge cgnet links { type filter hook forward priority 0; policy accept; }\n";
  for (const HostSpec& from : hosts_) {
    for (const HostSpec& to : hosts_) {
      if (to.name == from.name) continue;
      const std::string chain = "l_" + from.name + "_" + to.name;
      nft += "add chain bridge cgnet " + chain + "\n";
      nft += "add rule bridge cgnet links iifname " + from.name + " oifname " + to.name + " ether type ip jump " +
             chain + "\n";
    }
  }
  {
    const CmdResult r = run(kSwitch, {"nft", "-f", "-"}, nft);
    if (!r.ok()) {
      error = "network lab: nftables on the switch failed: " + r.output;
      return false;
    }
  }
  // Each host must see its interface up with its address (the veth comes up with its peer).
  for (const HostSpec& h : hosts_) {
    const CmdResult r = run(h.name, {"ip", "-o", "-4", "addr", "show", "dev", kHostInterface});
    if (!r.ok() || r.output.find(h.address + "/24") == std::string::npos) {
      error = "network lab: " + h.name + " has no address " + h.address + " on " + kHostInterface + ": " + r.output;
      return false;
    }
  }
  return true;
}

bool NetLab::nft_link(const std::string& from, const std::string& to, const std::string& rule, std::string& error) {
  (void)host(from);
  (void)host(to);
  const std::string chain = "l_" + from + "_" + to;
  std::string script = "flush chain bridge cgnet " + chain + "\n";
  if (!rule.empty()) script += "add rule bridge cgnet " + chain + " " + rule + "\n";
  const CmdResult r = run(kSwitch, {"nft", "-f", "-"}, script);
  if (!r.ok()) {
    error = "nft on the switch: " + r.output;
    return false;
  }
  return true;
}

bool NetLab::set_loss(const std::string& from, const std::string& to, double percent, std::string& error) {
  if (!(percent >= 0.0 && percent <= 100.0)) {
    error = "loss must be in [0, 100] %";
    return false;
  }
  const long per10k = std::lround(percent * 100.0);
  if (per10k == 0) return nft_link(from, to, "", error);
  return nft_link(from, to, "numgen random mod 10000 < " + std::to_string(per10k) + " counter drop", error);
}

bool NetLab::set_partition(const std::string& from, const std::string& to, bool on, std::string& error) {
  return nft_link(from, to, on ? "counter drop" : "", error);
}

bool NetLab::set_queue(const std::string& from, const std::string& to, int queue, bool on, std::string& error) {
  char mark[16];
  std::snprintf(mark, sizeof mark, "0x%x", kNetemMark);
  const std::vector<std::string> rule = {"-d", host(to).address, "-m", "mark", "!", "--mark", mark,
                                         "-j", "NFQUEUE", "--queue-num", std::to_string(queue)};
  std::vector<std::string> argv = {"iptables", "-w", on ? "-A" : "-D", "OUTPUT"};
  argv.insert(argv.end(), rule.begin(), rule.end());
  const CmdResult r = run(from, argv);
  if (!r.ok()) {
    error = "iptables on " + from + ": " + r.output;
    return false;
  }
  return true;
}

std::uint64_t NetLab::dropped(const std::string& from, const std::string& to) const {
  const CmdResult r = run(kSwitch, {"nft", "list", "chain", "bridge", "cgnet", "l_" + from + "_" + to});
  static const std::regex re(R"(counter packets (\d+))");
  std::smatch m;
  if (!r.ok() || !std::regex_search(r.output, m, re)) return 0;
  return std::stoull(m[1].str());
}

}  // namespace cellguard::net
