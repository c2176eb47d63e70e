#include "cellguard/rt/watchdog.hpp"

#include "cellguard/core/time.hpp"

namespace cellguard::rt {

void StreamWatchdog::configure(const StreamWatchdogConfig& c) noexcept {
  cfg_ = c;
  seen_ = false;
  frozen_ = false;
  out_of_order_ = false;
  bad_stamp_ = false;
  last_seq_ = 0;
  last_stamp_ns_ = 0;
  counters_ = {};
}

RecordVerdict StreamWatchdog::observe(std::uint64_t seq, std::int64_t stamp_ns, std::int64_t now_ns) noexcept {
  ++counters_.received;
  if (stamp_ns <= 0 || stamp_ns > core::sat_add_ns(now_ns, cfg_.future_tolerance_ns)) {
    // Not a capture time of this clock. Never adopted as the reference: a far-future stamp
    // would make every later correct record look out of order, a negative one would make the
    // age overflow. The stream is invalid until a record with a plausible stamp arrives.
    ++counters_.bad_stamp;
    bad_stamp_ = true;
    return RecordVerdict::kOutOfOrder;
  }
  bad_stamp_ = false;
  if (!seen_) {
    seen_ = true;
    last_seq_ = seq;
    last_stamp_ns_ = stamp_ns;
    return RecordVerdict::kFresh;
  }
  if (seq == last_seq_ && stamp_ns == last_stamp_ns_) {
    // The same record again (a producer re-sending its last frame): not new information.
    ++counters_.duplicates;
    frozen_ = true;
    return RecordVerdict::kDuplicate;
  }
  if (seq < last_seq_ || stamp_ns < last_stamp_ns_ || seq == last_seq_) {
    // Like the supervisor, keep the newest valid reference: a producer that restarts its
    // sequence stays invalid until it exceeds what it sent before (drivers must not reset seq).
    ++counters_.out_of_order;
    out_of_order_ = true;
    return RecordVerdict::kOutOfOrder;
  }
  out_of_order_ = false;
  last_seq_ = seq;
  if (stamp_ns == last_stamp_ns_) {
    ++counters_.stamp_stuck;
    frozen_ = true;
    return RecordVerdict::kStampStuck;
  }
  last_stamp_ns_ = stamp_ns;
  frozen_ = false;
  return RecordVerdict::kFresh;
}

core::StreamHealth StreamWatchdog::evaluate(std::int64_t now_ns) const noexcept {
  using core::StreamHealth;
  if (!cfg_.enabled) {
    return StreamHealth::kDisabled;
  }
  if (bad_stamp_) {
    return StreamHealth::kInvalid;
  }
  if (!seen_) {
    return StreamHealth::kMissing;
  }
  if (out_of_order_ || last_stamp_ns_ > core::sat_add_ns(now_ns, cfg_.future_tolerance_ns)) {
    return StreamHealth::kInvalid;
  }
  if (core::sat_sub_ns(now_ns, last_stamp_ns_) > cfg_.max_age_ns) {
    return StreamHealth::kStale;
  }
  if (frozen_) {
    return StreamHealth::kFrozen;
  }
  return StreamHealth::kOk;
}

HeartbeatVerdict check_heartbeat(const HeartbeatSample& s, std::int64_t now_ns, std::int64_t timeout_ns,
                                 std::int64_t grace_start_ns) noexcept {
  if (s.state == HeartbeatState::kStopped) {
    return HeartbeatVerdict::kStopped;
  }
  if (s.state == HeartbeatState::kFailed) {
    return HeartbeatVerdict::kFailed;
  }
  const std::int64_t ref = s.last_beat_ns > grace_start_ns ? s.last_beat_ns : grace_start_ns;
  return core::sat_sub_ns(now_ns, ref) > timeout_ns ? HeartbeatVerdict::kSilent : HeartbeatVerdict::kAlive;
}

}  // namespace cellguard::rt
