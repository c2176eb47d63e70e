#include "cellguard/rt/evidence.hpp"

#include <sys/resource.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "cellguard/rt/alloc_guard.hpp"
#include "cellguard/rt/clock.hpp"
#include "cellguard/rt/names.hpp"
#include "service_threads.hpp"

namespace cellguard::rt {

using nlohmann::json;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) {
    return {};
  }
  std::stringstream ss;
  ss << f.rdbuf();
  std::string s = ss.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) {
    s.pop_back();
  }
  return s;
}

json limit_json(int resource) {
  rlimit l{};
  if (getrlimit(resource, &l) != 0) {
    return nullptr;
  }
  auto v = [](rlim_t x) -> json {
    if (x == RLIM_INFINITY) {
      return "unlimited";
    }
    return static_cast<std::uint64_t>(x);
  };
  return {{"soft", v(l.rlim_cur)}, {"hard", v(l.rlim_max)}};
}

json stream_counters_json(const StreamCounters& c) {
  return {{"received", c.received},       {"consumed", c.consumed},         {"superseded", c.superseded},
          {"skipped_backlog", c.skipped}, {"duplicates", c.duplicates},     {"out_of_order", c.out_of_order},
          {"stamp_stuck", c.stamp_stuck}, {"heartbeat_fault_ticks", c.heartbeat_faults}};
}

}  // namespace

json histogram_to_json(const LatencyHistogram::Snapshot& s) {
  std::uint64_t total = 0;
  json buckets = json::array();
  for (std::size_t i = 0; i < LatencyHistogram::kBucketCount; ++i) {
    total += s.buckets[i];
    if (s.buckets[i] != 0) {
      const std::int64_t upper = LatencyHistogram::bucket_upper_ns(i);
      buckets.push_back({LatencyHistogram::bucket_lower_ns(i),
                         i == LatencyHistogram::kOverflowBucket ? json(nullptr) : json(upper), s.buckets[i]});
    }
  }
  // Use the bucket total: under concurrent recording it may be ahead of s.count.
  const double mean = total == 0 ? 0.0 : static_cast<double>(s.sum_ns) / static_cast<double>(s.count == 0 ? 1 : s.count);
  return {{"count", total},
          {"min_ns", total == 0 ? 0 : s.min_ns},
          {"mean_ns", mean},
          {"max_ns", total == 0 ? 0 : s.max_ns},
          {"max_at_tick", s.max_at_tick},
          {"p50_ns", s.quantile_upper_ns(0.50)},
          {"p90_ns", s.quantile_upper_ns(0.90)},
          {"p99_ns", s.quantile_upper_ns(0.99)},
          {"p999_ns", s.quantile_upper_ns(0.999)},
          {"buckets", buckets}};
}

json timing_to_json(const TimingEvidence& e, const LoopParams& p) {
  const LoopCounters& k = e.counters;
  const std::uint64_t ticks = k.ticks.load();
  const std::int64_t first = k.first_tick_ns.load();
  const std::int64_t last = k.last_tick_ns.load();
  json stages = json::object();
  for (std::size_t i = 0; i < kStageCount; ++i) {
    stages[to_string(static_cast<Stage>(i))] = histogram_to_json(e.stages[i].snapshot());
  }
  char faults[128];
  return {
      {"period_ns", p.period_ns},
      {"ticks", ticks},
      {"duration_s", ticks == 0 ? 0.0 : static_cast<double>(last - first) / 1e9},
      {"deadline_misses", k.deadline_misses.load()},
      {"missed_periods", k.missed_periods.load()},
      {"max_consecutive_misses", k.max_consecutive_misses.load()},
      {"overrun_fault_bound", p.max_consecutive_overruns},
      {"overrun_faults", k.overrun_faults.load()},
      {"active_loop_faults", format_faults(k.active_faults.load(), faults, sizeof faults)},
      {"heap",
       {{"mechanism", alloc::mechanism()},
        {"counting_active", alloc::active()},
        {"strict", p.allocation_strict},
        {"allocations_on_loop_thread", k.heap_allocations.load()},
        {"frees_on_loop_thread", k.heap_frees.load()},
        {"allocation_fault_ticks", k.allocation_faults.load()}}},
      {"histogram_scheme",
       {{"unit", "ns"},
        {"sub_buckets_per_octave", LatencyHistogram::kSubBuckets},
        {"first_regular_bucket_ns", LatencyHistogram::bucket_lower_ns(1)},
        {"overflow_from_ns", LatencyHistogram::bucket_lower_ns(LatencyHistogram::kOverflowBucket)},
        {"quantiles", "upper edge of the bucket holding the quantile (conservative)"}}},
      {"stages", stages},
  };
}

json realtime_to_json(const RealtimeReport& r) {
  json checks = json::array();
  json reasons = json::array();
  for (std::size_t i = 0; i < r.count; ++i) {
    const RealtimeCheck& c = r.checks[i];
    checks.push_back({{"name", c.name.data()}, {"ok", c.ok}, {"detail", c.detail.data()}});
    if (!c.ok) {
      reasons.push_back(std::string(c.name.data()) + ": " + c.detail.data());
    }
  }
  return {{"real_time", r.real_time && r.count > 0},
          {"realtime_mode", to_string(r.mode)},
          {"real_time_reasons", r.count == 0 ? json::array({"loop thread not started"}) : reasons},
          {"realtime_checks", checks}};
}

