#include "cellguard/hil/faults.hpp"

#include <signal.h>

#include <limits>

#include "cellguard/hil/dds_monitor.hpp"
#include "cellguard/hil/process.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::hil {

bool is_sensor_fault(FaultKind k) noexcept {
  return k == FaultKind::kDrop || k == FaultKind::kFreeze || k == FaultKind::kDelay || k == FaultKind::kCorrupt;
}

// ---- sensor faults ------------------------------------------------------------------------------

SensorFaults::SensorFaults(const Scenario& s, StreamSel stream) : scenario_(s), log_(s.faults.size()) {
  for (std::size_t i = 0; i < s.faults.size(); ++i) {
    if (is_sensor_fault(s.faults[i].kind) && s.faults[i].stream == stream) index_.push_back(i);
  }
  active_.assign(index_.size(), false);
}

FrameAction SensorFaults::frame(double ts, std::int64_t now_ns, std::int64_t last_good_ns) {
  FrameAction action;
  const FaultSpec* winner = nullptr;
  const std::lock_guard<std::mutex> lock(mu_);
  for (std::size_t k = 0; k < index_.size(); ++k) {
    const std::size_t i = index_[k];
    const FaultSpec& f = scenario_.faults[i];
    const double end = f.duration_s > 0.0 ? f.t_s + f.duration_s : std::numeric_limits<double>::infinity();
    const bool on = ts >= f.t_s && ts < end;
    InjectedFault& e = log_[i];
    if (on && !active_[k] && !e.injected) {
      e.injected = true;
      e.t_ns = now_ns;
      e.reference_ns = last_good_ns;
      if (last_good_ns == 0) e.note = "no good frame was delivered before the fault";
    }
    if (!on && active_[k]) {
      if (e.injected && e.end_ns == 0) e.end_ns = now_ns;
      // Frames still in flight when a delay ends are lost: delivering them after newer ones
      // would be a stream going back in time, a different fault.
      if (f.kind == FaultKind::kDelay) action.drop_held = true;
    }
    active_[k] = on;
    if (on && winner == nullptr) winner = &f;
  }
  if (winner != nullptr) {
    switch (winner->kind) {
      case FaultKind::kDrop: action.kind = FrameAction::Kind::kDrop; break;
      case FaultKind::kFreeze: action.kind = FrameAction::Kind::kFreeze; break;
      case FaultKind::kCorrupt: action.kind = FrameAction::Kind::kCorrupt; break;
      case FaultKind::kDelay:
        action.kind = FrameAction::Kind::kDelay;
        action.delay_ms = winner->delay_ms;
        break;
      default: break;
    }
  }
  return action;
}

std::vector<InjectedFault> SensorFaults::injected() const {
  const std::lock_guard<std::mutex> lock(mu_);
  return log_;
}

// ---- controller, link and lighting faults -------------------------------------------------------

ProcessFaults::ProcessFaults(const Scenario& s)
    : scenario_(s), log_(s.faults.size()), started_(s.faults.size(), false), ended_(s.faults.size(), false) {
  for (std::size_t i = 0; i < s.faults.size(); ++i) log_[i].spec = s.faults[i];
}

void ProcessFaults::step(double ts, std::int64_t t0_ns, ChildProcess& controller, RelayProcess* relay) {
  for (std::size_t i = 0; i < scenario_.faults.size(); ++i) {
    const FaultSpec& f = scenario_.faults[i];
    InjectedFault& pf = log_[i];
    if (!started_[i] && ts >= f.t_s) {
      started_[i] = true;
      switch (f.kind) {
        case FaultKind::kKillController:
          pf.injected = controller.signal(SIGKILL);
          pf.t_ns = pf.reference_ns = rt::monotonic_now_ns();
          controller_faulted_ = true;
          if (!pf.injected) pf.note = "the controller was not running";
          break;
        case FaultKind::kHangController:
          pf.injected = controller.signal(SIGSTOP);
          pf.t_ns = pf.reference_ns = rt::monotonic_now_ns();
          // A hang that ends (SIGCONT) must leave a controller that recovers and exits
          // cleanly; one that does not end is torn down by the rig.
          controller_faulted_ = controller_faulted_ || f.duration_s <= 0.0;
          controller_paused_ = true;
          if (!pf.injected) pf.note = "the controller was not running";
          break;
        case FaultKind::kRobotStateLoss:
          if (relay != nullptr) relay->drop_robot_state(true);
          pf.t_ns = rt::monotonic_now_ns();
          pf.reference_ns = relay != nullptr ? relay->last_state_forwarded_ns() : 0;
          pf.injected = pf.reference_ns != 0;
          if (!pf.injected) pf.note = "no robot state had been relayed yet";
          break;
        case FaultKind::kLighting:
          // Applied by the renderer through Scenario::light_gain; recorded here.
          pf.injected = true;
          pf.t_ns = pf.reference_ns = t0_ns + static_cast<std::int64_t>(f.t_s * 1e9);
          break;
        default:
          break;  // sensor faults: the feeders inject and record them
      }
    }
    const bool has_end = f.duration_s > 0.0;
    if (started_[i] && !ended_[i] && has_end && ts >= f.t_s + f.duration_s) {
      ended_[i] = true;
      if (f.kind == FaultKind::kHangController) {
        controller.signal(SIGCONT);
        controller_paused_ = false;
        pf.end_ns = rt::monotonic_now_ns();
      } else if (f.kind == FaultKind::kRobotStateLoss) {
        if (relay != nullptr) relay->drop_robot_state(false);
        pf.end_ns = rt::monotonic_now_ns();
      }
    }
  }
}

std::vector<InjectedFault> merge_faults(const Scenario& s, const std::vector<InjectedFault>& camera,
                                        const std::vector<InjectedFault>& kinect,
                                        const std::vector<InjectedFault>& process) {
  std::vector<InjectedFault> out;
  for (std::size_t i = 0; i < s.faults.size(); ++i) {
    const FaultSpec& f = s.faults[i];
    InjectedFault inj;
    if (is_sensor_fault(f.kind)) {
      const auto& src = f.stream == StreamSel::kCamera ? camera : kinect;
      if (i < src.size()) inj = src[i];
    } else if (i < process.size()) {
      inj = process[i];
    }
    inj.spec = f;
    if (!inj.injected && inj.note.empty()) inj.note = "the scenario ended before the fault's time";
    out.push_back(inj);
  }
  return out;
}

}  // namespace cellguard::hil
