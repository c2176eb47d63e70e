#pragma once
// Timing evidence as JSON (SR-12): what every run leaves behind for the auditor — per-stage
// histograms, worst cases, deadline misses, overruns, drops per ring, heap operations on the
// loop thread, and whether the run was real-time and why not. Written by a non-real-time
// thread, periodically and at exit, by atomic replacement (a reader never sees half a file).
// rt/tools/evidence_report.py turns the file into a Markdown summary and plots.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "cellguard/rt/control_loop.hpp"
#include "cellguard/rt/histogram.hpp"
#include "cellguard/rt/params.hpp"
#include "cellguard/rt/realtime.hpp"
#include "cellguard/rt/timing.hpp"

namespace cellguard::rt {

inline constexpr const char* kEvidenceSchema = "cellguard-timing-evidence/1";

/// One histogram: count, min/mean/max (with the tick of the max), p50/p90/p99/p99.9 (upper
/// bucket edges, conservative) and the non-empty buckets as [lower_ns, upper_ns, count].
[[nodiscard]] nlohmann::json histogram_to_json(const LatencyHistogram::Snapshot& s);
/// Loop counters and every stage histogram, plus the heap-operation counters.
[[nodiscard]] nlohmann::json timing_to_json(const TimingEvidence& e, const LoopParams& p);
/// The start-up checks; "real_time" and "real_time_reasons" (the failed checks).
[[nodiscard]] nlohmann::json realtime_to_json(const RealtimeReport& r);
/// Facts about the host that decide what the figures mean: kernel, PREEMPT_RT, CPUs, isolated
/// CPUs, governors, RT throttling, memlock/rtprio limits.
[[nodiscard]] nlohmann::json host_to_json();
/// The loop's status snapshot, per-stream counters, supervisor counters and ring drops.
[[nodiscard]] nlohmann::json loop_to_json(ControlLoop& loop);

/// Writes j to path via path.tmp + rename. Returns false and sets *error on failure.
bool write_json_file(const std::string& path, const nlohmann::json& j, std::string* error);

class EvidenceWriter {
 public:
  /// source(final) builds the document; it runs on the writer thread (or the caller of write_now).
  using Source = std::function<nlohmann::json(bool final)>;
  EvidenceWriter(std::string path, std::int64_t period_ns, Source source);
  ~EvidenceWriter();
  EvidenceWriter(const EvidenceWriter&) = delete;
  EvidenceWriter& operator=(const EvidenceWriter&) = delete;

  /// Starts the thread: a document every period. Not RT.
  void start();
  /// Stops the thread and writes the final document ("final": true). Not RT.
  bool stop();
  /// Writes one document now. Not RT.
  bool write_now(bool final);

  [[nodiscard]] std::uint64_t writes() const noexcept { return writes_.load(); }
  [[nodiscard]] std::uint64_t failures() const noexcept { return failures_.load(); }
  [[nodiscard]] std::string last_error() const;
  [[nodiscard]] const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  std::int64_t period_ns_;
  Source source_;
  std::thread thread_;
  mutable std::mutex mutex_;  // guards stop_ (with cv_), last_error_, and serialises writes
  std::condition_variable cv_;
  bool stop_{false};
  std::string last_error_;
  std::atomic<std::uint64_t> writes_{0};
  std::atomic<std::uint64_t> failures_{0};
};

}  // namespace cellguard::rt
