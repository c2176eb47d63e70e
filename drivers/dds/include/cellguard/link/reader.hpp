#pragma once
// A data reader of one topic, beside RegisteredWriter: the reader with the topic's QoS
// (qos.cpp), a waitset on it and on a guard condition (so another thread can end a wait), and
// a preallocated batch of wire samples. The receivers, the robot interface and the HIL rig
// read DDS through it; raw Cyclone calls stay inside drivers/dds.
//
//   TypedReader<wire::VelocityOverride> r(participant, Topic::kVelocityOverride,
//                                         kWatchDeadline | kWatchLiveliness);
//   while (running) {
//     r.wait(5'000'000);                                   // data, a watched status, or interrupt()
//     r.take_each([&](const wire::VelocityOverride& s) { ... });
//     const ReaderEvents ev = r.take_events();             // deadline missed, liveliness, ...
//   }
//
// Start-up (construction) throws LinkError; wait/take/take_events are noexcept, allocation-free
// (fixed-size wire types) and meant for link threads, never the control loop.
#include <array>
#include <cstddef>
#include <cstdint>

#include "cellguard/link/participant.hpp"
#include "cellguard/link/topics.hpp"

namespace cellguard::link {

/// Statuses a reader wakes its waitset for, besides data (bit set).
enum : std::uint32_t {
  kWatchData = 0,                 ///< data available only
  kWatchDeadline = 1U << 0,       ///< requested deadline missed
  kWatchSampleLost = 1U << 1,     ///< samples lost
  kWatchLiveliness = 1U << 2,     ///< a writer's liveliness changed
  kWatchIncompatibleQos = 1U << 3,  ///< a writer offers QoS this reader cannot match
  kWatchWriters = 1U << 4,          ///< a writer matched or went (writers_changed())
};

/// A matched writer as the reader knows it (Cyclone's instance handle of the publication).
using WriterHandle = std::uint64_t;

/// Status changes of a reader since the previous take_events().
struct ReaderEvents {
  std::uint32_t deadline_missed{0};   ///< requested deadline missed (count of new misses)
  std::uint32_t samples_lost{0};
  bool liveliness_lost{false};        ///< a writer lost liveliness and none is alive now
  std::uint32_t incompatible_qos{0};  ///< new incompatible-QoS matches
  std::uint32_t incompatible_policy{0};  ///< DDS id of the last incompatible policy
};

/// The DDS part of a reader, independent of the sample type (reader.cpp).
class ReaderBase {
 public:
  /// Creates the reader with the topic's reader QoS, the waitset and its guard condition.
  /// watch: kWatch* bits. Start-up; throws LinkError.
  ReaderBase(Participant& p, Topic t, std::uint32_t watch);
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;
  ~ReaderBase();

  /// Blocks until data or a watched status is there, interrupt() was called, or timeout_ns passed.
  /// Returns false on timeout. Link threads.
  bool wait(std::int64_t timeout_ns) noexcept;
  /// Makes the current and every later wait() return at once (to stop the reading thread);
  /// any thread.
  void interrupt() noexcept;
  /// The status changes since the last call.
  ReaderEvents take_events() noexcept;
  /// Whether a writer matched or went since the last call (needs kWatchWriters to wake wait()).
  bool writers_changed() noexcept;
  /// The writers matched now: up to n handles into out; returns how many there are (may be
  /// more than n), or -1 on error.
  int matched_writers(WriterHandle* out, std::size_t n) const noexcept;
  /// A matched writer's DDS GUID as 32 hex digits ("?" when unknown).
  void writer_guid(WriterHandle h, char (&out)[40]) const noexcept;
  [[nodiscard]] EntityHandle entity() const noexcept { return reader_.get(); }

 protected:
  /// Takes up to n samples into buf (n slots of stride bytes); valid[i] tells whether slot i
  /// holds data (not a disposal notice), writer[i] which writer sent it. Returns the number of
  /// slots filled.
  std::size_t take_raw(void* buf, std::size_t stride, std::size_t n, bool* valid, WriterHandle* writer) noexcept;

 private:
  std::uint32_t watch_;
  Entity reader_;
  Entity waitset_;
  Entity guard_;
};

/// A reader of topic samples of type Wire (a link::wire type), Batch samples per take.
template <class Wire, std::size_t Batch = 8>
class TypedReader : public ReaderBase {
 public:
  static constexpr std::size_t kBatch = Batch;

  TypedReader(Participant& p, Topic t, std::uint32_t watch = kWatchData) : ReaderBase(p, t, watch) {}

  /// Takes one batch (up to Batch samples) into the reader's buffer: sample(i) / valid(i) for
  /// i < the returned count. A full batch means more may be waiting.
  std::size_t take() noexcept {
    return count_ = take_raw(samples_.data(), sizeof(Wire), Batch, valid_.data(), writers_.data());
  }
  [[nodiscard]] const Wire& sample(std::size_t i) const noexcept { return samples_[i]; }
  [[nodiscard]] bool valid(std::size_t i) const noexcept { return valid_[i]; }
  /// The writer of sample i (compare with matched_writers()).
  [[nodiscard]] WriterHandle writer(std::size_t i) const noexcept { return writers_[i]; }

  /// Takes everything waiting now, batch after batch, and calls on_sample(const Wire&) for each
  /// sample with data. Returns the number of such samples.
  template <class F>
  std::size_t take_each(F&& on_sample) noexcept {
    std::size_t handled = 0;
    for (;;) {
      const std::size_t n = take();
      for (std::size_t i = 0; i < n; ++i) {
        if (valid_[i]) {
          on_sample(samples_[i]);
          ++handled;
        }
      }
      if (n < Batch) {
        return handled;
      }
    }
  }

 private:
  std::array<Wire, Batch> samples_{};
  std::array<bool, Batch> valid_{};
  std::array<WriterHandle, Batch> writers_{};
  std::size_t count_{0};
};

}  // namespace cellguard::link
