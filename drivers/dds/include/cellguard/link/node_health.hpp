#pragma once
// A sensor node's own health on cellguard/node_health (issue 13): `cellguard node` reports its
// drivers (health, reason, counters, capture -> publish time) every diagnostics period; the
// controller keeps the newest report of each node and folds it into its Diagnostics, so one
// topic tells an operator whether a stale camera is the camera, its node, or the network.
// Not real-time code (the node's main thread, the controller's publisher thread).
#include <cstdint>

#include "cellguard/link/participant.hpp"
#include "cellguard/link/reader.hpp"
#include "cellguard/link/wire.hpp"
#include "cellguard/link/writer.hpp"

namespace cellguard::link {

struct NodeDriverReport {
  std::uint8_t health{255};   ///< driver_common::DriverHealth; 255 = this node has no such driver
  std::uint16_t reason{0};    ///< driver_common::DriverReason
  std::uint64_t frames{0};
  std::uint64_t drops{0};
  std::uint64_t errors{0};
  std::int64_t pipeline_ns{-1};  ///< capture -> handed to the publisher, newest frame
};

struct NodeHealthReport {
  std::int64_t stamp_ns{0};  ///< the node's clock
  std::uint64_t seq{0};
  std::uint32_t streams{0};  ///< StreamBit of what the node publishes
  NodeDriverReport camera{};
  NodeDriverReport kinect{};
  std::uint64_t frames_published{0};
  std::uint64_t publish_errors{0};
};

class NodeHealthWriter {
 public:
  explicit NodeHealthWriter(Participant& p);  ///< start-up; throws LinkError
  /// Writes one report (seq is assigned here). false when DDS refused it.
  bool write(NodeHealthReport& r) noexcept;

 private:
  RegisteredWriter writer_;
  std::uint64_t seq_{0};
};

class NodeHealthReader {
 public:
  explicit NodeHealthReader(Participant& p);  ///< start-up; throws LinkError
  /// Takes what arrived (non-blocking); one thread, the same that calls latest().
  void poll(std::int64_t now_ns) noexcept;
  /// The newest report of the node publishing `stream_bit`, if it arrived within max_age_ns.
  [[nodiscard]] bool latest(std::uint32_t stream_bit, std::int64_t now_ns, std::int64_t max_age_ns,
                            NodeHealthReport& out) const noexcept;
  [[nodiscard]] std::uint64_t rejected() const noexcept { return rejected_; }

 private:
  static constexpr std::size_t kNodes = 4;
  struct Slot {
    NodeHealthReport report{};
    std::int64_t rx_ns{0};
  };
  TypedReader<wire::NodeHealth, 4> reader_;
  Slot slots_[kNodes]{};
  std::uint64_t rejected_{0};
};

}  // namespace cellguard::link
