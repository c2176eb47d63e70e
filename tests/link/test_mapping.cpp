// Field mapping core <-> wire and receive-side validation (SPEC §9; SR-01/SR-10 inputs):
// round trips are exact, every kind of bad sample is rejected with its reason.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cellguard/link/mapping.hpp"

namespace cellguard::link {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

core::RobotState sample_robot() {
  core::RobotState r;
  r.stamp_ns = 123;
  r.seq = 7;
  r.tcp_pos_m = {0.5, -0.25, 0.4};
  r.tcp_vel_mps = {0.1, 0.2, -0.05};
  r.planned_vel_mps = {0.25, 0.0, 0.0};
  r.path_start_m = {0.3, -0.3, 0.4};
  r.path_target_m = {0.6, 0.3, 0.4};
  r.flags = core::kRobotVelocityCapable | core::kRobotAtTarget;
  r.capsule_count = 2;
  r.capsules[0] = {{0, 0, 0}, {0.5, -0.25, 0.4}, 0.08};
  r.capsules[1] = {{0.5, -0.25, 0.4}, {0.5, -0.25, 0.4}, 0.05};
  r.applied_override_seq = 99;
  return r;
}

TEST(Mapping, RobotStateRoundTripIsExact) {
  const core::RobotState in = sample_robot();
  wire::RobotState w{};
  to_wire(in, w);
  core::RobotState out;
  ASSERT_EQ(from_wire(w, InputLimits{}, out), RxError::kNone);
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.seq, in.seq);
  EXPECT_EQ(out.tcp_pos_m.y, in.tcp_pos_m.y);
  EXPECT_EQ(out.tcp_vel_mps.z, in.tcp_vel_mps.z);
  EXPECT_EQ(out.planned_vel_mps.x, in.planned_vel_mps.x);
  EXPECT_EQ(out.path_target_m.y, in.path_target_m.y);
  EXPECT_EQ(out.flags, in.flags);
  EXPECT_EQ(out.capsule_count, 2U);
  EXPECT_EQ(out.capsules[0].radius_m, 0.08);
  EXPECT_EQ(out.capsules[1].a_m.x, 0.5);
  EXPECT_EQ(out.applied_override_seq, 99U);
  EXPECT_EQ(w.tcp_orientation.w, 1.0);
}

TEST(Mapping, SR10_OverrideRoundTripAndLimits) {
  core::VelocityOverride in;
  in.stamp_ns = 5;
  in.seq = 6;
  in.tcp_vel_mps = {0.3, -0.4, 0.0};  // 0.5 m/s
  in.speed_scale = 0.5;
  in.command = core::OverrideCommand::kVelocity;
  in.mode = core::SafetyMode::kArmDeflect;
  in.source_stamp_ns = 77;
  wire::VelocityOverride w{};
  to_wire(in, w);
  core::VelocityOverride out;
  ASSERT_EQ(from_wire(w, OverrideLimits{1.0}, out), RxError::kNone);
  EXPECT_EQ(out.tcp_vel_mps.y, -0.4);
  EXPECT_EQ(out.command, core::OverrideCommand::kVelocity);
  EXPECT_EQ(out.mode, core::SafetyMode::kArmDeflect);
  EXPECT_EQ(out.source_stamp_ns, 77);
  // Over the robot's limit.
  EXPECT_EQ(from_wire(w, OverrideLimits{0.49}, out), RxError::kOutOfRange);
  // Exactly at the limit is accepted (rounding tolerance).
  EXPECT_EQ(from_wire(w, OverrideLimits{0.5}, out), RxError::kNone);
  wire::VelocityOverride bad = w;
  bad.tcp_vel_mps.x = kNaN;
  EXPECT_EQ(from_wire(bad, OverrideLimits{1.0}, out), RxError::kNonFinite);
  bad = w;
  bad.speed_scale = kInf;
  EXPECT_EQ(from_wire(bad, OverrideLimits{1.0}, out), RxError::kNonFinite);
  bad = w;
  bad.speed_scale = 1.01;
  EXPECT_EQ(from_wire(bad, OverrideLimits{1.0}, out), RxError::kOutOfRange);
  bad = w;
  bad.speed_scale = -0.01;
  EXPECT_EQ(from_wire(bad, OverrideLimits{1.0}, out), RxError::kOutOfRange);
  bad = w;
  bad.command = 3;
  EXPECT_EQ(from_wire(bad, OverrideLimits{1.0}, out), RxError::kBadCode);
  bad = w;
  bad.mode = 8;
  EXPECT_EQ(from_wire(bad, OverrideLimits{1.0}, out), RxError::kBadCode);
  bad = w;
  bad.mode = static_cast<std::uint8_t>(core::SafetyMode::kProtectiveStop);  // with kVelocity
  EXPECT_EQ(from_wire(bad, OverrideLimits{1.0}, out), RxError::kInconsistent);
}

