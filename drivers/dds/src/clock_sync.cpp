#include "cellguard/link/clock_sync.hpp"

#include <ctime>
#include <random>

#include <dds/dds.h>

#include "cellguard/link/qos.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::link {

namespace {

using rt::monotonic_now_ns;

std::uint64_t random_id() {
  std::random_device rd;
  std::uint64_t id = 0;
  while (id == 0) id = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return id;
}

constexpr std::size_t kBatch = 8;

}  // namespace

ClockSync::ClockSync(Participant& participant, const ClockSyncOptions& options) : opt_(options), id_(random_id()) {
  auto reader = [&](Topic t) {
    const QosPtr q = make_qos(t, Role::kReader, participant.params());
    Entity r(check_dds(dds_create_reader(participant.subscriber(), participant.topic(t), q.get(), nullptr),
                       "dds_create_reader"));
    check_dds(dds_set_status_mask(r.get(), DDS_DATA_AVAILABLE_STATUS), "dds_set_status_mask");
    return r;
  };
  probe_reader_ = reader(Topic::kClockProbe);
  wire::ClockEcho echo{};
  echo_writer_ = RegisteredWriter(participant, Topic::kClockEcho, &echo);
  if (opt_.probe) {
    echo_reader_ = reader(Topic::kClockEcho);
    wire::ClockProbe probe{};
    probe_writer_ = RegisteredWriter(participant, Topic::kClockProbe, &probe);
  }
  waitset_ = Entity(check_dds(dds_create_waitset(participant.participant()), "dds_create_waitset"));
  stop_cond_ = Entity(check_dds(dds_create_guardcondition(participant.participant()), "dds_create_guardcondition"));
  check_dds(dds_waitset_attach(waitset_.get(), probe_reader_.get(), 0), "dds_waitset_attach");
  if (echo_reader_) check_dds(dds_waitset_attach(waitset_.get(), echo_reader_.get(), 1), "dds_waitset_attach");
  check_dds(dds_waitset_attach(waitset_.get(), stop_cond_.get(), 2), "dds_waitset_attach");
  for (Peer& p : peers_) p.filter = ClockFilter(opt_.drift_ppm, opt_.max_age_ns);
}

ClockSync::~ClockSync() {
  stop();
  if (waitset_) {
    dds_waitset_detach(waitset_.get(), probe_reader_.get());
    if (echo_reader_) dds_waitset_detach(waitset_.get(), echo_reader_.get());
    dds_waitset_detach(waitset_.get(), stop_cond_.get());
  }
}

