#include "cellguard/link/node_health.hpp"

#include "cellguard/link/wire.hpp"

namespace cellguard::link {

namespace {

void to_wire(const NodeHealthReport& r, wire::NodeHealth& w) noexcept {
  w.stamp_ns = r.stamp_ns;
  w.seq = r.seq;
  w.streams = r.streams;
  w.camera_health = r.camera.health;
  w.camera_reason = r.camera.reason;
  w.camera_frames = r.camera.frames;
  w.camera_drops = r.camera.drops;
  w.camera_errors = r.camera.errors;
  w.camera_pipeline_ns = r.camera.pipeline_ns;
  w.kinect_health = r.kinect.health;
  w.kinect_reason = r.kinect.reason;
  w.kinect_frames = r.kinect.frames;
  w.kinect_drops = r.kinect.drops;
  w.kinect_errors = r.kinect.errors;
  w.kinect_pipeline_ns = r.kinect.pipeline_ns;
  w.frames_published = r.frames_published;
  w.publish_errors = r.publish_errors;
}

/// Health codes as driver_common defines them (0..2) or 255 (no such driver).
bool valid_code(std::uint8_t h) noexcept { return h <= 2 || h == 255; }

}  // namespace

NodeHealthWriter::NodeHealthWriter(Participant& p) {
  wire::NodeHealth proto{};
  writer_ = RegisteredWriter(p, Topic::kNodeHealth, &proto);
}

bool NodeHealthWriter::write(NodeHealthReport& r) noexcept {
  r.seq = ++seq_;
  wire::NodeHealth w{};
  to_wire(r, w);
  return writer_.write(&w) >= 0;
}

NodeHealthReader::NodeHealthReader(Participant& p) : reader_(p, Topic::kNodeHealth) {}

void NodeHealthReader::poll(std::int64_t now_ns) noexcept {
  reader_.take_each([&](const wire::NodeHealth& w) {
    if (w.streams == 0 || !valid_code(w.camera_health) || !valid_code(w.kinect_health)) {
      ++rejected_;
      return;
    }
    // One slot per set of streams (a node): the newest report replaces the previous one.
    Slot* slot = nullptr;
    for (Slot& s : slots_) {
      if (s.report.streams == w.streams) slot = &s;
    }
    for (Slot& s : slots_) {
      if (slot == nullptr && (s.report.streams == 0 || now_ns - s.rx_ns > 10'000'000'000)) slot = &s;
    }
    if (slot == nullptr) {
      ++rejected_;
      return;
    }
    NodeHealthReport& r = slot->report;
    r.stamp_ns = w.stamp_ns;
    r.seq = w.seq;
    r.streams = w.streams;
    r.camera = {w.camera_health, w.camera_reason, w.camera_frames, w.camera_drops, w.camera_errors, w.camera_pipeline_ns};
    r.kinect = {w.kinect_health, w.kinect_reason, w.kinect_frames, w.kinect_drops, w.kinect_errors, w.kinect_pipeline_ns};
    r.frames_published = w.frames_published;
    r.publish_errors = w.publish_errors;
    slot->rx_ns = now_ns;
  });
}

bool NodeHealthReader::latest(std::uint32_t stream_bit, std::int64_t now_ns, std::int64_t max_age_ns,
                              NodeHealthReport& out) const noexcept {
  const Slot* best = nullptr;
  for (const Slot& s : slots_) {
    if ((s.report.streams & stream_bit) == 0 || now_ns - s.rx_ns > max_age_ns) continue;
    if (best == nullptr || s.rx_ns > best->rx_ns) best = &s;
  }
  if (best == nullptr) return false;
  out = best->report;
  return true;
}

}  // namespace cellguard::link
