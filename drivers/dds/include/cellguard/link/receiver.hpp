#pragma once
// Receiver threads of the controller (SPEC §1): robot state, and optionally obstacle and
// skeleton frames from remote nodes or an external tracker, from DDS into the loop's rings.
// Each sample is validated (mapping.hpp) and sequence-checked; a rejected sample is counted by
// reason and reaches the loop as a rejection marker in the same ring (core::rejection_marker):
// the supervisor marks the stream invalid at its next tick and stops (SR-01, issue 15).
// Accepted records are stamped with the LOCAL CLOCK_MONOTONIC receive time, because the peer
// may be another machine whose monotonic clock means nothing here, but only while the peer's
// own stamp advances (RemoteStamper: a peer re-sending old data is seen frozen, then stale);
// the peer's stamp is kept for diagnostics, and a stamp <= 0 is rejected. With
// InputLimits::peer_clock_shared (same host or PTP) the peer's capture stamps are kept instead,
// so a delayed stream ages by its capture time. With a clock estimate of the peer's host
// (set_clock: ClockSync, issue 13) records are stamped at the earliest local time their capture
// can have been -- the network and the peer's own pipeline delay count towards their age, as on
// a shared clock, within the estimate's bound -- and the one-way delay is kept for the
// diagnostics; a stream that requires the estimate rejects records until there is one
// (no_clock). The thread beats its DriverStatus heartbeat at least every kBeatPeriodNs.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "cellguard/core/records.hpp"
#include "cellguard/driver_common/driver_status.hpp"
#include "cellguard/driver_common/record_sink.hpp"
#include "cellguard/link/clock_sync.hpp"
#include "cellguard/link/mapping.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/wire.hpp"

namespace cellguard::link {

/// Heartbeat period of a receiver thread when no data arrives (waitset timeout).
inline constexpr std::int64_t kBeatPeriodNs = 5'000'000;
/// Samples taken per batch.
inline constexpr std::size_t kTakeBatch = 8;

/// Counters of one receiver (readable from any thread).
struct ReceiverCounters {
  std::atomic<std::uint64_t> accepted{0};
  std::array<std::atomic<std::uint64_t>, kRxErrorCount> rejected{};  ///< by RxError
  std::atomic<std::uint64_t> sink_full{0};          ///< accepted but the ring was full
  std::atomic<std::uint64_t> deadline_missed{0};    ///< DDS requested-deadline-missed events
  std::atomic<std::uint64_t> lost{0};               ///< DDS sample-lost count
  std::atomic<std::int64_t> last_remote_stamp_ns{0};  ///< peer's stamp of the newest accepted
  std::atomic<std::int64_t> last_rx_ns{0};          ///< local receive time of the newest
  /// One-way delay of the newest accepted record, its receipt - its stamp on our clock (the
  /// peer's network and pipeline delay), -1 when its host's clock is not known (stamped on
  /// receipt); with the bound of the clock estimate (+-).
  std::atomic<std::int64_t> last_delay_ns{-1};
  std::atomic<std::int64_t> delay_bound_ns{-1};
  std::atomic<std::int64_t> max_delay_ns{-1};       ///< largest last_delay_ns so far
  std::atomic<std::uint64_t> stamped_on_receipt{0};  ///< records stamped without an estimate

  [[nodiscard]] std::uint64_t rejected_total() const noexcept;
};

/// Which stream a receiver feeds.
enum class RxStream : std::uint8_t { kRobotState, kObstacles, kSkeletons, kExternalSkeletons };

class Receiver {
 public:
  /// Creates the reader (topic per stream) and the waitset. Start-up; throws LinkError.
  /// Sinks must outlive the receiver; status may be nullptr.
  Receiver(Participant& participant, RxStream stream, const InputLimits& limits,
           driver_common::DriverStatus* status);
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;
  ~Receiver();

  void set_sink(driver_common::RecordSink<core::RobotState>* sink) noexcept { robot_sink_ = sink; }
  void set_sink(driver_common::RecordSink<core::ObstacleFrame>* sink) noexcept { obstacle_sink_ = sink; }
  void set_sink(driver_common::RecordSink<core::SkeletonFrame>* sink) noexcept { skeleton_sink_ = sink; }
  /// Dates the peer's stamps with the estimate of the host publishing `stream_bit` (a
  /// link::StreamBit). required: records are rejected (no_clock) while there is none; else
  /// they are stamped on receipt meanwhile (a third-party peer that does not answer probes).
  /// Before start(). Ignored under InputLimits::peer_clock_shared.
  void set_clock(const ClockSync* clock, std::uint32_t stream_bit, bool required) noexcept {
    clock_ = clock;
    clock_stream_ = stream_bit;
    clock_required_ = required;
  }

  /// Starts the thread. Throws std::system_error if it cannot.
  void start();
  /// Stops and joins the thread. Idempotent.
  void stop();

  /// Takes and handles whatever is available now (the thread body's step; tests call it
  /// directly). Returns the number of samples handled.
  std::size_t poll(std::int64_t now_ns) noexcept;

  [[nodiscard]] const ReceiverCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] RxStream stream() const noexcept { return stream_; }
  [[nodiscard]] EntityHandle reader() const noexcept { return base().entity(); }

 private:
  [[nodiscard]] ReaderBase& base() const noexcept;
  template <class Wire, class Record>
  std::size_t drain(TypedReader<Wire, kTakeBatch>& r, driver_common::RecordSink<Record>* sink) noexcept;
  template <class Wire, class Record>
  void handle(const Wire& w, std::int64_t rx_ns, driver_common::RecordSink<Record>* sink) noexcept;
  void run() noexcept;
  [[nodiscard]] RxError admit(std::uint64_t seq, std::int64_t remote_stamp_ns) noexcept;
  /// The local stamp of a record, or false when it cannot be dated (required clock).
  [[nodiscard]] bool local_stamp(std::int64_t remote_stamp_ns, std::int64_t rx_ns, std::int64_t& out) noexcept;
  /// Counts the rejection and pushes the stream's rejection marker (core::rejection_marker).
  template <class Record>
  void reject(RxError e, std::int64_t rx_ns, driver_common::RecordSink<Record>* sink) noexcept;

  RxStream stream_;
  InputLimits limits_;
  driver_common::DriverStatus* status_;
  driver_common::RecordSink<core::RobotState>* robot_sink_{nullptr};
  driver_common::RecordSink<core::ObstacleFrame>* obstacle_sink_{nullptr};
  driver_common::RecordSink<core::SkeletonFrame>* skeleton_sink_{nullptr};
  const ClockSync* clock_{nullptr};
  std::uint32_t clock_stream_{0};
  bool clock_required_{false};
  // The one reader of this stream's type (the others stay empty); allocated at start-up.
  std::unique_ptr<TypedReader<wire::RobotState, kTakeBatch>> robot_reader_;
  std::unique_ptr<TypedReader<wire::ObstacleFrame, kTakeBatch>> obstacle_reader_;
  std::unique_ptr<TypedReader<wire::SkeletonFrame, kTakeBatch>> skeleton_reader_;
  SequenceGuard seq_;
  RemoteStamper stamper_;
  ReceiverCounters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace cellguard::link