json host_to_json() {
  json h;
  utsname u{};
  if (uname(&u) == 0) {
    h["kernel_release"] = u.release;
    h["kernel_version"] = u.version;
    h["machine"] = u.machine;
    h["hostname"] = u.nodename;
  }
  const std::string rt = read_text("/sys/kernel/realtime");
  h["preempt_rt"] = rt == "1" || std::strstr(u.version, "PREEMPT_RT") != nullptr;
  h["online_cpus"] = sysconf(_SC_NPROCESSORS_ONLN);
  h["isolated_cpus"] = read_text("/sys/devices/system/cpu/isolated");
  h["nohz_full_cpus"] = read_text("/sys/devices/system/cpu/nohz_full");
  const std::string gov = read_text("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor");
  h["cpu0_governor"] = gov.empty() ? json("unavailable (no cpufreq: VM or fixed clock)") : json(gov);
  h["sched_rt_runtime_us"] = read_text("/proc/sys/kernel/sched_rt_runtime_us");
  h["sched_rt_period_us"] = read_text("/proc/sys/kernel/sched_rt_period_us");
  h["clocksource"] = read_text("/sys/devices/system/clocksource/clocksource0/current_clocksource");
  h["kernel_cmdline_has_isolcpus"] = read_text("/proc/cmdline").find("isolcpus") != std::string::npos;
  h["rlimit_memlock_bytes"] = limit_json(RLIMIT_MEMLOCK);
  h["rlimit_rtprio"] = limit_json(RLIMIT_RTPRIO);
  h["euid"] = geteuid();
  return h;
}

json loop_to_json(ControlLoop& loop) {
  json j;
  LoopStatus st;
  const bool have = loop.read_status(st);
  const RingDrops d = loop.ring_drops();
  j["dropped"] = {{"camera", d.camera}, {"kinect", d.kinect},   {"external_skeleton", d.external},
                  {"robot", d.robot},   {"outputs", d.outputs}, {"record_entries", d.record},
                  {"log_events", d.events}};
  if (!have) {
    j["status"] = "no tick yet";
    return j;
  }
  char buf[512];
  j["last_tick"] = st.tick;
  j["mode"] = to_string(st.mode);
  j["supervisor_state"] = to_string(st.supervisor_state);
  j["reasons"] = format_reasons(st.reasons, buf, sizeof buf);
  j["faults"] = format_faults(st.faults, buf, sizeof buf);
  j["final_stop_requested"] = st.final_stop_requested != 0;
  j["final_stop_sent"] = st.final_stop_sent != 0;
  json streams = json::object();
  for (std::size_t s = 0; s < core::kStreamCount; ++s) {
    json sj = stream_counters_json(st.streams[s]);
    sj["health"] = to_string(st.health.stream[s]);
    // The supervisor's invalid records of this stream by reason (issue 15), non-zero ones only.
    json inv = json::object();
    for (std::size_t r = 1; r < core::kInvalidReasonCount; ++r) {
      if (const std::uint64_t n = st.supervisor.invalid_by_reason[s][r]; n > 0) {
        inv[core::to_string(static_cast<core::InvalidReason>(r))] = n;
      }
    }
    sj["invalid_by_reason"] = inv;
    streams[to_string(static_cast<core::StreamId>(s))] = sj;
  }
  j["streams"] = streams;
  const core::SupervisorCounters& c = st.supervisor;
  j["supervisor"] = {{"ticks", c.ticks},
                     {"protective_stops", c.protective_stops},
                     {"invalid_records", c.invalid_records},
                     {"capacity_exceeded", c.capacity_exceeded},
                     {"gated_measurements", c.gated_measurements},
                     {"output_rejected", c.output_rejected},
                     {"clock_faults", c.clock_faults}};
  j["outputs_pushed"] = st.outputs_pushed;
  j["record"] = {{"ticks_recorded", st.record_ticks_recorded},
                 {"ticks_lost", st.record_ticks_lost},
                 {"gaps", st.record_gaps}};
  return j;
}

bool write_json_file(const std::string& path, const json& j, std::string* error) {
  const std::string tmp = path + ".tmp";
  char ebuf[96];
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) {
      if (error != nullptr) *error = tmp + ": cannot create: " + errno_text(errno, ebuf, sizeof ebuf);
      return false;
    }
    f << j.dump(2) << '\n';
    f.flush();
    if (!f) {
      if (error != nullptr) *error = tmp + ": write failed";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error != nullptr) *error = path + ": rename failed: " + errno_text(errno, ebuf, sizeof ebuf);
    return false;
  }
  return true;
}

EvidenceWriter::EvidenceWriter(std::string path, std::int64_t period_ns, Source source)
    : path_(std::move(path)), period_ns_(period_ns), source_(std::move(source)) {}

EvidenceWriter::~EvidenceWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
}

bool EvidenceWriter::write_now(bool final) {
  json doc = source_(final);
  doc["schema"] = kEvidenceSchema;
  doc["final"] = final;
  doc["written_at_monotonic_ns"] = monotonic_now_ns();
  doc["written_at_unix_s"] =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::string err;
  const bool ok = write_json_file(path_, doc, &err);
  if (ok) {
    ++writes_;
  } else {
    ++failures_;
    std::lock_guard<std::mutex> lock(mutex_);
    last_error_ = err;
  }
  return ok;
}

std::string EvidenceWriter::last_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return last_error_;
}

void EvidenceWriter::start() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = false;
  }
  thread_ = std::thread([this] {
    name_this_thread("cg-evidence");
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stop_) {
      if (cv_.wait_for(lock, std::chrono::nanoseconds(period_ns_), [this] { return stop_; })) {
        break;
      }
      lock.unlock();
      (void)write_now(false);
      lock.lock();
    }
  });
}

bool EvidenceWriter::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) {
    thread_.join();
  }
  return write_now(true);
}

}  // namespace cellguard::rt