TEST(Mapping, RobotStateRejections) {
  wire::RobotState w{};
  to_wire(sample_robot(), w);
  core::RobotState out;
  const InputLimits lim{10.0, 10.0};
  auto with = [&](auto edit) {
    wire::RobotState b = w;
    edit(b);
    return from_wire(b, lim, out);
  };
  EXPECT_EQ(with([](wire::RobotState& b) { b.tcp_pos_m.z = kNaN; }), RxError::kNonFinite);
  EXPECT_EQ(with([](wire::RobotState& b) { b.tcp_vel_mps.x = kInf; }), RxError::kNonFinite);
  EXPECT_EQ(with([](wire::RobotState& b) { b.tcp_pos_m.x = 11.0; }), RxError::kOutOfRange);
  EXPECT_EQ(with([](wire::RobotState& b) { b.planned_vel_mps.y = 12.0; }), RxError::kOutOfRange);
  EXPECT_EQ(with([](wire::RobotState& b) { b.path_target_m.x = -20.0; }), RxError::kOutOfRange);
  EXPECT_EQ(with([](wire::RobotState& b) { b.capsule_count = 9; }), RxError::kCapacity);
  EXPECT_EQ(with([](wire::RobotState& b) { b.capsules[1].radius_m = -0.1; }), RxError::kOutOfRange);
  EXPECT_EQ(with([](wire::RobotState& b) { b.capsules[0].b_m.y = kNaN; }), RxError::kNonFinite);
  EXPECT_EQ(with([](wire::RobotState& b) { b.tcp_orientation = {0, 0, 0, 0.5}; }), RxError::kOutOfRange);
  // NaN wins over a range problem elsewhere, so the counters tell them apart.
  EXPECT_EQ(with([](wire::RobotState& b) {
              b.tcp_pos_m.x = 11.0;
              b.tcp_vel_mps.x = kNaN;
            }),
            RxError::kNonFinite);
  // Capsules beyond capsule_count are not looked at.
  EXPECT_EQ(with([](wire::RobotState& b) { b.capsules[5].radius_m = kNaN; }), RxError::kNone);
}

TEST(Mapping, ObstacleAndSkeletonFrames) {
  core::ObstacleFrame f;
  f.stamp_ns = 10;
  f.seq = 3;
  f.threshold = 42.0;
  f.count = 2;
  f.obstacles[0].center_m = {0.5, 0.1, 0.0};
  f.obstacles[0].length_m = 0.2;
  f.obstacles[0].width_m = 0.3;
  f.obstacles[0].px = {10, 20, 30, 40};
  f.obstacles[1].center_m = {-0.5, 0.1, 0.0};
  auto w = std::make_unique<wire::ObstacleFrame>();
  to_wire(f, *w);
  core::ObstacleFrame g;
  ASSERT_EQ(from_wire(*w, InputLimits{}, g), RxError::kNone);
  EXPECT_EQ(g.count, 2U);
  EXPECT_EQ(g.obstacles[0].px.h, 40);
  EXPECT_EQ(g.obstacles[1].center_m.x, -0.5);
  EXPECT_EQ(g.threshold, 42.0);
  w->count = 17;
  EXPECT_EQ(from_wire(*w, InputLimits{}, g), RxError::kCapacity);
  w->count = 2;
  w->obstacles[1].width_m = kNaN;
  EXPECT_EQ(from_wire(*w, InputLimits{}, g), RxError::kNonFinite);
  w->obstacles[1].width_m = -1.0;
  EXPECT_EQ(from_wire(*w, InputLimits{}, g), RxError::kOutOfRange);

  core::SkeletonFrame s;
  s.seq = 4;
  s.count = 1;
  s.persons[0].id = 9;
  s.persons[0].joints[0] = {{0.4, 0.0, 1.6}, 320.0F, 100.0F, 0.9F, 1, {}};
  auto ws = std::make_unique<wire::SkeletonFrame>();
  to_wire(s, *ws);
  core::SkeletonFrame t;
  ASSERT_EQ(from_wire(*ws, InputLimits{}, t), RxError::kNone);
  EXPECT_EQ(t.persons[0].id, 9U);
  EXPECT_EQ(t.persons[0].joints[0].pos_m.z, 1.6);
  EXPECT_EQ(t.persons[0].joints[0].valid, 1);
  ws->persons[0].joints[1].pos_m.x = kNaN;  // invalid joint: its position is not checked
  EXPECT_EQ(from_wire(*ws, InputLimits{}, t), RxError::kNone);
  EXPECT_EQ(t.persons[0].joints[1].pos_m.x, 0.0);
  ws->persons[0].joints[0].confidence = 1.5F;
  EXPECT_EQ(from_wire(*ws, InputLimits{}, t), RxError::kOutOfRange);
  ws->persons[0].joints[0].confidence = 0.5F;
  ws->persons[0].joints[0].pos_m.y = kInf;
  EXPECT_EQ(from_wire(*ws, InputLimits{}, t), RxError::kNonFinite);
  ws->count = 5;
  EXPECT_EQ(from_wire(*ws, InputLimits{}, t), RxError::kCapacity);
}

