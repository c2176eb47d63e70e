#pragma once
// Receiver threads of the controller (SPEC §1): robot state, and optionally obstacle and
// skeleton frames from remote nodes or an external tracker, from DDS into the loop's rings.
// Each sample is validated (mapping.hpp) and sequence-checked; rejected samples are counted by
// reason and never reach the loop (the loop's watchdog then sees the stream go stale, SR-01).
// Accepted records are stamped with the LOCAL CLOCK_MONOTONIC receive time, because the peer
// may be another machine whose monotonic clock means nothing here, but only while the peer's
// own stamp advances (RemoteStamper: a peer re-sending old data is seen frozen, then stale);
// the peer's stamp is kept for diagnostics, and a stamp <= 0 is rejected. With
// InputLimits::peer_clock_shared (same host or PTP) the peer's capture stamps are kept instead,
// so a delayed stream ages by its capture time. The thread beats its DriverStatus heartbeat at
// least every kBeatPeriodNs.
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "cellguard/core/records.hpp"
#include "cellguard/driver_common/driver_status.hpp"
#include "cellguard/driver_common/record_sink.hpp"
#include "cellguard/link/mapping.hpp"
#include "cellguard/link/participant.hpp"

namespace cellguard::link {

/// Heartbeat period of a receiver thread when no data arrives (waitset timeout).
inline constexpr std::int64_t kBeatPeriodNs = 5'000'000;
/// Samples taken per dds_take call.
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

  /// Starts the thread. Throws std::system_error if it cannot.
  void start();
  /// Stops and joins the thread. Idempotent.
  void stop();

  /// Takes and handles whatever is available now (the thread body's step; tests call it
  /// directly). Returns the number of samples handled.
  std::size_t poll(std::int64_t now_ns) noexcept;

  [[nodiscard]] const ReceiverCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] RxStream stream() const noexcept { return stream_; }
  [[nodiscard]] dds_entity_t reader() const noexcept { return reader_.get(); }

 private:
  void run() noexcept;
  void handle(const void* sample, std::int64_t rx_ns) noexcept;
  [[nodiscard]] RxError admit(std::uint64_t seq, std::int64_t remote_stamp_ns) noexcept;
  [[nodiscard]] std::int64_t local_stamp(std::int64_t remote_stamp_ns, std::int64_t rx_ns) noexcept;
  void reject(RxError e) noexcept;

  RxStream stream_;
  InputLimits limits_;
  driver_common::DriverStatus* status_;
  driver_common::RecordSink<core::RobotState>* robot_sink_{nullptr};
  driver_common::RecordSink<core::ObstacleFrame>* obstacle_sink_{nullptr};
  driver_common::RecordSink<core::SkeletonFrame>* skeleton_sink_{nullptr};
  Entity reader_;
  Entity waitset_;
  Entity stop_cond_;
  std::unique_ptr<unsigned char[]> samples_;  // kTakeBatch wire samples, allocated at start-up
  std::size_t sample_size_{0};
  SequenceGuard seq_;
  RemoteStamper stamper_;
  ReceiverCounters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace cellguard::link
