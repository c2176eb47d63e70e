// `cellguard detect --kinect-dump DIR [--config FILE]`: the Kinect half of `cellguard detect`
// (issue 4). The dump is played through the real libfreenect API path: fakenect's build of
// libfreenect, run by the driver's helper process (drivers/kinect README), exactly as the
// controller would run a Kinect. One JSON line per depth frame of the dump, in order:
//   {"seq":N,"stamp_ns":T,"persons":[{"joints":{"head":{"px":[u,v],"world":[x,y,z],"conf":c},...}}]}
// seq = frame number in the dump (1..N); stamp_ns = the frame's recording time from the dump's
// file name (so the output does not depend on when it is run); joints not found are absent;
// a frame without persons (or used for background learning, or flagged bad) prints
// "persons":[] and a note on stderr. Errors go to stderr with a non-zero exit.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "cellguard/command.hpp"
#include "cellguard/detect.hpp"
#include "cellguard/driver_common/record_sink.hpp"
#include "cellguard/kinect/freenect_source.hpp"
#include "cellguard/kinect/kinect_driver.hpp"
#include "cellguard/kinect/params.hpp"
#if __has_include("cellguard/config/config.hpp")
#include "cellguard/config/config.hpp"
#define CELLGUARD_DETECT_KINECT_HAS_CONFIG 1
#endif

namespace cellguard::app {

namespace {

// detect reads the driver's record after each step: the sink only has to accept.
struct AcceptSink final : driver_common::RecordSink<core::SkeletonFrame> {
  bool try_push(const core::SkeletonFrame& /*record*/) noexcept override { return true; }
};

struct NamedJoint {
  const char* name;
  core::JointId id;
};
// The joints of the format, in output order.
constexpr NamedJoint kJoints[] = {
    {"head", core::JointId::kHead},
    {"neck", core::JointId::kNeck},
    {"shoulder_left", core::JointId::kShoulderLeft},
    {"shoulder_right", core::JointId::kShoulderRight},
    {"elbow_left", core::JointId::kElbowLeft},
    {"elbow_right", core::JointId::kElbowRight},
    {"hand_left", core::JointId::kHandLeft},
    {"hand_right", core::JointId::kHandRight},
    {"torso", core::JointId::kTorso},
};

bool finite_joint(const core::Joint& j) {
  return core::is_finite(j.pos_m) && std::isfinite(j.u_px) && std::isfinite(j.v_px) && std::isfinite(j.confidence);
}

void print_line(std::uint64_t seq, std::int64_t stamp_ns, const core::SkeletonFrame* rec) {
  std::printf("{\"seq\":%llu,\"stamp_ns\":%lld,\"persons\":[", static_cast<unsigned long long>(seq),
              static_cast<long long>(stamp_ns));
  const std::uint32_t n = rec != nullptr ? rec->count : 0;
  for (std::uint32_t p = 0; p < n && p < core::kMaxPersons; ++p) {
    std::printf("%s{\"joints\":{", p == 0 ? "" : ",");
    bool first = true;
    for (const auto& nj : kJoints) {
      const core::Joint& j = rec->persons[p].joints[static_cast<std::size_t>(nj.id)];
      if (j.valid == 0 || !finite_joint(j)) {
        continue;
      }
      std::printf("%s\"%s\":{\"px\":[%.2f,%.2f],\"world\":[%.4f,%.4f,%.4f],\"conf\":%.3f}", first ? "" : ",", nj.name,
                  static_cast<double>(j.u_px), static_cast<double>(j.v_px), j.pos_m.x, j.pos_m.y, j.pos_m.z,
                  static_cast<double>(j.confidence));
      first = false;
    }
    std::printf("}}");
  }
  std::printf("]}\n");
}

int fail(const std::string& msg, int code = kExitFailure) {
  std::fflush(stdout);
  std::fprintf(stderr, "cellguard detect: %s\n", msg.c_str());
  return code;
}

const char* flag_text(std::uint32_t flags) {
  if ((flags & core::kSkeletonFrameBad) != 0) {
    return "bad frame (wrong size or no valid depth)";
  }
  if ((flags & core::kSkeletonFrozen) != 0) {
    return "frozen (identical to the previous frame)";
  }
  return nullptr;
}

}  // namespace

int run_detect_kinect(const DetectOptions& opt) {
  kinect::KinectParams params;
  if (!opt.config.empty()) {
#ifdef CELLGUARD_DETECT_KINECT_HAS_CONFIG
    const auto loaded = config::load_file(opt.config);
    if (!loaded.ok()) {
      for (const auto& e : loaded.errors) {
        std::fprintf(stderr, "%s\n", e.format().c_str());
      }
      return fail("invalid configuration '" + opt.config + "'", kExitInvalid);
    }
    params = loaded.config->kinect;
#else
    return fail("--config needs the config module, which is not part of this build", kExitInvalid);
#endif
  }
  params.source.kind = kinect::SourceKind::kFakenect;
  params.source.fakenect_dump = opt.kinect_dump;
  const core::Status valid = kinect::validate(params);
  if (!valid.ok()) {
    return fail(std::string(valid.field) + ": " + valid.reason, kExitInvalid);
  }

  auto source = std::make_unique<kinect::FreenectSource>(params.source);
  const kinect::FreenectSource* src = source.get();
  AcceptSink sink;
  kinect::KinectDriver driver;
  const core::Status st = driver.init(params, std::move(source), sink);
  if (!st.ok()) {
    return fail(std::string(st.field) + ": " + st.reason, kExitInvalid);
  }
  std::uint64_t frames = 0;
  for (;;) {
    const kinect::StepResult r = driver.step(1'000'000'000);
    if (r == kinect::StepResult::kIdle) {
      continue;  // the driver gives up by itself after kinect.source.restart_timeout_ms
    }
    if (r == kinect::StepResult::kFailed) {
      return fail(std::string("--kinect-dump ") + opt.kinect_dump + ": " + driver.last_error());
    }
    if (r == kinect::StepResult::kEnd) {
      break;
    }
    ++frames;
    const std::int64_t stamp = driver.last_frame().source_time_ns;
    if (r == kinect::StepResult::kLearning) {
      std::fprintf(stderr, "cellguard detect: frame %llu: background learning\n", static_cast<unsigned long long>(frames));
      print_line(frames, stamp, nullptr);
      continue;
    }
    const core::SkeletonFrame& rec = driver.last_record();
    if (const char* why = flag_text(rec.flags)) {
      std::fprintf(stderr, "cellguard detect: frame %llu: %s\n", static_cast<unsigned long long>(frames), why);
    }
    print_line(frames, stamp, &rec);
  }
  std::fflush(stdout);
  if (frames != src->dump_frames()) {
    return fail("fakenect delivered " + std::to_string(frames) + " of the dump's " +
                std::to_string(src->dump_frames()) + " depth frames");
  }
  return kExitOk;
}

}  // namespace cellguard::app
