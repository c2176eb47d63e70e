#pragma once
// The record log's writer (SR-11): a non-real-time thread that drains the loop's record ring
// and writes the entries (record_format.hpp) to a file. Blocking I/O lives here, never on the
// loop thread. A write error is counted and kept; the loop is not affected.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>

#include "cellguard/core/params.hpp"
#include "cellguard/core/status.hpp"
#include "cellguard/rt/channels.hpp"
#include "cellguard/rt/record_format.hpp"

namespace cellguard::rt {

struct RecordWriterStats {
  std::uint64_t entries{0};
  std::uint64_t ticks{0};
  std::uint64_t bytes{0};
  std::uint64_t write_errors{0};
};

class RecordWriter {
 public:
  RecordWriter() = default;
  ~RecordWriter();
  RecordWriter(const RecordWriter&) = delete;
  RecordWriter& operator=(const RecordWriter&) = delete;

  /// Creates (truncates) path and writes the header with the parameters core runs with.
  /// Error: field "record.path" and the OS reason in last_error(). Not RT.
  [[nodiscard]] core::Status open(const std::string& path, const core::SupervisorParams& params);

  /// Starts the writer thread: drains ring every poll_ns (and flushes the file). Not RT.
  void start(RecordRing& ring, std::int64_t poll_ns = 5'000'000);

  /// Writes every entry now in the ring; returns how many. Called by the thread, or directly
  /// by tests without a thread (never both). Not RT.
  std::size_t drain(RecordRing& ring);

  /// Stops the thread, drains what is left, writes the End entry with the loop's totals,
  /// flushes, fsyncs and closes. Call after the loop thread has stopped. Returns false when any
  /// write failed during the run. Not RT.
  bool finish(RecordRing& ring, const record::EndEntry& totals);

  [[nodiscard]] RecordWriterStats stats() const noexcept;
  [[nodiscard]] std::string last_error() const;
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] bool is_open() const noexcept { return file_ != nullptr; }

 private:
  bool write_entry(record::EntryKind kind, const std::byte* payload, std::uint32_t size);
  void note_error(const char* what);
  void thread_main(RecordRing* ring, std::int64_t poll_ns);

  std::FILE* file_{nullptr};
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> entries_{0};
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> bytes_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  mutable std::mutex error_mutex_;
  std::string last_error_;
};

}  // namespace cellguard::rt
