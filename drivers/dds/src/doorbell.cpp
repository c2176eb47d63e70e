#include "cellguard/link/doorbell.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <ctime>

namespace cellguard::link {

namespace {
long futex(std::atomic<std::uint32_t>* addr, int op, std::uint32_t val, const timespec* ts) noexcept {
  // std::atomic<uint32_t> is layout-compatible with uint32_t (lock-free, asserted below).
  return syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(addr), op, val, ts, nullptr, 0);
}
static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
}  // namespace

void Doorbell::ring() noexcept {
  // Both seq_cst: the store-load pair (count_ then sleeping_ here, sleeping_ then count_ in
  // wait()) needs a single total order, or ring() could miss a publisher about to sleep.
  count_.fetch_add(1, std::memory_order_seq_cst);
  if (sleeping_.load(std::memory_order_seq_cst) != 0) {
    futex(&count_, FUTEX_WAKE_PRIVATE, 1, nullptr);
  }
}

void Doorbell::wait(std::uint32_t seen, std::int64_t timeout_ns) noexcept {
  sleeping_.store(1, std::memory_order_seq_cst);
  if (count_.load(std::memory_order_seq_cst) == seen) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(timeout_ns % 1'000'000'000);
    // Returns at once (EAGAIN) when count_ changed since the check: no lost wake-up.
    futex(&count_, FUTEX_WAIT_PRIVATE, seen, &ts);
  }
  sleeping_.store(0, std::memory_order_relaxed);
}

}  // namespace cellguard::link
