#include "cellguard/link/clock_estimate.hpp"

#include <cmath>
#include <limits>

namespace cellguard::link {

bool ClockFilter::add(const ClockExchange& x) noexcept {
  if (x.t3_ns < x.t2_ns || x.t4_ns < x.t1_ns) return false;
  const std::int64_t rtt = (x.t4_ns - x.t1_ns) - (x.t3_ns - x.t2_ns);
  if (rtt < 0) return false;
  // ((t2 - t1) + (t3 - t4)) / 2 without overflow for any plausible monotonic stamps.
  const std::int64_t offset = ((x.t2_ns - x.t1_ns) + (x.t3_ns - x.t4_ns)) / 2;
  entries_[next_] = {offset, rtt, x.t4_ns};
  next_ = (next_ + 1) % kWindow;
  if (count_ < kWindow) ++count_;
  ++accepted_;
  return true;
}

ClockEstimate ClockFilter::estimate(std::int64_t now_ns) const noexcept {
  ClockEstimate best;
  best.exchanges = accepted_;
  std::int64_t best_bound = std::numeric_limits<std::int64_t>::max();
  for (std::size_t i = 0; i < count_; ++i) {
    const Entry& e = entries_[i];
    const std::int64_t age = now_ns - e.t4_ns;
    if (age > max_age_ns_) continue;
    const std::int64_t drift =
        age > 0 ? static_cast<std::int64_t>(std::ceil(static_cast<double>(age) * drift_ppm_ * 1e-6)) : 0;
    // rtt / 2 rounded up: the bound must hold for odd round trips too.
    const std::int64_t bound = (e.rtt_ns + 1) / 2 + drift;
    if (bound < best_bound) {
      best_bound = bound;
      best.valid = true;
      best.offset_ns = e.offset_ns;
      best.uncertainty_ns = bound;
      best.rtt_ns = e.rtt_ns;
      best.measured_ns = e.t4_ns;
    }
  }
  return best;
}

void ClockFilter::reset() noexcept {
  count_ = 0;
  next_ = 0;
}

// A seqlock without fences (GCC refuses atomic_thread_fence under -fsanitize=thread): each word is
// stored with release, so a reader that sees any new word also sees the odd sequence number
// stored before it; each word is loaded with acquire, so the sequence re-check after them cannot
// be hoisted above them (the pattern of the shared-memory frame transport). One writer.
void SharedClockEstimate::store(const ClockEstimate& e) noexcept {
  const std::uint32_t s = seq_.load(std::memory_order_relaxed);
  seq_.store(s + 1, std::memory_order_relaxed);  // odd: a write in progress
  offset_ns_.store(e.offset_ns, std::memory_order_release);
  uncertainty_ns_.store(e.uncertainty_ns, std::memory_order_release);
  rtt_ns_.store(e.rtt_ns, std::memory_order_release);
  measured_ns_.store(e.measured_ns, std::memory_order_release);
  exchanges_.store(e.exchanges, std::memory_order_release);
  valid_.store(e.valid, std::memory_order_release);
  seq_.store(s + 2, std::memory_order_release);
}

ClockEstimate SharedClockEstimate::load() const noexcept {
  ClockEstimate e;
  for (;;) {
    const std::uint32_t s0 = seq_.load(std::memory_order_acquire);
    if ((s0 & 1U) != 0) continue;
    e.offset_ns = offset_ns_.load(std::memory_order_acquire);
    e.uncertainty_ns = uncertainty_ns_.load(std::memory_order_acquire);
    e.rtt_ns = rtt_ns_.load(std::memory_order_acquire);
    e.measured_ns = measured_ns_.load(std::memory_order_acquire);
    e.exchanges = exchanges_.load(std::memory_order_acquire);
    e.valid = valid_.load(std::memory_order_acquire);
    if (seq_.load(std::memory_order_relaxed) == s0) return e;
  }
}

}  // namespace cellguard::link
