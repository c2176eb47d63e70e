#pragma once
// The decision model of the userspace impairment stage (cellguard-netem): for each packet,
// whether it is lost, when it leaves, and whether a copy follows it. Pure (time is passed in,
// the random numbers come from a seeded generator), so the statistics are unit-tested without
// root or a network (tests/net/test_netem_model.cpp). The kernel here has no `netem`; this is
// what stands in for it, driven by NFQUEUE (netem_main.cpp).
//
// Model:
//   - delay: uniform in [delay - jitter, delay + jitter] (never below 0). With jitter_fifo
//     (default) packets keep their order, as behind one queue: a packet never leaves before
//     the one ahead of it. Without it, jitter reorders.
//   - reordering: a packet chosen with reorder_pct is held reorder_gap_ms longer than its
//     delay and does not hold back the ones behind it, which overtake it.
//   - duplication: a packet chosen with duplicate_pct is followed by a copy duplicate_gap_ms
//     after it leaves.
//   - loss: independent, loss_pct per packet; and bursts: a two-state process in time (good /
//     bad, exponential sojourns: bursts start at burst_rate_hz on average and last
//     burst_mean_ms on average), every packet in a burst is lost.
#include <cstdint>
#include <random>
#include <string>

namespace cellguard::net {

struct ImpairParams {
  double delay_ms{0.0};
  double jitter_ms{0.0};
  bool jitter_fifo{true};
  double reorder_pct{0.0};
  double reorder_gap_ms{5.0};
  double duplicate_pct{0.0};
  double duplicate_gap_ms{0.05};
  double loss_pct{0.0};
  double burst_rate_hz{0.0};
  double burst_mean_ms{0.0};
};

/// Sets one parameter from "key=value" (keys as the field names). False with a reason for an
/// unknown key, a malformed number or a value out of range (percentages in [0, 100], times in
/// [0, 60000] ms, rates in [0, 1000] Hz).
bool set_param(ImpairParams& p, const std::string& assignment, std::string& error);
/// "delay_ms=... jitter_ms=..." (every field).
[[nodiscard]] std::string to_string(const ImpairParams& p);

struct Decision {
  bool drop{false};
  bool burst{false};        ///< dropped by a burst (drop is true too)
  std::int64_t due_ns{0};   ///< when the packet leaves (drop false)
  bool reordered{false};    ///< held back so that later packets overtake it
  bool duplicate{false};    ///< a copy leaves at dup_due_ns
  std::int64_t dup_due_ns{0};
};

class ImpairModel {
 public:
  explicit ImpairModel(std::uint64_t seed) : rng_(seed) {}
  /// New parameters from now on (packets already decided keep their decision). A burst in
  /// progress ends when bursts are switched off.
  void set(const ImpairParams& p, std::int64_t now_ns);
  [[nodiscard]] const ImpairParams& params() const noexcept { return p_; }
  /// The decision for a packet that arrives at now_ns (non-decreasing between calls).
  [[nodiscard]] Decision decide(std::int64_t now_ns);
  /// True while a burst is in progress at the last decided time.
  [[nodiscard]] bool in_burst() const noexcept { return bad_; }

 private:
  [[nodiscard]] double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  [[nodiscard]] std::int64_t exp_ns(double mean_ms);
  void advance_bursts(std::int64_t now_ns);

  ImpairParams p_{};
  std::mt19937_64 rng_;
  std::int64_t last_due_ns_{0};
  bool bad_{false};
  std::int64_t next_switch_ns_{-1};  // < 0: not scheduled
};

}  // namespace cellguard::net
