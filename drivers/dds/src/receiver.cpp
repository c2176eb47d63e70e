#include "cellguard/link/receiver.hpp"

#include <ctime>

#include "cellguard/link/qos.hpp"

namespace cellguard::link {

namespace {

std::int64_t now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

Topic topic_of(RxStream s) noexcept {
  switch (s) {
    case RxStream::kRobotState: return Topic::kRobotState;
    case RxStream::kObstacles: return Topic::kObstacles;
    case RxStream::kSkeletons: return Topic::kSkeletons;
    case RxStream::kExternalSkeletons: return Topic::kExternalSkeletons;
  }
  return Topic::kRobotState;
}

std::size_t sample_size_of(RxStream s) noexcept {
  switch (s) {
    case RxStream::kRobotState: return sizeof(wire::RobotState);
    case RxStream::kObstacles: return sizeof(wire::ObstacleFrame);
    case RxStream::kSkeletons:
    case RxStream::kExternalSkeletons: return sizeof(wire::SkeletonFrame);
  }
  return 0;
}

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
  const QosPtr q = make_qos(t, Role::kReader, participant.params());
  reader_ = Entity(check_dds(dds_create_reader(participant.subscriber(), participant.topic(t), q.get(), nullptr),
                             "dds_create_reader"));
  check_dds(dds_set_status_mask(reader_.get(), DDS_DATA_AVAILABLE_STATUS | DDS_REQUESTED_DEADLINE_MISSED_STATUS |
                                                   DDS_SAMPLE_LOST_STATUS),
            "dds_set_status_mask");
  waitset_ = Entity(check_dds(dds_create_waitset(participant.participant()), "dds_create_waitset"));
  stop_cond_ = Entity(check_dds(dds_create_guardcondition(participant.participant()), "dds_create_guardcondition"));
  check_dds(dds_waitset_attach(waitset_.get(), reader_.get(), 0), "dds_waitset_attach");
  check_dds(dds_waitset_attach(waitset_.get(), stop_cond_.get(), 1), "dds_waitset_attach");
  sample_size_ = sample_size_of(stream);
  samples_ = std::make_unique<unsigned char[]>(sample_size_ * kTakeBatch);
  if (status_ != nullptr) {
    status_->set_health(driver_common::DriverHealth::kNotReady, driver_common::DriverReason::kStarting);
  }
}

Receiver::~Receiver() {
  stop();
  // Detach before the entities go (order of member destruction is reverse declaration).
  if (waitset_) {
    dds_waitset_detach(waitset_.get(), reader_.get());
    dds_waitset_detach(waitset_.get(), stop_cond_.get());
  }
}

void Receiver::start() {
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void Receiver::stop() {
  stop_.store(true, std::memory_order_release);
  if (stop_cond_) dds_set_guardcondition(stop_cond_.get(), true);
  if (thread_.joinable()) thread_.join();
}

void Receiver::reject(RxError e) noexcept {
  counters_.rejected[static_cast<std::size_t>(e)].fetch_add(1, std::memory_order_relaxed);
  if (status_ != nullptr) status_->add_error();
}

RxError Receiver::admit(std::uint64_t seq, std::int64_t remote_stamp_ns) noexcept {
  // CLOCK_MONOTONIC stamps are positive: zero or negative is a broken peer, not a time.
  if (remote_stamp_ns <= 0) return RxError::kOutOfRange;
  const RxError e = seq_.accept(seq);
  if (e != RxError::kNone) stamper_.reset();  // a restarted peer's clock may restart too
  return e;
}

std::int64_t Receiver::local_stamp(std::int64_t remote_stamp_ns, std::int64_t rx_ns) noexcept {
  // Shared clock: keep the capture stamp (a late but steady stream is seen as stale). Else the
  // watchdog's clock is ours: stamp on receipt while the peer's stamp advances (RemoteStamper).
  return limits_.peer_clock_shared ? remote_stamp_ns : stamper_.stamp(remote_stamp_ns, rx_ns);
}

void Receiver::handle(const void* sample, std::int64_t rx_ns) noexcept {
  bool pushed = false;
  std::int64_t remote_stamp = 0;
  switch (stream_) {
    case RxStream::kRobotState: {
      const auto& w = *static_cast<const wire::RobotState*>(sample);
      core::RobotState r;
      if (const RxError e = from_wire(w, limits_, r); e != RxError::kNone) return reject(e);
      if (const RxError e = admit(w.seq, r.stamp_ns); e != RxError::kNone) return reject(e);
      remote_stamp = r.stamp_ns;
      r.stamp_ns = local_stamp(r.stamp_ns, rx_ns);
      pushed = robot_sink_ != nullptr && robot_sink_->try_push(r);
      break;
    }
    case RxStream::kObstacles: {
      const auto& w = *static_cast<const wire::ObstacleFrame*>(sample);
      core::ObstacleFrame f;
      if (const RxError e = from_wire(w, limits_, f); e != RxError::kNone) return reject(e);
      if (const RxError e = admit(w.seq, f.stamp_ns); e != RxError::kNone) return reject(e);
      remote_stamp = f.stamp_ns;
      f.stamp_ns = local_stamp(f.stamp_ns, rx_ns);
      pushed = obstacle_sink_ != nullptr && obstacle_sink_->try_push(f);
      break;
    }
    case RxStream::kSkeletons:
    case RxStream::kExternalSkeletons: {
      const auto& w = *static_cast<const wire::SkeletonFrame*>(sample);
      core::SkeletonFrame f;
      if (const RxError e = from_wire(w, limits_, f); e != RxError::kNone) return reject(e);
      if (const RxError e = admit(w.seq, f.stamp_ns); e != RxError::kNone) return reject(e);
      remote_stamp = f.stamp_ns;
      f.stamp_ns = local_stamp(f.stamp_ns, rx_ns);
      pushed = skeleton_sink_ != nullptr && skeleton_sink_->try_push(f);
      break;
    }
  }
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

std::size_t Receiver::poll(std::int64_t now) noexcept {
  (void)now;
  std::size_t handled = 0;
  void* ptrs[kTakeBatch];
  dds_sample_info_t infos[kTakeBatch];
  while (true) {
    for (std::size_t i = 0; i < kTakeBatch; ++i) ptrs[i] = samples_.get() + i * sample_size_;
    const dds_return_t n = dds_take(reader_.get(), ptrs, infos, kTakeBatch, kTakeBatch);
    if (n <= 0) break;
    // One receive time for the batch (they were all waiting when we woke); RemoteStamper keeps
    // the local stamps strictly increasing within it.
    const std::int64_t rx = now_ns();
    for (dds_return_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (infos[k].valid_data) {
        handle(ptrs[k], rx);
        ++handled;
      }
    }
    if (static_cast<std::size_t>(n) < kTakeBatch) break;
  }
  dds_requested_deadline_missed_status_t dl{};
  if (dds_get_requested_deadline_missed_status(reader_.get(), &dl) == DDS_RETCODE_OK && dl.total_count_change > 0) {
    counters_.deadline_missed.fetch_add(static_cast<std::uint64_t>(dl.total_count_change), std::memory_order_relaxed);
  }
  dds_sample_lost_status_t lost{};
  if (dds_get_sample_lost_status(reader_.get(), &lost) == DDS_RETCODE_OK && lost.total_count_change > 0) {
    counters_.lost.fetch_add(static_cast<std::uint64_t>(lost.total_count_change), std::memory_order_relaxed);
  }
  return handled;
}

void Receiver::run() noexcept {
  dds_attach_t triggered[2];
  while (!stop_.load(std::memory_order_acquire)) {
    if (status_ != nullptr) status_->beat(now_ns());
    (void)dds_waitset_wait(waitset_.get(), triggered, 2, kBeatPeriodNs);
    if (stop_.load(std::memory_order_acquire)) break;
    poll(now_ns());
  }
  if (status_ != nullptr) {
    status_->set_health(driver_common::DriverHealth::kUnhealthy, driver_common::DriverReason::kStopped);
  }
}

}  // namespace cellguard::link
