#include "cellguard/robot/override_monitor.hpp"

namespace cellguard::robot {

const char* to_string(StopReason r) noexcept {
  switch (r) {
    case StopReason::kNone: return "none";
    case StopReason::kNoOverride: return "no_override";
    case StopReason::kTimeout: return "override_timeout";
    case StopReason::kDeadlineMissed: return "deadline_missed";
    case StopReason::kLivelinessLost: return "liveliness_lost";
    case StopReason::kNonFinite: return "invalid_non_finite";
    case StopReason::kOutOfRange: return "invalid_out_of_range";
    case StopReason::kBadCode: return "invalid_code";
    case StopReason::kInconsistent: return "invalid_inconsistent";
    case StopReason::kSequence: return "sequence_backwards";
    case StopReason::kShutdown: return "shutdown";
    case StopReason::kSecondWriter: return "second_writer";
    case StopReason::kLate: return "override_late";
    case StopReason::kNoClock: return "clock_unknown";
  }
  return "unknown";
}

namespace {
StopReason reason_of(link::RxError e) noexcept {
  switch (e) {
    case link::RxError::kNonFinite: return StopReason::kNonFinite;
    case link::RxError::kOutOfRange: return StopReason::kOutOfRange;
    case link::RxError::kBadCode: return StopReason::kBadCode;
    case link::RxError::kInconsistent: return StopReason::kInconsistent;
    case link::RxError::kSequence: return StopReason::kSequence;
    case link::RxError::kNoClock: return StopReason::kNoClock;
    case link::RxError::kCapacity:
    case link::RxError::kNone:
    case link::RxError::kCount: break;
  }
  return StopReason::kBadCode;
}
}  // namespace

void OverrideMonitor::push_locked(const MonitorEvent& e) noexcept {
  if (ev_count_ == kMaxPendingEvents) {
    ++counters_.events_dropped;  // the state is still right; only the log line is lost
    return;
  }
  events_[(ev_head_ + ev_count_) % kMaxPendingEvents] = e;
  ++ev_count_;
}

void OverrideMonitor::stop_locked(StopReason r, std::int64_t t_ns) noexcept {
  if (state_ != MonitorState::kStopped) {
    ++counters_.protective_stops;
    push_locked({MonitorEvent::Kind::kProtectiveStop, r, t_ns, latest_.seq});
  }
  state_ = MonitorState::kStopped;
  reason_ = r;
}

void OverrideMonitor::on_sample(const link::wire::VelocityOverride& sample, std::int64_t rx_ns,
                                std::int64_t made_ns) noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  core::VelocityOverride v;
  link::RxError e = link::from_wire(sample, p_.limits, v);
  // The sequence is checked even for a rejected sample, so it becomes the new baseline.
  const link::RxError es = seq_.accept(sample.seq);
  if (e == link::RxError::kNone) e = es;
  if (e != link::RxError::kNone) {
    ++counters_.rejected;
    stop_locked(reason_of(e), rx_ns);
    return;
  }
  // Age: an override that cannot be dated, or is already past its deadline, is never applied;
  // and the robot must not keep running on the previous one either (it is older still).
  if (made_ns == kUnknownMadeNs || rx_ns - made_ns > p_.deadline_ns) {
    ++counters_.rejected;
    stop_locked(made_ns == kUnknownMadeNs ? StopReason::kNoClock : StopReason::kLate, rx_ns);
    return;
  }
  ++counters_.accepted;
  latest_ = v;
  latest_rx_ns_ = rx_ns;
  latest_made_ns_ = made_ns;
  have_latest_ = true;
  if (state_ == MonitorState::kStopped && !writer_conflict_) {
    state_ = MonitorState::kResuming;
    resuming_since_ns_ = rx_ns;
  }
}

void OverrideMonitor::on_fault(StopReason reason, std::int64_t now_ns) noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  stop_locked(reason, now_ns);
}

void OverrideMonitor::on_writer_conflict(bool conflict, std::int64_t now_ns) noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  writer_conflict_ = conflict;
  if (conflict) stop_locked(StopReason::kSecondWriter, now_ns);
}

AppliedCommand OverrideMonitor::tick(std::int64_t now_ns) noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  if (state_ != MonitorState::kStopped && now_ns - latest_made_ns_ > p_.deadline_ns) {
    stop_locked(StopReason::kTimeout, now_ns);
  }
  if (state_ == MonitorState::kResuming && now_ns - resuming_since_ns_ >= p_.resume_holdoff_ns) {
    state_ = MonitorState::kRunning;
    reason_ = StopReason::kNone;
    ++counters_.resumes;
    push_locked({MonitorEvent::Kind::kResume, StopReason::kNone, now_ns, latest_.seq});
  }
  AppliedCommand c;
  c.seq = have_latest_ ? latest_.seq : 0;
  c.source_stamp_ns = latest_.source_stamp_ns;
  c.rx_ns = latest_rx_ns_;
  c.stamp_ns = latest_.stamp_ns;
  c.made_ns = latest_made_ns_;
  if (state_ == MonitorState::kRunning) {
    c.protective_stop = false;
    c.command = latest_.command;
    c.tcp_vel_mps = latest_.tcp_vel_mps;
    c.speed_scale = latest_.speed_scale;
  }
  return c;
}

bool OverrideMonitor::pop_event(MonitorEvent& out) noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  if (ev_count_ == 0) return false;
  out = events_[ev_head_];
  ev_head_ = (ev_head_ + 1) % kMaxPendingEvents;
  --ev_count_;
  return true;
}

MonitorState OverrideMonitor::state() const noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  return state_;
}

StopReason OverrideMonitor::last_stop_reason() const noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  return reason_;
}

MonitorCounters OverrideMonitor::counters() const noexcept {
  const std::lock_guard<std::mutex> lock(mu_);
  return counters_;
}

}  // namespace cellguard::robot
