#pragma once
// A data writer whose (single, keyless) instance is registered once at start-up: Cyclone then
// keeps the instance alive between writes instead of looking it up, creating and freeing it on
// every write, which allocates each time (measured, tests/link/test_link_alloc.cpp).
#include <cstdint>

#include "cellguard/link/participant.hpp"
#include "cellguard/link/qos.hpp"

namespace cellguard::link {

class RegisteredWriter {
 public:
  RegisteredWriter() = default;
  /// Creates the writer for topic t with its QoS and registers the instance with `prototype`
  /// (any sample of the topic's type). Start-up; throws LinkError.
  RegisteredWriter(Participant& p, Topic t, const void* prototype);
  RegisteredWriter(RegisteredWriter&&) noexcept = default;
  RegisteredWriter& operator=(RegisteredWriter&&) noexcept = default;
  ~RegisteredWriter();

  /// Writes one sample (of the topic's type). Returns the DDS return code (< 0: failed, e.g.
  /// timeout on a full reliable history). Allocation-free after the first writes; may block
  /// for at most kMaxBlockingNs. Link threads only, never the control loop.
  dds_return_t write(const void* sample) noexcept { return dds_write(writer_.get(), sample); }

  /// Waits until every matched reliable reader acknowledged what was written (or timeout_ns).
  dds_return_t wait_for_acks(std::int64_t timeout_ns) noexcept;

  [[nodiscard]] dds_entity_t entity() const noexcept { return writer_.get(); }
  [[nodiscard]] explicit operator bool() const noexcept { return static_cast<bool>(writer_); }
  /// Number of matched readers (0 when none or on error).
  [[nodiscard]] std::uint32_t matched_readers() const noexcept;

 private:
  Entity writer_;
  dds_instance_handle_t instance_{0};
};

}  // namespace cellguard::link
