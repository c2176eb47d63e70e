#pragma once
// How far another host's CLOCK_MONOTONIC is from ours, with a hard bound on the error, from
// request/response exchanges (issue 13, SR-01, SR-15). Pure: no DDS, no clock, no threads.
//
// One exchange: we send at t1 (our clock), the peer receives at t2 and answers at t3 (its
// clock), we receive at t4. With the peer's clock = ours + offset and one-way delays d1, d2 >= 0:
//   t2 = t1 + d1 + offset,  t4 = t3 + d2 - offset
//   offset_est = ((t2 - t1) + (t3 - t4)) / 2 = offset + (d1 - d2) / 2
//   rtt        = (t4 - t1) - (t3 - t2)     = d1 + d2
// so |offset_est - offset| <= rtt / 2 whatever the asymmetry of the two delays: the bound is a
// fact, not a statistic. Between exchanges the two clocks drift apart by at most drift_ppm (a
// crystal's tolerance plus NTP-style slewing), which widens the bound by drift x age.
//
// Uses of the bound, both conservative:
//   - a remote stamp converted to our clock at its EARLIEST possible local time, so an age
//     computed from it is never too young (watchdogs, the robot's override deadline);
//   - the one-way delay of a sample, rx - (remote - offset_est), reported with +-bound.
#include <array>
#include <atomic>
#include <cstdint>

namespace cellguard::link {

/// NTP's four stamps of one exchange (t1, t4 ours; t2, t3 the peer's).
struct ClockExchange {
  std::int64_t t1_ns{0};
  std::int64_t t2_ns{0};
  std::int64_t t3_ns{0};
  std::int64_t t4_ns{0};
};

/// The peer's clock relative to ours: peer = ours + offset, |error| <= uncertainty.
struct ClockEstimate {
  bool valid{false};
  std::int64_t offset_ns{0};       ///< peer - ours
  std::int64_t uncertainty_ns{0};  ///< rtt / 2 of the exchange used + drift since it
  std::int64_t rtt_ns{0};          ///< round trip of the exchange used (minus the peer's hold)
  std::int64_t measured_ns{0};     ///< our t4 of the exchange used
  std::uint64_t exchanges{0};      ///< accepted exchanges so far
};

/// The earliest time on our clock that a peer's stamp can correspond to (ages from it are never
/// underestimated). Requires e.valid.
[[nodiscard]] constexpr std::int64_t earliest_local_ns(std::int64_t remote_ns, const ClockEstimate& e) noexcept {
  return remote_ns - e.offset_ns - e.uncertainty_ns;
}
/// The estimated time on our clock of a peer's stamp.
[[nodiscard]] constexpr std::int64_t local_ns(std::int64_t remote_ns, const ClockEstimate& e) noexcept {
  return remote_ns - e.offset_ns;
}

/// Keeps the last kWindow exchanges with one peer; the estimate is the exchange whose bound is
/// smallest now (rtt / 2 + drift x age): short round trips win, old ones fade. Exchanges older
/// than max_age_ns no longer count; with none left the estimate is invalid. Real-time safe.
class ClockFilter {
 public:
  static constexpr std::size_t kWindow = 32;
  ClockFilter() noexcept = default;
  ClockFilter(double drift_ppm, std::int64_t max_age_ns) noexcept : drift_ppm_(drift_ppm), max_age_ns_(max_age_ns) {}

  /// Adds an exchange. False (ignored) when it is inconsistent: the peer answered before it
  /// received (t3 < t2), we received before we sent (t4 < t1), or a negative round trip.
  bool add(const ClockExchange& x) noexcept;
  /// The estimate at our time now_ns.
  [[nodiscard]] ClockEstimate estimate(std::int64_t now_ns) const noexcept;
  void reset() noexcept;

 private:
  struct Entry {
    std::int64_t offset_ns;
    std::int64_t rtt_ns;
    std::int64_t t4_ns;
  };
  double drift_ppm_{500.0};
  std::int64_t max_age_ns_{5'000'000'000};
  std::array<Entry, kWindow> entries_{};
  std::size_t count_{0};
  std::size_t next_{0};
  std::uint64_t accepted_{0};
};

/// An estimate shared between threads without locks (seqlock: one writer, many readers, each
/// reader retries while a write is in progress). Real-time safe.
class SharedClockEstimate {
 public:
  void store(const ClockEstimate& e) noexcept;
  [[nodiscard]] ClockEstimate load() const noexcept;

 private:
  std::atomic<std::uint32_t> seq_{0};
  std::atomic<std::int64_t> offset_ns_{0};
  std::atomic<std::int64_t> uncertainty_ns_{0};
  std::atomic<std::int64_t> rtt_ns_{0};
  std::atomic<std::int64_t> measured_ns_{0};
  std::atomic<std::uint64_t> exchanges_{0};
  std::atomic<bool> valid_{false};
};

}  // namespace cellguard::link
