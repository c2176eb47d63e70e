#pragma once
// Clock probes over DDS (issue 13): every cellguard process answers probes on
// cellguard/clock_probe with an echo carrying its own receive and send times and the streams
// whose stamps it makes; a process that ages another host's stamps (the controller: robot
// state and sensor frames; the robot interface: overrides) also sends probes and keeps, per
// peer, a ClockFilter whose estimate bounds the offset between the two monotonic clocks
// (clock_estimate.hpp). Receivers read the estimate of the peer that publishes their stream
// (lock-free), to stamp records at their earliest possible local capture time and to report
// the one-way delay. One thread; start-up throws LinkError.
#include <array>
#include <atomic>
#include <cstdint>
#include <thread>

#include "cellguard/link/clock_estimate.hpp"
#include "cellguard/link/participant.hpp"
#include "cellguard/link/writer.hpp"

namespace cellguard::link {

/// The streams a process publishes (whose stamps are its clock), as bits on the wire.
enum StreamBit : std::uint32_t {
  kStreamBitOverride = 1U << 0,           ///< velocity override and safety state (controller)
  kStreamBitRobotState = 1U << 1,         ///< robot interface
  kStreamBitObstacles = 1U << 2,          ///< camera node
  kStreamBitSkeletons = 1U << 3,          ///< Kinect node
  kStreamBitExternalSkeletons = 1U << 4,  ///< an external tracker that answers probes
};

struct ClockSyncOptions {
  std::uint32_t own_streams{0};      ///< announced in every echo
  bool probe{false};                 ///< send probes (and keep estimates of the peers)
  std::int64_t probe_period_ns{100'000'000};
  /// Worst rate difference of two hosts' CLOCK_MONOTONIC between exchanges: crystals (+-100
  /// ppm) under a clock discipline that slews at most 500 ppm (ntpd; chrony with maxslewrate
  /// 500; linuxptp once locked). A deployment requirement (drivers/dds/README.md, Clocks).
  double drift_ppm{500.0};
  std::int64_t max_age_ns{5'000'000'000};  ///< exchanges older than this no longer count
};

struct ClockSyncCounters {
  std::atomic<std::uint64_t> probes_sent{0};
  std::atomic<std::uint64_t> probes_answered{0};
  std::atomic<std::uint64_t> echoes_accepted{0};
  std::atomic<std::uint64_t> echoes_rejected{0};  ///< inconsistent stamps, unknown seq, table full
  std::atomic<std::uint64_t> write_errors{0};
};

class ClockSync {
 public:
  /// Peers whose estimates are kept (a cell has a handful of processes).
  static constexpr std::size_t kMaxPeers = 8;

  ClockSync(Participant& participant, const ClockSyncOptions& options);
  ClockSync(const ClockSync&) = delete;
  ClockSync& operator=(const ClockSync&) = delete;
  ~ClockSync();

  void start();
  void stop();

  /// The estimate of the peer that publishes `stream` (a StreamBit bit): invalid when no live
  /// peer announced it; with two, the more conservative one (see clock_sync.cpp). Any thread;
  /// lock-free; real-time safe.
  [[nodiscard]] ClockEstimate estimate(std::uint32_t stream) const noexcept;
  [[nodiscard]] std::uint64_t id() const noexcept { return id_; }
  [[nodiscard]] const ClockSyncCounters& counters() const noexcept { return counters_; }

  /// One step of the thread (tests drive it directly): answers pending probes, takes echoes,
  /// sends a probe when due, refreshes the published estimates.
  void poll(std::int64_t now_ns) noexcept;

 private:
  struct Peer {
    std::atomic<std::uint64_t> id{0};       ///< 0 = free slot
    std::atomic<std::uint32_t> streams{0};
    ClockFilter filter;
    SharedClockEstimate shared;
  };
  void run() noexcept;
  Peer* peer_for(std::uint64_t id, std::uint32_t streams, std::int64_t now_ns) noexcept;

  ClockSyncOptions opt_;
  std::uint64_t id_;
  Entity probe_reader_;
  Entity echo_reader_;
  RegisteredWriter probe_writer_;
  RegisteredWriter echo_writer_;
  Entity waitset_;
  Entity stop_cond_;
  std::array<Peer, kMaxPeers> peers_{};
  /// t1 of the last probes sent, by seq: an echo counts only with the t1 this process sent
  /// (a responder that altered it could shrink the round trip and with it the bound).
  static constexpr std::size_t kSentProbes = 64;
  std::array<std::int64_t, kSentProbes> sent_t1_{};
  std::uint64_t seq_{0};
  std::int64_t next_probe_ns_{0};
  ClockSyncCounters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace cellguard::link