TEST(Mapping, SafetyStateRoundTrip) {
  core::SafetyState s;
  s.seq = 11;
  s.mode = core::SafetyMode::kHeadRetreat;
  s.dominant_class = core::ObstacleClass::kHumanHead;
  s.reasons = core::kReasonHeadDanger | core::kReasonSsmCap;
  s.danger_index_mps = 0.3;
  s.min_separation_m = 0.7;
  wire::SafetyState w{};
  to_wire(s, w);
  core::SafetyState o;
  ASSERT_EQ(from_wire(w, o), RxError::kNone);
  EXPECT_EQ(o.mode, core::SafetyMode::kHeadRetreat);
  EXPECT_EQ(o.reasons, s.reasons);
  EXPECT_EQ(o.min_separation_m, 0.7);
  w.mode = 9;
  EXPECT_EQ(from_wire(w, o), RxError::kBadCode);
}

TEST(Mapping, SequenceGuardRejectsBackwardsThenRebaselines) {
  SequenceGuard g;
  EXPECT_EQ(g.accept(0), RxError::kSequence);  // zero is never valid
  EXPECT_EQ(g.accept(5), RxError::kNone);
  EXPECT_EQ(g.accept(6), RxError::kNone);
  EXPECT_EQ(g.accept(6), RxError::kSequence);  // repeated
  EXPECT_EQ(g.accept(2), RxError::kSequence);  // backwards (e.g. peer restarted)
  EXPECT_EQ(g.accept(3), RxError::kNone);      // counts up from the new baseline
  EXPECT_EQ(g.last(), 3U);
}

// A peer whose capture stamp stops advancing keeps its previous local stamp (the loop's
// watchdog then sees the stream frozen, and stale after its max age: SR-01), while records
// taken in one batch (same receive time) still get strictly increasing local stamps.
TEST(Mapping, RemoteStamperRestampsOnlyWhileThePeersStampAdvances_SR01) {
  RemoteStamper st;
  EXPECT_EQ(st.stamp(/*remote=*/100, /*rx=*/1'000), 1'000);
  EXPECT_EQ(st.stamp(133, 1'040), 1'040);
  // The peer re-sends its last state under new sequence numbers: same remote stamp.
  EXPECT_EQ(st.stamp(133, 1'080), 1'040);
  EXPECT_EQ(st.stamp(133, 5'000), 1'040) << "must age, not look fresh";
  EXPECT_EQ(st.stamp(120, 5'100), 1'040) << "a stamp going back is not new data either";
  // Two new records in one batch: one receive time, strictly increasing local stamps.
  EXPECT_EQ(st.stamp(166, 6'000), 6'000);
  EXPECT_EQ(st.stamp(200, 6'000), 6'001);
  EXPECT_EQ(st.stamp(233, 5'990), 6'002) << "never backwards, even if rx went back";
  // After a peer restart (its clock restarted too) the next record is a new baseline.
  st.reset();
  EXPECT_EQ(st.stamp(7, 9'000), 9'000);
  EXPECT_EQ(st.stamp(8, 9'010), 9'010);
}

}  // namespace
}  // namespace cellguard::link
