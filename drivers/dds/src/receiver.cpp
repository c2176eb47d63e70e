#include "cellguard/link/receiver.hpp"

#include <algorithm>

#include "cellguard/rt/clock.hpp"

namespace cellguard::link {

namespace {

using rt::monotonic_now_ns;

Topic topic_of(RxStream s) noexcept {
  switch (s) {
    case RxStream::kRobotState: return Topic::kRobotState;
    case RxStream::kObstacles: return Topic::kObstacles;
    case RxStream::kSkeletons: return Topic::kSkeletons;
    case RxStream::kExternalSkeletons: return Topic::kExternalSkeletons;
  }
  return Topic::kRobotState;
}

constexpr std::uint32_t kWatch = kWatchDeadline | kWatchSampleLost;

}  // namespace

std::uint64_t ReceiverCounters::rejected_total() const noexcept {
  std::uint64_t n = 0;
  for (const auto& r : rejected) n += r.load(std::memory_order_relaxed);
  return n;
}

Receiver::Receiver(Participant& participant, RxStream stream, const InputLimits& limits,
                   driver_common::DriverStatus* status)
    : stream_(stream), limits_(limits), status_(status) {
  const Topic t = topic_of(stream);
  switch (stream) {
    case RxStream::kRobotState:
      robot_reader_ = std::make_unique<TypedReader<wire::RobotState, kTakeBatch>>(participant, t, kWatch);
      break;
    case RxStream::kObstacles:
      obstacle_reader_ = std::make_unique<TypedReader<wire::ObstacleFrame, kTakeBatch>>(participant, t, kWatch);
      break;
    case RxStream::kSkeletons:
    case RxStream::kExternalSkeletons:
      skeleton_reader_ = std::make_unique<TypedReader<wire::SkeletonFrame, kTakeBatch>>(participant, t, kWatch);
      break;
  }
  if (status_ != nullptr) {
    status_->set_health(driver_common::DriverHealth::kNotReady, driver_common::DriverReason::kStarting);
  }
}

Receiver::~Receiver() { stop(); }

ReaderBase& Receiver::base() const noexcept {
  if (robot_reader_) return *robot_reader_;
  if (obstacle_reader_) return *obstacle_reader_;
  return *skeleton_reader_;
}

void Receiver::start() {
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void Receiver::stop() {
  stop_.store(true, std::memory_order_release);
  base().interrupt();
  if (thread_.joinable()) thread_.join();
}

template <class Record>
void Receiver::reject(RxError e, std::int64_t rx_ns, driver_common::RecordSink<Record>* sink) noexcept {
  counters_.rejected[static_cast<std::size_t>(e)].fetch_add(1, std::memory_order_relaxed);
  if (status_ != nullptr) status_->add_error();
  // The rejection travels on to the loop as a marker in the same ring (SR-01, issue 15): the
  // supervisor marks the stream invalid and stops, as for any invalid record it checks itself.
  const bool pushed = sink != nullptr && sink->try_push(core::rejection_marker<Record>(invalid_reason_of(e), rx_ns));
  if (!pushed) {
    counters_.sink_full.fetch_add(1, std::memory_order_relaxed);
    if (status_ != nullptr) status_->add_drop();
  }
}

RxError Receiver::admit(std::uint64_t seq, std::int64_t remote_stamp_ns) noexcept {
  // CLOCK_MONOTONIC stamps are positive: zero or negative is a broken peer, not a time.
  if (remote_stamp_ns <= 0) return RxError::kOutOfRange;
  const RxError e = seq_.accept(seq);
  if (e != RxError::kNone) stamper_.reset();  // a restarted peer's clock may restart too
  return e;
}

bool Receiver::local_stamp(std::int64_t remote_stamp_ns, std::int64_t rx_ns, std::int64_t& out) noexcept {
  // Shared clock: keep the capture stamp (a late but steady stream is seen as stale).
  if (limits_.peer_clock_shared) {
    out = remote_stamp_ns;
    return true;
  }
  // Else the watchdog's clock is ours. With an estimate of the peer's clock: the earliest local
  // time the capture can have been (never after the receipt), so the age includes the network
  // and the peer's pipeline. Without one: on receipt, or not at all when the stream requires
  // it. Either way only while the peer's stamp advances (RemoteStamper).
  std::int64_t local = rx_ns;
  const ClockEstimate est = clock_ != nullptr ? clock_->estimate(clock_stream_) : ClockEstimate{};
  if (est.valid) {
    local = std::min(rx_ns, earliest_local_ns(remote_stamp_ns, est));
    const std::int64_t delay = rx_ns - local_ns(remote_stamp_ns, est);
    counters_.last_delay_ns.store(delay, std::memory_order_relaxed);
    counters_.delay_bound_ns.store(est.uncertainty_ns, std::memory_order_relaxed);
    if (delay > counters_.max_delay_ns.load(std::memory_order_relaxed)) {
      counters_.max_delay_ns.store(delay, std::memory_order_relaxed);
    }
  } else if (clock_ != nullptr && clock_required_) {
    return false;
  } else {
    counters_.last_delay_ns.store(-1, std::memory_order_relaxed);
    counters_.delay_bound_ns.store(-1, std::memory_order_relaxed);
    counters_.stamped_on_receipt.fetch_add(1, std::memory_order_relaxed);
  }
  out = stamper_.stamp(remote_stamp_ns, local);
  return true;
}

template <class Wire, class Record>
void Receiver::handle(const Wire& w, std::int64_t rx_ns, driver_common::RecordSink<Record>* sink) noexcept {
  Record r;
  if (const RxError e = from_wire(w, limits_, r); e != RxError::kNone) return reject(e, rx_ns, sink);
  if (const RxError e = admit(w.seq, r.stamp_ns); e != RxError::kNone) return reject(e, rx_ns, sink);
  const std::int64_t remote_stamp = r.stamp_ns;
  if (!local_stamp(r.stamp_ns, rx_ns, r.stamp_ns)) return reject(RxError::kNoClock, rx_ns, sink);
  const bool pushed = sink != nullptr && sink->try_push(r);
  counters_.accepted.fetch_add(1, std::memory_order_relaxed);
  counters_.last_remote_stamp_ns.store(remote_stamp, std::memory_order_relaxed);
  counters_.last_rx_ns.store(rx_ns, std::memory_order_relaxed);
  if (status_ != nullptr) {
    status_->add_frame();
    status_->set_health(driver_common::DriverHealth::kOk, driver_common::DriverReason::kNone);
  }
  if (!pushed) {
    counters_.sink_full.fetch_add(1, std::memory_order_relaxed);
    if (status_ != nullptr) status_->add_drop();
  }
}

template <class Wire, class Record>
std::size_t Receiver::drain(TypedReader<Wire, kTakeBatch>& r, driver_common::RecordSink<Record>* sink) noexcept {
  std::size_t handled = 0;
  for (;;) {
    const std::size_t n = r.take();
    if (n == 0) break;
    // One receive time for the batch (they were all waiting when we woke); RemoteStamper keeps
    // the local stamps strictly increasing within it.
    const std::int64_t rx = monotonic_now_ns();
    for (std::size_t i = 0; i < n; ++i) {
      if (r.valid(i)) {
        handle(r.sample(i), rx, sink);
        ++handled;
      }
    }
    if (n < kTakeBatch) break;
  }
  return handled;
}

std::size_t Receiver::poll(std::int64_t now) noexcept {
  (void)now;
  std::size_t handled = 0;
  if (robot_reader_) handled = drain(*robot_reader_, robot_sink_);
  if (obstacle_reader_) handled = drain(*obstacle_reader_, obstacle_sink_);
  if (skeleton_reader_) handled = drain(*skeleton_reader_, skeleton_sink_);
  const ReaderEvents ev = base().take_events();
  if (ev.deadline_missed > 0) counters_.deadline_missed.fetch_add(ev.deadline_missed, std::memory_order_relaxed);
  if (ev.samples_lost > 0) counters_.lost.fetch_add(ev.samples_lost, std::memory_order_relaxed);
  return handled;
}

void Receiver::run() noexcept {
  ReaderBase& r = base();
  while (!stop_.load(std::memory_order_acquire)) {
    if (status_ != nullptr) status_->beat(monotonic_now_ns());
    (void)r.wait(kBeatPeriodNs);
    if (stop_.load(std::memory_order_acquire)) break;
    poll(monotonic_now_ns());
  }
  if (status_ != nullptr) {
    status_->set_health(driver_common::DriverHealth::kUnhealthy, driver_common::DriverReason::kStopped);
  }
}

}  // namespace cellguard::link