void ClockSync::start() {
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void ClockSync::stop() {
  stop_.store(true, std::memory_order_release);
  if (stop_cond_) dds_set_guardcondition(stop_cond_.get(), true);
  if (thread_.joinable()) thread_.join();
}

ClockEstimate ClockSync::estimate(std::uint32_t stream) const noexcept {
  // Normally one peer publishes a stream. Two live ones (a restarted process whose old entry
  // has not aged out yet, or a misconfigured cell, which other checks stop) give the most
  // conservative of their estimates: the latest offset + bound, whose earliest local times
  // are the earliest of all.
  ClockEstimate best;
  for (const Peer& p : peers_) {
    if (p.id.load(std::memory_order_acquire) == 0 || (p.streams.load(std::memory_order_relaxed) & stream) == 0) {
      continue;
    }
    const ClockEstimate e = p.shared.load();
    if (!e.valid) continue;
    if (!best.valid || e.offset_ns + e.uncertainty_ns > best.offset_ns + best.uncertainty_ns) best = e;
  }
  return best;
}

ClockSync::Peer* ClockSync::peer_for(std::uint64_t id, std::uint32_t streams, std::int64_t now) noexcept {
  Peer* free_slot = nullptr;
  for (Peer& p : peers_) {
    const std::uint64_t pid = p.id.load(std::memory_order_relaxed);
    if (pid == id) {
      p.streams.store(streams, std::memory_order_relaxed);
      return &p;
    }
    if (free_slot == nullptr && (pid == 0 || !p.filter.estimate(now).valid)) free_slot = &p;  // free or aged out
  }
  if (free_slot == nullptr) return nullptr;
  free_slot->id.store(0, std::memory_order_release);
  free_slot->filter.reset();
  free_slot->shared.store(ClockEstimate{});
  free_slot->streams.store(streams, std::memory_order_relaxed);
  free_slot->id.store(id, std::memory_order_release);
  return free_slot;
}

void ClockSync::poll(std::int64_t now) noexcept {
  void* ptrs[kBatch];
  dds_sample_info_t infos[kBatch];
  {
    wire::ClockProbe probes[kBatch];
    for (std::size_t i = 0; i < kBatch; ++i) ptrs[i] = &probes[i];
    const dds_return_t n = dds_take(probe_reader_.get(), ptrs, infos, kBatch, kBatch);
    const std::int64_t t2 = monotonic_now_ns();
    for (dds_return_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (!infos[k].valid_data || probes[k].requester_id == id_) continue;
      wire::ClockEcho e{};
      e.requester_id = probes[k].requester_id;
      e.seq = probes[k].seq;
      e.t1_ns = probes[k].t1_ns;
      e.t2_ns = t2;
      e.responder_id = id_;
      e.streams = opt_.own_streams;
      e.t3_ns = monotonic_now_ns();
      if (echo_writer_.write(&e) < 0) {
        counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
      } else {
        counters_.probes_answered.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }
  if (!opt_.probe) return;
  {
    wire::ClockEcho echoes[kBatch];
    for (std::size_t i = 0; i < kBatch; ++i) ptrs[i] = &echoes[i];
    const dds_return_t n = dds_take(echo_reader_.get(), ptrs, infos, kBatch, kBatch);
    const std::int64_t t4 = monotonic_now_ns();
    for (dds_return_t i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const wire::ClockEcho& e = echoes[k];
      if (!infos[k].valid_data || e.requester_id != id_) continue;
      // Only echoes of probes this process sent, recently, with the send time it sent.
      const bool ours = e.seq >= 1 && e.seq <= seq_ && seq_ - e.seq < kSentProbes &&
                        sent_t1_[e.seq % kSentProbes] == e.t1_ns;
      Peer* p = ours ? peer_for(e.responder_id, e.streams, t4) : nullptr;
      if (p == nullptr || !p->filter.add({e.t1_ns, e.t2_ns, e.t3_ns, t4})) {
        counters_.echoes_rejected.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      counters_.echoes_accepted.fetch_add(1, std::memory_order_relaxed);
    }
  }
  if (now >= next_probe_ns_) {
    wire::ClockProbe pr{};
    pr.requester_id = id_;
    pr.seq = ++seq_;
    pr.t1_ns = monotonic_now_ns();
    sent_t1_[pr.seq % kSentProbes] = pr.t1_ns;
    if (probe_writer_.write(&pr) < 0) {
      counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
    } else {
      counters_.probes_sent.fetch_add(1, std::memory_order_relaxed);
    }
    next_probe_ns_ = now + opt_.probe_period_ns;
  }
  // Published estimates hold until the next refresh: computed for one probe period ahead, so
  // the drift allowance is never short between refreshes.
  for (Peer& p : peers_) {
    if (p.id.load(std::memory_order_relaxed) != 0) p.shared.store(p.filter.estimate(now + opt_.probe_period_ns));
  }
}

void ClockSync::run() noexcept {
  dds_attach_t triggered[3];
  while (!stop_.load(std::memory_order_acquire)) {
    const std::int64_t now = monotonic_now_ns();
    poll(now);
    const std::int64_t wait = opt_.probe ? std::max<std::int64_t>(1'000'000, next_probe_ns_ - monotonic_now_ns()) : opt_.probe_period_ns;
    (void)dds_waitset_wait(waitset_.get(), triggered, 3, wait);
  }
}

}  // namespace cellguard::link
