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
  ReturnCode write(const void* sample) noexcept;

  /// Waits until every matched reliable reader acknowledged what was written (or timeout_ns).
  /// 0 once acknowledged, < 0 on timeout or error.
  ReturnCode wait_for_acks(std::int64_t timeout_ns) noexcept;

  [[nodiscard]] EntityHandle entity() const noexcept { return writer_.get(); }
  [[nodiscard]] explicit operator bool() const noexcept { return static_cast<bool>(writer_); }
  /// Number of matched readers (0 when none or on error).
  [[nodiscard]] std::uint32_t matched_readers() const noexcept;

 private:
  Entity writer_;
  std::uint64_t instance_{0};  // Cyclone's dds_instance_handle_t
};

}  // namespace cellguard::link
