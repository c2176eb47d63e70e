#include "cellguard/hil/record_log.hpp"

#include <array>
#include <cstdio>
#include <cstring>
#include <memory>

#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/crc32.hpp"
#include "cellguard/rt/record_format.hpp"

namespace cellguard::hil {

namespace {

namespace rec = cellguard::rt::record;

struct Pending {
  bool have_camera{false};
  core::ObstacleFrame camera{};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> kinect{};
  std::size_t n_kinect{0};
  std::array<core::SkeletonFrame, core::kMaxSkeletonFramesPerTick> external{};
  std::size_t n_external{0};
  bool have_robot{false};
  core::RobotState robot{};
};

struct File {
  std::FILE* f{nullptr};
  ~File() {
    if (f != nullptr) std::fclose(f);
  }
  bool read(void* dst, std::size_t n) { return std::fread(dst, 1, n, f) == n; }
};

bool same_decision(const core::TickOutputs& a, const core::TickOutputs& b) noexcept {
  return a.state.mode == b.state.mode && a.state.reasons == b.state.reasons && a.command.seq == b.command.seq &&
         a.command.command == b.command.command && a.command.tcp_vel_mps.x == b.command.tcp_vel_mps.x &&
         a.command.tcp_vel_mps.y == b.command.tcp_vel_mps.y && a.command.tcp_vel_mps.z == b.command.tcp_vel_mps.z &&
         a.command.speed_scale == b.command.speed_scale;
}

Eigen::Vector3d e(const core::Vec3& v) { return {v.x, v.y, v.z}; }

/// Left and right are interchangeable for the tracking error: which side a depth-based
/// extractor calls a hand depends on the person's pose to the sensor; the paper's experiment
/// is about position, and the controller treats either hand the same.
std::array<core::JointId, 2> candidates(core::JointId j) noexcept {
  using J = core::JointId;
  switch (j) {
    case J::kHandLeft: case J::kHandRight: return {J::kHandLeft, J::kHandRight};
    case J::kWristLeft: case J::kWristRight: return {J::kWristLeft, J::kWristRight};
    case J::kElbowLeft: case J::kElbowRight: return {J::kElbowLeft, J::kElbowRight};
    case J::kShoulderLeft: case J::kShoulderRight: return {J::kShoulderLeft, J::kShoulderRight};
    default: return {j, j};
  }
}

void evaluate_tracking(const TrackingRequest& req, const core::Supervisor& sup, const core::SkeletonFrame& frame,
                       RecordLogData& out) {
  const std::int64_t capture = req.capture_of ? req.capture_of(frame.seq, frame.stamp_ns) : frame.stamp_ns;
  for (const core::JointId j : req.joints) {
    const Eigen::Vector3d truth = req.truth(j, capture);
    // The measurement: the joint (either side) of any person nearest to the truth.
    double best = 1e9;
    const core::Joint* meas = nullptr;
    core::JointId meas_id = j;
    for (std::uint32_t p = 0; p < frame.count && p < core::kMaxPersons; ++p) {
      for (const core::JointId c : candidates(j)) {
        const core::Joint& jt = frame.persons[p].joints[static_cast<std::size_t>(c)];
        if (jt.valid == 0) continue;
        const double d = (e(jt.pos_m) - truth).norm();
        if (d < best) {
          best = d;
          meas = &jt;
          meas_id = c;
        }
      }
    }
    if (meas == nullptr) continue;
    TrackingSample s;
    s.capture_ns = capture;
    s.joint = j;
    s.measured_m = e(meas->pos_m);
    s.truth_m = truth;
    // The filter's estimate of that joint at the measurement's (recorded) time, of the track
    // nearest to the measurement.
    double best_track = 1e9;
    for (std::size_t t = 0; t < core::PersonTracker::capacity(); ++t) {
      if (!sup.tracker().track(t).active) continue;
      const core::JointEstimate est = sup.tracker().estimate(t, meas_id, frame.stamp_ns);
      if (!est.valid) continue;
      const double d = (e(est.pos_m) - s.measured_m).norm();
      if (d < best_track) {
        best_track = d;
        s.filtered_m = e(est.pos_m);
        s.filtered_valid = true;
      }
    }
    out.tracking.push_back(s);
  }
}

}  // namespace

RecordLogData read_record_log(const std::string& path, const TrackingRequest* tracking,
                              const std::function<std::int64_t(std::uint64_t, std::int64_t)>& external_capture_of) {
  RecordLogData out;
  File file;
  file.f = std::fopen(path.c_str(), "rb");
  if (file.f == nullptr) {
    out.message = "cannot open " + path;
    return out;
  }
  out.opened = true;
  std::array<char, 8> magic{};
  std::uint32_t version = 0;
  std::uint32_t header_size = 0;
  if (!file.read(magic.data(), magic.size()) || magic != rec::kMagic || !file.read(&version, 4) ||
      !file.read(&header_size, 4) || version != rec::kVersion || header_size != sizeof(rec::Header)) {
    out.message = "not a record log of this build (magic, version or header size)";
    return out;
  }
  auto raw = std::make_unique<std::array<std::byte, sizeof(rec::Header)>>();
  std::uint32_t hcrc = 0;
  if (!file.read(raw->data(), raw->size()) || !file.read(&hcrc, 4) || rt::crc32(raw->data(), raw->size()) != hcrc) {
    out.message = "record log header cut short or corrupt";
    return out;
  }
  auto header = std::make_unique<rec::Header>();
  if (const char* why = rec::parse_header(raw->data(), *header); why != nullptr) {
    out.message = std::string("record log header: ") + why;
    return out;
  }
  out.params = header->params;
  auto sup = std::make_unique<core::Supervisor>();
  const bool replay = tracking != nullptr;
  if (replay && !sup->init(header->params).ok()) {
    out.message = "record log parameters rejected by core";
    return out;
  }
  auto pending = std::make_unique<Pending>();
  auto payload = std::make_unique<std::array<std::byte, rec::kMaxPayloadBytes>>();
  for (;;) {
    std::array<std::byte, rec::kEntryHeaderBytes> hdr{};
    if (!file.read(hdr.data(), hdr.size())) {
      out.message = "log ends without an end entry (controller stopped uncleanly)";
      return out;
    }
    std::uint16_t kind_raw = 0;
    std::uint32_t size = 0;
    std::memcpy(&kind_raw, hdr.data(), 2);
    std::memcpy(&size, hdr.data() + 4, 4);
    std::uint32_t crc = 0;
    if (size > rec::kMaxPayloadBytes || !file.read(payload->data(), size) || !file.read(&crc, 4)) {
      out.message = "entry cut short (controller stopped uncleanly)";
      return out;
    }
    if (rt::crc32(payload->data(), size, rt::crc32(hdr.data(), hdr.size())) != crc) {
      out.message = "CRC mismatch: log corrupt from here";
      return out;
    }
    Pending& p = *pending;
    switch (static_cast<rec::EntryKind>(kind_raw)) {
      case rec::EntryKind::kCamera:
        p.have_camera = rec::decode(payload->data(), size, p.camera);
        break;
      case rec::EntryKind::kKinect:
        if (p.n_kinect < p.kinect.size() && rec::decode(payload->data(), size, p.kinect[p.n_kinect])) ++p.n_kinect;
        break;
      case rec::EntryKind::kExternal:
        if (p.n_external < p.external.size() && rec::decode(payload->data(), size, p.external[p.n_external])) {
          ++p.n_external;
        }
        break;
      case rec::EntryKind::kRobot:
        p.have_robot = rec::decode(payload->data(), size, p.robot);
        break;
      case rec::EntryKind::kGap:
        // Ticks lost: the decisions after a gap cannot be replayed, but are still read.
        out.replay_consistent = false;
        *pending = Pending{};
        break;
      case rec::EntryKind::kEnd:
        out.complete = true;
        return out;
      case rec::EntryKind::kTick: {
        rec::TickEntry t;
        if (!rec::decode_plain(payload->data(), size, t)) {
          out.message = "malformed tick entry";
          return out;
        }
        ++out.ticks_read;
        TickSample ts;
        ts.now_ns = t.now_ns;
        ts.override_seq = t.outputs.command.seq;
        ts.mode = t.outputs.state.mode;
        ts.dominant = t.outputs.state.dominant_class;
        ts.reasons = t.outputs.state.reasons;
        ts.min_separation_m = t.outputs.state.min_separation_m;
        ts.danger_index_mps = t.outputs.state.danger_index_mps;
        out.ticks.push_back(ts);
        auto consumed = [&](core::StreamId s, std::int64_t capture, std::uint32_t count, std::uint32_t flags) {
          out.consumed.push_back({s, capture, t.now_ns, t.outputs.command.seq, count, flags});
        };
        if (p.have_camera) consumed(core::StreamId::kCamera, p.camera.stamp_ns, p.camera.count, p.camera.flags);
        for (std::size_t i = 0; i < p.n_kinect; ++i) {
          consumed(core::StreamId::kKinect, p.kinect[i].stamp_ns, p.kinect[i].count, p.kinect[i].flags);
        }
        for (std::size_t i = 0; i < p.n_external; ++i) {
          const auto& f = p.external[i];
          consumed(core::StreamId::kExternalSkeleton,
                   external_capture_of ? external_capture_of(f.seq, f.stamp_ns) : f.stamp_ns, f.count, f.flags);
        }
        if (p.have_robot) consumed(core::StreamId::kRobot, p.robot.stamp_ns, 0, p.robot.flags);
        if (replay && out.replay_consistent) {
          core::TickInputs in;
          in.camera = p.have_camera ? &p.camera : nullptr;
          in.kinect = p.n_kinect > 0 ? p.kinect.data() : nullptr;
          in.kinect_count = p.n_kinect;
          in.external = p.n_external > 0 ? p.external.data() : nullptr;
          in.external_count = p.n_external;
          in.robot = p.have_robot ? &p.robot : nullptr;
          in.health = t.health;
          const core::TickOutputs o = sup->step(in, t.now_ns);
          if (!same_decision(o, t.outputs)) {
            out.replay_consistent = false;
            out.replay_first_mismatch_tick = t.tick;
          } else {
            const bool ext = tracking->stream == core::StreamId::kExternalSkeleton;
            const std::size_t n = ext ? p.n_external : p.n_kinect;
            if (n > 0) evaluate_tracking(*tracking, *sup, ext ? p.external[n - 1] : p.kinect[n - 1], out);
          }
        }
        *pending = Pending{};
        break;
      }
      default:
        out.message = "unknown entry kind " + std::to_string(kind_raw);
        return out;
    }
  }
}

}  // namespace cellguard::hil
