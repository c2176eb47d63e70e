#include "cellguard/rt/record_writer.hpp"

#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>

#include "cellguard/rt/clock.hpp"
#include "cellguard/rt/crc32.hpp"
#include "cellguard/rt/names.hpp"
#include "service_threads.hpp"

namespace cellguard::rt {



namespace {
std::int64_t realtime_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

RecordWriter::~RecordWriter() {
  stop_.store(true);
  if (thread_.joinable()) {
    thread_.join();
  }
  if (file_ != nullptr) {
    std::fclose(file_);
  }
}

core::Status RecordWriter::open(const std::string& path, const core::SupervisorParams& params) {
  path_ = path;
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    note_error("cannot create the record log");
    return core::Status::error(core::StatusCode::kInconsistent, "record.path", "cannot create the record log file");
  }
  // Large buffer: the thread writes in bursts every poll period.
  std::setvbuf(file_, nullptr, _IOFBF, 1U << 20);

  record::Header h;
  h.period_ns = params.period_ns;
  h.start_monotonic_ns = monotonic_now_ns();
  h.start_realtime_ns = realtime_now_ns();
  h.params = params;
  const std::uint32_t version = record::kVersion;
  const auto header_size = static_cast<std::uint32_t>(sizeof h);
  const std::uint32_t crc = crc32(&h, sizeof h);
  bool ok = std::fwrite(record::kMagic.data(), 1, record::kMagic.size(), file_) == record::kMagic.size();
  ok = ok && std::fwrite(&version, sizeof version, 1, file_) == 1;
  ok = ok && std::fwrite(&header_size, sizeof header_size, 1, file_) == 1;
  ok = ok && std::fwrite(&h, sizeof h, 1, file_) == 1;
  ok = ok && std::fwrite(&crc, sizeof crc, 1, file_) == 1;
  ok = ok && std::fflush(file_) == 0;
  if (!ok) {
    note_error("cannot write the record log header");
    std::fclose(file_);
    file_ = nullptr;
    return core::Status::error(core::StatusCode::kInconsistent, "record.path", "cannot write the record log file");
  }
  bytes_.store(record::kFilePreambleBytes + sizeof h + sizeof crc);
  return core::Status::success();
}

void RecordWriter::note_error(const char* what) {
  const int e = errno;
  char ebuf[96];
  write_errors_.fetch_add(1, std::memory_order_relaxed);
  std::lock_guard<std::mutex> lock(error_mutex_);
  last_error_ = path_ + ": " + what + (e != 0 ? std::string(": ") + errno_text(e, ebuf, sizeof ebuf) : std::string());
}

std::string RecordWriter::last_error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return last_error_;
}

RecordWriterStats RecordWriter::stats() const noexcept {
  RecordWriterStats s;
  s.entries = entries_.load(std::memory_order_relaxed);
  s.ticks = ticks_.load(std::memory_order_relaxed);
  s.bytes = bytes_.load(std::memory_order_relaxed);
  s.write_errors = write_errors_.load(std::memory_order_relaxed);
  return s;
}

bool RecordWriter::write_entry(record::EntryKind kind, const std::byte* payload, std::uint32_t size) {
  if (file_ == nullptr) {
    return false;
  }
  std::array<std::byte, record::kEntryHeaderBytes> hdr{};
  const auto k = static_cast<std::uint16_t>(kind);
  const std::uint16_t flags = 0;
  std::memcpy(hdr.data(), &k, 2);
  std::memcpy(hdr.data() + 2, &flags, 2);
  std::memcpy(hdr.data() + 4, &size, 4);
  std::uint32_t crc = crc32(hdr.data(), hdr.size());
  crc = crc32(payload, size, crc);
  const bool ok = std::fwrite(hdr.data(), 1, hdr.size(), file_) == hdr.size() &&
                  std::fwrite(payload, 1, size, file_) == size && std::fwrite(&crc, sizeof crc, 1, file_) == 1;
  if (!ok) {
    note_error("write failed");
    return false;
  }
  entries_.fetch_add(1, std::memory_order_relaxed);
  bytes_.fetch_add(hdr.size() + size + sizeof crc, std::memory_order_relaxed);
  if (kind == record::EntryKind::kTick) {
    ticks_.fetch_add(1, std::memory_order_relaxed);
  }
  return true;
}

std::size_t RecordWriter::drain(RecordRing& ring) {
  std::size_t n = 0;
  while (ring.try_consume([this](const record::RecordSlot& slot) {
    const std::uint32_t size = slot.size <= record::kMaxPayloadBytes ? slot.size : 0;
    (void)write_entry(slot.kind, slot.payload.data(), size);
  })) {
    ++n;
  }
  return n;
}

void RecordWriter::thread_main(RecordRing* ring, std::int64_t poll_ns) {
  name_this_thread("cg-record");
  while (!stop_.load(std::memory_order_acquire)) {
    if (drain(*ring) > 0 && file_ != nullptr && std::fflush(file_) != 0) {
      note_error("flush failed");
    }
    std::this_thread::sleep_for(std::chrono::nanoseconds(poll_ns));
  }
}

void RecordWriter::start(RecordRing& ring, std::int64_t poll_ns) {
  stop_.store(false);
  thread_ = std::thread([this, &ring, poll_ns] { thread_main(&ring, poll_ns); });
}

bool RecordWriter::finish(RecordRing& ring, const record::EndEntry& totals) {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) {
    thread_.join();
  }
  if (file_ == nullptr) {
    return false;
  }
  drain(ring);
  record::RecordSlot end;
  record::fill_slot(end, totals);
  (void)write_entry(record::EntryKind::kEnd, end.payload.data(), end.size);
  if (std::fflush(file_) != 0) {
    note_error("flush failed");
  }
  if (fsync(fileno(file_)) != 0) {
    note_error("fsync failed");
  }
  if (std::fclose(file_) != 0) {
    note_error("close failed");
  }
  file_ = nullptr;
  return write_errors_.load() == 0;
}

}  // namespace cellguard::rt
