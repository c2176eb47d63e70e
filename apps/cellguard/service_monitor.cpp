#include "cellguard/service_monitor.hpp"

#include <cstdio>

#include "cellguard/rt/clock.hpp"
#include "cellguard/rt/names.hpp"
#include "cellguard/service/systemd.hpp"

namespace cellguard::app {

namespace {

constexpr std::int64_t kPollNs = 20'000'000;

std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%llx", static_cast<unsigned long long>(v));
  return b;
}

}  // namespace

void ServiceMonitor::start() {
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
}

void ServiceMonitor::stop(const char* why) {
  if (!thread_.joinable()) return;
  stop_.store(true);
  thread_.join();
  service::notify_stopping(std::string("stopping (") + why + ")");
}

void ServiceMonitor::run() noexcept {
  const std::int64_t wd_ns = service::watchdog_period_ns();
  bool ready = false;
  bool have_mode = false;
  core::SafetyMode mode = core::SafetyMode::kProtectiveStop;
  std::uint64_t reasons = 0;
  std::uint64_t pinged_tick = 0;
  std::int64_t last_ping_ns = 0;
  char rbuf[512];
  char fbuf[256];
  while (!stop_.load(std::memory_order_relaxed)) {
    rt::sleep_for_ns(kPollNs);
    rt::LoopStatus st;
    if (!runtime_.loop().read_status(st)) continue;  // no tick yet
    const std::int64_t now = rt::monotonic_now_ns();
    const rt::LoopCounters& c = runtime_.runner().evidence().counters;
    const std::uint64_t tick = c.ticks.load(std::memory_order_relaxed);
    const std::int64_t last_tick_ns = c.last_tick_ns.load(std::memory_order_relaxed);
    const char* mode_name = rt::to_string(st.mode);
    const char* reason_text = rt::format_reasons(st.reasons, rbuf, sizeof rbuf);

    if (!ready) {
      service::notify_ready(std::string("loop running, mode ") + mode_name);
      ready = true;
    }
    // The watchdog is fed from the loop's progress, not from this thread's: a loop that stopped
    // ticking (hung, dead) starves it. Ping at half the period, as sd_watchdog_enabled(3) asks.
    if (wd_ns > 0 && now - last_ping_ns >= wd_ns / 2 && tick > pinged_tick && now - last_tick_ns < wd_ns / 2) {
      service::notify_watchdog();
      pinged_tick = tick;
      last_ping_ns = now;
    }
    const bool stopped = st.mode == core::SafetyMode::kProtectiveStop;
    if (!have_mode || st.mode != mode || (stopped && st.reasons != reasons)) {
      const std::string tick_text = std::to_string(st.tick);
      const char* faults = rt::format_faults(st.faults, fbuf, sizeof fbuf);
      if (stopped) {
        (void)service::journal_event("cellguard", 4, std::string("protective stop: ") + reason_text,
                                     {{"CELLGUARD_EVENT", "protective_stop"},
                                      {"CELLGUARD_MODE", mode_name},
                                      {"CELLGUARD_REASONS", reason_text},
                                      {"CELLGUARD_REASON_BITS", hex(st.reasons)},
                                      {"CELLGUARD_FAULTS", faults},
                                      {"CELLGUARD_TICK", tick_text},
                                      {"CELLGUARD_CELL", cell_}});
      } else {
        (void)service::journal_event("cellguard", have_mode && mode == core::SafetyMode::kProtectiveStop ? 5 : 6,
                                     std::string("safety mode ") + mode_name,
                                     {{"CELLGUARD_EVENT", have_mode && mode == core::SafetyMode::kProtectiveStop
                                                              ? "resume"
                                                              : "mode"},
                                      {"CELLGUARD_MODE", mode_name},
                                      {"CELLGUARD_REASONS", reason_text},
                                      {"CELLGUARD_REASON_BITS", hex(st.reasons)},
                                      {"CELLGUARD_TICK", tick_text},
                                      {"CELLGUARD_CELL", cell_}});
      }
      service::notify_status(std::string("mode ") + mode_name + (stopped ? std::string(" (") + reason_text + ")" : ""));
      have_mode = true;
      mode = st.mode;
      reasons = st.reasons;
    }
  }
}

}  // namespace cellguard::app
