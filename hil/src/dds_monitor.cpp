#include "cellguard/hil/dds_monitor.hpp"

#include <signal.h>

#include <fstream>

#include "cellguard/link/mapping.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::hil {

namespace {

template <class W>
W prototype() {
  W w{};
  return w;
}

}  // namespace

Monitor::Monitor(link::Participant& p)
    : safety_(p, link::Topic::kSafetyState), robot_(p, link::Topic::kRobotState),
      override_(p, link::Topic::kVelocityOverride) {
  overrides.reserve(1 << 16);
}

void Monitor::poll() {
  {
    const std::size_t n = safety_.take();
    const std::int64_t rx = rt::monotonic_now_ns();
    for (std::size_t i = 0; i < n; ++i) {
      if (!safety_.valid(i)) continue;
      core::SafetyState s;
      if (link::from_wire(safety_.sample(i), s) != link::RxError::kNone) continue;
      safety = s;
      safety_rx_ns = rx;
      ++safety_samples;
      if (!first_active_ns && s.mode != core::SafetyMode::kProtectiveStop) first_active_ns = rx;
    }
  }
  {
    const std::size_t n = override_.take();
    for (std::size_t i = 0; i < n; ++i) {
      if (override_.valid(i)) overrides.push_back({override_.sample(i).seq, override_.sample(i).mode});
    }
  }
  {
    const std::size_t n = robot_.take();
    for (std::size_t i = 0; i < n; ++i) {
      if (!robot_.valid(i)) continue;
      core::RobotState r;
      if (link::from_wire(robot_.sample(i), link::InputLimits{}, r) != link::RxError::kNone) continue;
      robot = r;
      ++robot_samples;
    }
  }
}

LinkRelay::LinkRelay(link::Participant& ctrl, link::Participant& robot)
    : state_in_(robot, link::Topic::kRobotState),
      override_in_(ctrl, link::Topic::kVelocityOverride) {
  const auto rs = prototype<link::wire::RobotState>();
  state_out_ = link::RegisteredWriter(ctrl, link::Topic::kRobotState, &rs);
  const auto vo = prototype<link::wire::VelocityOverride>();
  override_out_ = link::RegisteredWriter(robot, link::Topic::kVelocityOverride, &vo);
  thread_ = std::thread([this] { run(); });
}

LinkRelay::~LinkRelay() {
  stop_.store(true);
  override_in_.interrupt();
  if (thread_.joinable()) thread_.join();
}

void LinkRelay::run() {
  constexpr std::int64_t kWaitNs = 500'000;
  while (!stop_.load()) {
    (void)override_in_.wait(kWaitNs);
    std::size_t n = override_in_.take();
    for (std::size_t i = 0; i < n; ++i) {
      if (override_in_.valid(i)) (void)override_out_.write(&override_in_.sample(i));
    }
    n = state_in_.take();
    for (std::size_t i = 0; i < n; ++i) {
      if (!state_in_.valid(i) || drop_.load()) continue;
      (void)state_out_.write(&state_in_.sample(i));
      last_forward_ns_.store(rt::monotonic_now_ns());
    }
  }
}

bool RelayProcess::start(const std::string& exe, const std::string& ctrl_cfg, const std::string& robot_cfg,
                         const std::string& log_path, const std::vector<std::string>& env, int fifo_priority,
                         std::string& error) {
  log_ = log_path;
  ChildOptions o;
  o.argv = {exe, "relay", ctrl_cfg, robot_cfg};
  o.env = env;
  o.stdout_path = log_path;
  o.fifo_priority = fifo_priority;
  if (!child_.start(o, error)) return false;
  if (!wait_line("ready", 20'000'000'000, nullptr)) {
    error = "the link relay did not start (" + log_path + ")";
    return false;
  }
  return true;
}

bool RelayProcess::wait_line(const std::string& event, std::int64_t timeout_ns, std::string* line) {
  const std::string needle = "\"event\": \"" + event + "\"";
  const std::int64_t end = rt::monotonic_now_ns() + timeout_ns;
  while (rt::monotonic_now_ns() < end) {
    std::ifstream in(log_);
    std::string l;
    std::size_t k = 0;
    while (std::getline(in, l)) {
      if (k++ < lines_seen_) continue;
      lines_seen_ = k;
      if (l.find(needle) != std::string::npos) {
        if (line != nullptr) *line = l;
        return true;
      }
    }
    if (!child_.running()) return false;
    rt::sleep_for_ns(1'000'000);
  }
  return false;
}

void RelayProcess::drop_robot_state(bool on) {
  if (!child_.signal(on ? SIGUSR1 : SIGUSR2)) return;
  std::string line;
  if (on) last_forward_ns_ = 0;
  if (wait_line("drop", 1'000'000'000, &line) && on) {
    const std::string k = "\"last_forward_ns\": ";
    const auto p = line.find(k);
    if (p != std::string::npos) last_forward_ns_ = std::stoll(line.substr(p + k.size()));
  }
}

void RelayProcess::stop() { (void)child_.stop(2'000'000'000); }

}  // namespace cellguard::hil
