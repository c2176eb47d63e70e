#include "cellguard/hil/record_log.hpp"

#include <array>
#include <memory>

#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/record_reader.hpp"

namespace cellguard::hil {

namespace {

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
  namespace rec = cellguard::rt::record;
  RecordLogData out;
  rec::Reader rd;
  const rec::ReadStatus opened = rd.open(path);
  if (opened == rec::ReadStatus::kIoError) {
    out.message = rd.message();
    return out;
  }
  out.opened = true;
  if (opened != rec::ReadStatus::kOk) {
    out.message = "not a record log this build reads: " + rd.message();
    return out;
  }
  out.version = rd.version();
  out.params = rd.header().params;
  auto sup = std::make_unique<core::Supervisor>();
  const bool replay = tracking != nullptr;
  if (replay && !sup->init(rd.header().params).ok()) {
    out.message = "record log parameters rejected by core";
    return out;
  }
  for (;;) {
    const rec::ReadStatus st = rd.next();
    if (st == rec::ReadStatus::kEnd) {
      out.complete = true;
      return out;
    }
    if (st == rec::ReadStatus::kGap) {
      // Ticks lost: the decisions after a gap cannot be replayed, but are still read.
      out.replay_consistent = false;
      continue;
    }
    if (st != rec::ReadStatus::kTick) {
      out.message = rd.message();  // cut short (controller killed) or corrupt from here
      return out;
    }
    const rec::TickRecords& p = rd.tick();
    const rec::TickEntry& t = p.tick;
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
    auto consumed = [&](core::StreamId s, std::int64_t capture, std::uint32_t count, std::uint32_t flags,
                        std::uint64_t seq, std::int64_t stamp) {
      out.consumed.push_back({s, capture, t.now_ns, t.outputs.command.seq, count, flags, seq, stamp});
    };
    if (p.have_camera) {
      consumed(core::StreamId::kCamera, p.camera.stamp_ns, p.camera.count, p.camera.flags, p.camera.seq,
               p.camera.stamp_ns);
      double area = 0.0;
      for (std::size_t i = 0; i < std::min<std::size_t>(p.camera.count, core::kMaxObstacles); ++i) {
        area += p.camera.obstacles[i].area_px;
      }
      out.consumed.back().area_px = area;
    }
    for (std::size_t i = 0; i < p.n_kinect; ++i) {
      const auto& f = p.kinect[i];
      consumed(core::StreamId::kKinect, f.stamp_ns, f.count, f.flags, f.seq, f.stamp_ns);
    }
    for (std::size_t i = 0; i < p.n_external; ++i) {
      const auto& f = p.external[i];
      consumed(core::StreamId::kExternalSkeleton,
               external_capture_of ? external_capture_of(f.seq, f.stamp_ns) : f.stamp_ns, f.count, f.flags, f.seq,
               f.stamp_ns);
    }
    if (p.have_robot) {
      consumed(core::StreamId::kRobot, p.robot.stamp_ns, 0, p.robot.flags, p.robot.seq, p.robot.stamp_ns);
    }
    if (replay && out.replay_consistent) {
      const core::TickOutputs o = sup->step(p.inputs(), t.now_ns);
      if (rec::first_difference(o, t.outputs) != nullptr) {
        out.replay_consistent = false;
        out.replay_first_mismatch_tick = t.tick;
      } else {
        const bool ext = tracking->stream == core::StreamId::kExternalSkeleton;
        const std::size_t n = ext ? p.n_external : p.n_kinect;
        if (n > 0) evaluate_tracking(*tracking, *sup, ext ? p.external[n - 1] : p.kinect[n - 1], out);
      }
    }
  }
}

}  // namespace cellguard::hil
