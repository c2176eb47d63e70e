#pragma once
// One running impairment stage (cellguard-netem) on one direction of a lab link: the process in
// the sending host's namespace, the iptables rule that feeds it, and its control lines. The
// stage's own JSON lines (ready, set, stats) are kept in a file, so a test can report what the
// stage did and when each change took effect (its CLOCK_MONOTONIC, the lab's common clock).
#include <signal.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cellguard/hil/process.hpp"
#include "netlab.hpp"

namespace cellguard::net {

class NetemStage {
 public:
  NetemStage() = default;
  NetemStage(const NetemStage&) = delete;
  NetemStage& operator=(const NetemStage&) = delete;
  ~NetemStage() { stop(); }

  /// Starts cellguard-netem (exe) on `from` for the packets from -> to on NFQUEUE `queue`, with
  /// the initial parameters ("delay_ms=30 ..."); waits until it has bound its queue, then
  /// diverts the link into it. log_path receives the stage's JSON lines.
  bool start(NetLab& lab, const std::string& exe, const std::string& from, const std::string& to, int queue,
             const std::string& params, std::uint64_t seed, const std::string& log_path, std::string& error) {
    lab_ = &lab;
    from_ = from;
    to_ = to;
    queue_ = queue;
    log_path_ = log_path;
    hil::ChildOptions o;
    o.argv = {exe, "--queue", std::to_string(queue), "--seed", std::to_string(seed)};
    std::string word;
    for (std::size_t i = 0; i <= params.size(); ++i) {
      if (i == params.size() || params[i] == ' ') {
        if (!word.empty()) o.argv.push_back(word);
        word.clear();
      } else {
        word += params[i];
      }
    }
    o.netns_path = lab.ns_path(from);
    o.stdin_pipe = true;
    o.fifo_priority = 65;  // it stands in for the network: above the sensors, below the robot
    o.stdout_path = log_path;
    o.stderr_path = log_path + ".err";
    if (!child_.start(o, error)) return false;
    if (!wait_for("\"event\": \"ready\"", 0, 5000)) {
      error = "cellguard-netem on " + from + " did not bind queue " + std::to_string(queue) + ": " + read_all(log_path + ".err");
      child_.stop(500'000'000);
      return false;
    }
    if (!lab.set_queue(from, to, queue, true, error)) {
      child_.stop(500'000'000);
      return false;
    }
    diverted_ = true;
    return true;
  }

  /// `set key=value ...`; waits for the stage's confirmation and returns the time it took effect.
  std::optional<std::int64_t> set(const std::string& assignments) { return command("set " + assignments); }
  /// No impairment any more (packets pass at once); returns when it took effect.
  std::optional<std::int64_t> clear() { return command("clear"); }

  /// The newest stats line after asking for one ("" on failure).
  std::string stats() {
    const std::size_t before = lines().size();
    if (!child_.write_stdin("stats\n")) return "";
    if (!wait_for("\"event\": \"stats\"", before, 2000)) return "";
    const auto l = lines();
    for (std::size_t i = l.size(); i-- > before;) {
      if (l[i].find("\"event\": \"stats\"") != std::string::npos) return l[i];
    }
    return "";
  }

  /// Takes the link out of the queue, then ends the stage (held packets are released first).
  void stop() {
    if (diverted_ && lab_ != nullptr) {
      std::string e;
      (void)lab_->set_queue(from_, to_, queue_, false, e);
      diverted_ = false;
    }
    if (child_.running()) {
      (void)child_.write_stdin("quit\n");
      if (!child_.wait(2'000'000'000)) child_.stop(500'000'000);
    }
  }

  /// Kills the stage with SIGKILL and leaves its rule in place: what a crashed stage looks like.
  void crash() {
    child_.signal(SIGKILL);
    (void)child_.wait(2'000'000'000);
  }

  [[nodiscard]] bool running() { return child_.running(); }
  [[nodiscard]] std::vector<std::string> lines() const {
    std::vector<std::string> out;
    std::ifstream f(log_path_);
    std::string l;
    while (std::getline(f, l)) out.push_back(l);
    return out;
  }

  /// Integer field "key": N of a JSON line.
  static std::optional<long long> field(const std::string& line, const std::string& key) {
    const std::string k = "\"" + key + "\": ";
    const auto p = line.find(k);
    if (p == std::string::npos) return std::nullopt;
    return std::stoll(line.substr(p + k.size()));
  }

 private:
  std::optional<std::int64_t> command(const std::string& cmd) {
    const std::size_t before = lines().size();
    if (!child_.write_stdin(cmd + "\n")) return std::nullopt;
    if (!wait_for("\"event\": \"set\"", before, 2000)) return std::nullopt;
    const auto l = lines();
    for (std::size_t i = before; i < l.size(); ++i) {
      if (l[i].find("\"event\": \"set\"") != std::string::npos) return field(l[i], "t_ns");
    }
    return std::nullopt;
  }

  bool wait_for(const std::string& needle, std::size_t from_line, int timeout_ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      const auto l = lines();
      for (std::size_t i = from_line; i < l.size(); ++i) {
        if (l[i].find(needle) != std::string::npos) return true;
      }
      if (!child_.running()) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return false;
  }

  static std::string read_all(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }

  NetLab* lab_{nullptr};
  std::string from_;
  std::string to_;
  int queue_{0};
  std::string log_path_;
  hil::ChildProcess child_;
  bool diverted_{false};
};

}  // namespace cellguard::net
