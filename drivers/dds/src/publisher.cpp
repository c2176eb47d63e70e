#include "cellguard/link/publisher.hpp"

#include "dds/dds.h"

#include <ctime>

#include "cellguard/link/mapping.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::link {

namespace {
// Wake at least this often with nothing queued, for diagnostics and shutdown.
constexpr std::int64_t kIdleWakeNs = 10'000'000;
}  // namespace

OutputPublisher::OutputPublisher(Participant& participant, Sources sources)
    : participant_(participant), src_(std::move(sources)) {
  // A controller publishes its loop's outputs; a sensor node (no loop) only frames.
  if (src_.outputs == nullptr && src_.obstacles == nullptr && src_.skeletons == nullptr) {
    throw LinkError("OutputPublisher: nothing to publish (no output and no frame source)");
  }
  if (src_.doorbell == nullptr && !(src_.poll_ns > 0 && src_.poll_ns <= 10'000'000)) {
    throw LinkError("OutputPublisher: without a doorbell, poll_ns must be in (0, 10 ms]");
  }
  const LinkParams& p = participant_.params();
  if (src_.outputs != nullptr) {
    wire::VelocityOverride vo{};
    override_ = RegisteredWriter(participant_, Topic::kVelocityOverride, &vo);
  }
  if (src_.outputs != nullptr && p.publish_safety_state) {
    wire::SafetyState ss{};
    state_ = RegisteredWriter(participant_, Topic::kSafetyState, &ss);
  }
  if (p.diagnostics_period_ns > 0 && src_.diagnostics) {
    wire::Diagnostics d{};
    diag_ = RegisteredWriter(participant_, Topic::kDiagnostics, &d);
  }
  if (p.publish_obstacles && src_.obstacles != nullptr) {
    // Heap, once: the frame samples are too large for the stack of every caller.
    auto f = std::make_unique<wire::ObstacleFrame>();
    obstacles_ = RegisteredWriter(participant_, Topic::kObstacles, f.get());
  }
  if (p.publish_skeletons && src_.skeletons != nullptr) {
    auto f = std::make_unique<wire::SkeletonFrame>();
    skeletons_ = RegisteredWriter(participant_, Topic::kSkeletons, f.get());
  }
}

OutputPublisher::~OutputPublisher() { stop(); }

void OutputPublisher::start() {
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void OutputPublisher::stop() {
  stop_.store(true, std::memory_order_release);
  if (src_.doorbell != nullptr) src_.doorbell->ring();
  if (thread_.joinable()) thread_.join();
}

void OutputPublisher::publish(const core::TickOutputs& out) noexcept {
  if (state_) {
    wire::SafetyState s{};
    to_wire(out.state, s);
    if (state_.write(&s) < 0) {
      counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
    } else {
      counters_.states.fetch_add(1, std::memory_order_relaxed);
    }
  }
  wire::VelocityOverride o{};
  to_wire(out.command, o);
  if (override_.write(&o) < 0) {
    counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
  } else {
    counters_.overrides.fetch_add(1, std::memory_order_relaxed);
  }
  last_state_ = out.state;
  last_override_seq_ = out.command.seq;
  counters_.last_override_seq.store(out.command.seq, std::memory_order_relaxed);
}

void OutputPublisher::publish_diagnostics(std::int64_t t_ns) noexcept {
  Diagnostics d;
  if (!src_.diagnostics || !src_.diagnostics(d)) return;
  wire::Diagnostics w{};
  w.stamp_ns = d.stamp_ns != 0 ? d.stamp_ns : t_ns;
  w.seq = ++diag_seq_;
  w.supervisor_state = static_cast<std::uint8_t>(d.supervisor_state);
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    w.stream_health[i] = static_cast<std::uint8_t>(d.health.stream[i]);
  }
  w.faults = d.health.faults;
  w.ticks = d.ticks;
  w.deadline_misses = d.deadline_misses;
  w.overruns = d.overruns;
  w.worst_cycle_ns = d.worst_cycle_ns;
  w.protective_stops = d.protective_stops;
  w.invalid_records = d.invalid_records;
  w.output_rejected = d.output_rejected;
  w.robot_rx_accepted = d.robot_rx_accepted;
  w.robot_rx_rejected = d.robot_rx_rejected;
  w.robot_remote_stamp_ns = d.robot_remote_stamp_ns;
  w.overrides_published = counters_.overrides.load(std::memory_order_relaxed);
  w.publish_errors = counters_.write_errors.load(std::memory_order_relaxed);
  w.ring_drops = d.ring_drops;
  for (std::size_t i = 0; i < core::kStreamCount; ++i) {
    w.stream_delay_ns[i] = d.stream_delay_ns[i];
    w.stream_delay_bound_ns[i] = d.stream_delay_bound_ns[i];
    w.stream_delay_max_ns[i] = d.stream_delay_max_ns[i];
    w.node_driver_health[i] = d.node_driver_health[i];
    w.node_pipeline_ns[i] = d.node_pipeline_ns[i];
  }
  static_assert(sizeof w.invalid_by_reason / sizeof w.invalid_by_reason[0] == core::kStreamCount * core::kInvalidReasonCount);
  for (std::size_t s = 0; s < core::kStreamCount; ++s) {
    for (std::size_t r = 0; r < core::kInvalidReasonCount; ++r) {
      w.invalid_by_reason[s * core::kInvalidReasonCount + r] = d.invalid_by_reason[s][r];
    }
  }
  if (diag_.write(&w) < 0) {
    counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
  } else {
    counters_.diagnostics.fetch_add(1, std::memory_order_relaxed);
  }
}

