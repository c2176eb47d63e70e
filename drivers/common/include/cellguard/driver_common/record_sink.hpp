#pragma once
// The one way a driver hands its fixed-size records onwards (STYLE 4). The application adapts
// rt's SPSC ring to this interface; tests and offline tools use their own sinks.
#include <cstddef>

namespace cellguard::driver_common {

/// Destination of a driver's records. try_push() never blocks: a full sink returns false and
/// the driver counts a drop (DriverStatus::drops); it never waits for space.
template <class T>
struct RecordSink {
  RecordSink() = default;
  RecordSink(const RecordSink&) = delete;
  RecordSink& operator=(const RecordSink&) = delete;
  virtual ~RecordSink() = default;

  /// Offers one record. Returns false when the sink is full (the record is not stored).
  /// Implementations must be non-blocking and allocation-free; called from the driver thread.
  virtual bool try_push(const T& record) noexcept = 0;
};

/// Adapts any ring with `bool try_push(const T&) noexcept` (e.g. rt's SPSC ring) to a sink,
/// without the ring having to know about drivers.
template <class T, class Ring>
class RingSink final : public RecordSink<T> {
 public:
  explicit RingSink(Ring& ring) noexcept : ring_(ring) {}
  bool try_push(const T& record) noexcept override { return ring_.try_push(record); }

 private:
  Ring& ring_;
};

}  // namespace cellguard::driver_common
