#pragma once
// The controller's publisher thread (SPEC §1): drains the control loop's output ring and writes
// safety state and velocity override to DDS with registered instances, plus diagnostics at a
// low rate. The loop never calls DDS; it pushes TickOutputs and rings the doorbell.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>

#include "cellguard/core/records.hpp"
#include "cellguard/core/supervisor.hpp"
#include "cellguard/link/doorbell.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/record_source.hpp"
#include "cellguard/link/writer.hpp"

namespace cellguard::link {

/// Controller health published on cellguard/diagnostics (wire::Diagnostics).
struct Diagnostics {
  std::int64_t stamp_ns{0};
  core::SupervisorState supervisor_state{core::SupervisorState::kStartup};
  core::InputHealth health{};
  std::uint64_t ticks{0};
  std::uint64_t deadline_misses{0};  ///< loop ticks that ended after their deadline
  std::uint64_t overruns{0};         ///< loop releases skipped because of overruns
  std::int64_t worst_cycle_ns{0};    ///< longest tick (wake-up to end) so far
  std::uint64_t protective_stops{0};
  std::uint64_t invalid_records{0};
  std::uint64_t output_rejected{0};
  std::uint64_t robot_rx_accepted{0};
  std::uint64_t robot_rx_rejected{0};
  std::int64_t robot_remote_stamp_ns{0};
  std::uint64_t ring_drops{0};
  /// Per core::StreamId: one-way delay of the newest record, its bound, the largest so far
  /// (ReceiverCounters; -1 = not known).
  std::array<std::int64_t, core::kStreamCount> stream_delay_ns{-1, -1, -1, -1};
  std::array<std::int64_t, core::kStreamCount> stream_delay_bound_ns{-1, -1, -1, -1};
  std::array<std::int64_t, core::kStreamCount> stream_delay_max_ns{-1, -1, -1, -1};
  /// Per core::StreamId: the health code of the remote node's driver (255 = no report) and its
  /// capture -> publish time (-1 = unknown), from its NodeHealth reports.
  std::array<std::uint8_t, core::kStreamCount> node_driver_health{255, 255, 255, 255};
  std::array<std::int64_t, core::kStreamCount> node_pipeline_ns{-1, -1, -1, -1};
  /// Invalid records per stream and reason (core::SupervisorCounters::invalid_by_reason).
  std::array<std::array<std::uint64_t, core::kInvalidReasonCount>, core::kStreamCount> invalid_by_reason{};
};

/// Counters of the publisher thread (readable from any thread).
struct PublisherCounters {
  std::atomic<std::uint64_t> overrides{0};     ///< overrides written
  std::atomic<std::uint64_t> states{0};        ///< safety states written
  std::atomic<std::uint64_t> diagnostics{0};
  std::atomic<std::uint64_t> write_errors{0};  ///< dds_write failures
  std::atomic<std::uint64_t> frames{0};        ///< obstacle/skeleton frames written
  std::atomic<std::uint64_t> last_override_seq{0};
};

class OutputPublisher {
 public:
  /// Fills a Diagnostics snapshot on the publisher thread; false = nothing to publish.
  using DiagnosticsFn = std::function<bool(Diagnostics&)>;

  struct Sources {
    /// The loop's output ring (a controller); nullptr on a sensor node, which publishes frames
    /// only (then no override or safety state writer exists).
    RecordSource<core::TickOutputs>* outputs{nullptr};
    RecordSource<core::ObstacleFrame>* obstacles{nullptr};  ///< frames: monitoring copy, or a node's stream
    RecordSource<core::SkeletonFrame>* skeletons{nullptr};  ///< frames: monitoring copy, or a node's stream
    /// Rung by the producers after each push: the publisher sleeps until then (lowest latency).
    /// nullptr: the publisher polls the rings every poll_ns instead.
    Doorbell* doorbell{nullptr};
    std::int64_t poll_ns{200'000};
    DiagnosticsFn diagnostics{};  ///< optional
  };

  /// Creates the writers (registered instances) per the participant's LinkParams. Start-up;
  /// throws LinkError.
  OutputPublisher(Participant& participant, Sources sources);
  OutputPublisher(const OutputPublisher&) = delete;
  OutputPublisher& operator=(const OutputPublisher&) = delete;
  ~OutputPublisher();

  /// Starts the thread (normal priority). Throws std::system_error if it cannot.
  void start();
  /// Stops the thread after it drained what is queued. Idempotent.
  void stop();

  /// After stop(): writes one protective-stop override (seq continuing the stream, reason
  /// operator stop in the safety state) and waits up to ack_timeout_ns for the readers'
  /// acknowledgements. Returns true when it was written and acknowledged.
  bool publish_final_stop(std::int64_t now_ns, std::int64_t ack_timeout_ns);

  [[nodiscard]] const PublisherCounters& counters() const noexcept { return counters_; }
  /// Writers of the override and safety state (tests, diagnostics).
  [[nodiscard]] const RegisteredWriter& override_writer() const noexcept { return override_; }

  /// Publishes one loop output (safety state if enabled, then override). Publisher thread
  /// (or the caller when the thread is not running). Allocation-free after warm-up.
  void publish(const core::TickOutputs& out) noexcept;

 private:
  void run() noexcept;
  void publish_diagnostics(std::int64_t now_ns) noexcept;

  Participant& participant_;
  Sources src_;
  RegisteredWriter override_;
  RegisteredWriter state_;
  RegisteredWriter diag_;
  RegisteredWriter obstacles_;
  RegisteredWriter skeletons_;
  PublisherCounters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::uint64_t diag_seq_{0};
  std::uint64_t last_override_seq_{0};
  core::SafetyState last_state_{};
};

}  // namespace cellguard::link
