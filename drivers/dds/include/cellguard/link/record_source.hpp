#pragma once
// The consumer end of a ring, as the link's publisher sees it (mirror of RecordSink).
namespace cellguard::link {

template <class T>
struct RecordSource {
  RecordSource() = default;
  RecordSource(const RecordSource&) = delete;
  RecordSource& operator=(const RecordSource&) = delete;
  virtual ~RecordSource() = default;
  /// Takes the oldest record into out; false when empty. Non-blocking, allocation-free.
  virtual bool try_pop(T& out) noexcept = 0;
};

/// Adapts any ring with `bool try_pop(T&) noexcept` (e.g. rt's SPSC ring).
template <class T, class Ring>
class RingSource final : public RecordSource<T> {
 public:
  explicit RingSource(Ring& ring) noexcept : ring_(ring) {}
  bool try_pop(T& out) noexcept override { return ring_.try_pop(out); }

 private:
  Ring& ring_;
};

}  // namespace cellguard::link