void OutputPublisher::run() noexcept {
  const std::int64_t diag_period = participant_.params().diagnostics_period_ns;
  std::int64_t next_diag = rt::monotonic_now_ns() + diag_period;
  // Frame samples live here for the thread's life: allocated once, before the loop.
  auto obstacle_wire = std::make_unique<wire::ObstacleFrame>();
  auto skeleton_wire = std::make_unique<wire::SkeletonFrame>();
  auto obstacle = std::make_unique<core::ObstacleFrame>();
  auto skeleton = std::make_unique<core::SkeletonFrame>();
  core::TickOutputs out;
  while (true) {
    const std::uint32_t seen = src_.doorbell != nullptr ? src_.doorbell->count() : 0U;
    bool any = false;
    while (src_.outputs != nullptr && src_.outputs->try_pop(out)) {
      publish(out);
      any = true;
    }
    if (src_.obstacles != nullptr) {
      while (src_.obstacles->try_pop(*obstacle)) {
        if (obstacles_) {
          to_wire(*obstacle, *obstacle_wire);
          if (obstacles_.write(obstacle_wire.get()) < 0) {
            counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
          } else {
            counters_.frames.fetch_add(1, std::memory_order_relaxed);
          }
        }
        any = true;
      }
    }
    if (src_.skeletons != nullptr) {
      while (src_.skeletons->try_pop(*skeleton)) {
        if (skeletons_) {
          to_wire(*skeleton, *skeleton_wire);
          if (skeletons_.write(skeleton_wire.get()) < 0) {
            counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
          } else {
            counters_.frames.fetch_add(1, std::memory_order_relaxed);
          }
        }
        any = true;
      }
    }
    const std::int64_t t = rt::monotonic_now_ns();
    if (diag_ && t >= next_diag) {
      publish_diagnostics(t);
      next_diag = t + diag_period;
    }
    if (stop_.load(std::memory_order_acquire)) {
      // Drain whatever the loop pushed before it stopped, then leave.
      while (src_.outputs != nullptr && src_.outputs->try_pop(out)) publish(out);
      return;
    }
    if (!any) {
      if (src_.doorbell != nullptr) {
        src_.doorbell->wait(seen, kIdleWakeNs);
      } else {
        rt::sleep_for_ns(src_.poll_ns);
      }
    }
  }
}

bool OutputPublisher::publish_final_stop(std::int64_t t_ns, std::int64_t ack_timeout_ns) {
  if (!override_) return false;  // a sensor node commands nothing
  core::TickOutputs out;
  out.state = last_state_;
  out.state.stamp_ns = t_ns;
  out.state.seq = last_state_.seq + 1;
  out.state.mode = core::SafetyMode::kProtectiveStop;
  out.state.reasons |= core::kReasonOperatorStop;
  out.command.stamp_ns = t_ns;
  out.command.seq = last_override_seq_ + 1;
  out.command.command = core::OverrideCommand::kStop;
  out.command.mode = core::SafetyMode::kProtectiveStop;
  out.command.speed_scale = 0.0;
  out.command.tcp_vel_mps = {};
  const std::uint64_t errors_before = counters_.write_errors.load(std::memory_order_relaxed);
  publish(out);
  const bool written = counters_.write_errors.load(std::memory_order_relaxed) == errors_before;
  const bool acked = override_.wait_for_acks(ack_timeout_ns) == DDS_RETCODE_OK;
  return written && acked;
}

}  // namespace cellguard::link
