// The HIL judge on synthetic timelines (hil/README.md "Judging"): collision and separation
// geometry, hazard onset and reaction, end-to-end latency, stop after faults (SR-01 stream
// timeouts, SR-02 controller loss), target, modes, tracking RMSE; and the readers of the
// robot's trajectory log and the controller's record log (truncated logs included).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cellguard/hil/distance.hpp"
#include "cellguard/hil/judge.hpp"
#include "cellguard/hil/record_log.hpp"
#include "cellguard/hil/robot_log.hpp"
#include "cellguard/hil/scenario.hpp"
#include "cellguard/rt/crc32.hpp"
#include "cellguard/rt/record_format.hpp"

namespace {

using namespace cellguard;
using hil::Check;
using hil::JudgeResult;
using hil::RobotSample;
using hil::Scenario;
using hil::Timeline;

constexpr std::int64_t kT0 = 1'000'000'000'000;  // an arbitrary monotonic time
constexpr std::int64_t kMs = 1'000'000;

Scenario scenario(const std::string& extra = "") {
  const std::string text = "duration_s: 10\nrobot: {start_m: [0, -1, 0.4], target_m: [0, 1, 0.4], tool_radius_m: 0.05}\n" + extra;
  auto r = hil::parse_scenario_string(text, "synthetic.yaml");
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors.front().format());
  return r.ok() ? *r.scenario : Scenario{};
}

/// The robot moving along +y from (0, -1) at v m/s, one sample per 2 ms for duration_s, every
/// sample applying override seq = its index + 1 (so overrides map to ticks 1:1).
Timeline straight_run(double v, double duration_s) {
  Timeline tl;
  tl.t0_ns = kT0;
  tl.end_ns = kT0 + static_cast<std::int64_t>(duration_s * 1e9);
  const int n = static_cast<int>(duration_s / 0.002);
  for (int i = 0; i <= n; ++i) {
    RobotSample s;
    s.t_ns = kT0 + static_cast<std::int64_t>(i) * 2 * kMs;
    s.pos_m = {0.0, -1.0 + v * i * 0.002, 0.4};
    s.vel_mps = {0.0, v, 0.0};
    s.command = core::OverrideCommand::kFollowPath;
    s.protective_stop = false;
    s.override_seq = static_cast<std::uint64_t>(i + 1);
    tl.robot.push_back(s);
    hil::TickSample t;
    t.now_ns = s.t_ns - kMs;  // the tick that produced it, 1 ms earlier
    t.override_seq = s.override_seq;
    t.mode = core::SafetyMode::kNormal;
    tl.ticks.push_back(t);
  }
  return tl;
}

const Check* find(const JudgeResult& r, const std::string& name) {
  for (const Check& c : r.checks) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

TEST(HilDistance, SignedDistancesOfThePrimitives) {
  const sim::Sphere s{{0, 0, 0}, 0.5, {}};
  EXPECT_DOUBLE_EQ(hil::signed_distance(s, {2, 0, 0}), 1.5);
  EXPECT_DOUBLE_EQ(hil::signed_distance(s, {0, 0, 0}), -0.5);
  const sim::Capsule c{{0, 0, 0}, {0, 0, 1}, 0.1, {}};
  EXPECT_NEAR(hil::signed_distance(c, {1, 0, 0.5}), 0.9, 1e-12);
  EXPECT_NEAR(hil::signed_distance(c, {0, 0, 2}), 0.9, 1e-12);  // beyond the end cap
  const sim::Box b{{0, 0, 0}, {1, 1, 1}, {}};
  EXPECT_NEAR(hil::signed_distance(b, {2, 0.5, 0.5}), 1.0, 1e-12);
  EXPECT_NEAR(hil::signed_distance(b, {2, 2, 0.5}), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(hil::signed_distance(b, {0.5, 0.5, 0.9}), -0.1, 1e-12);
  const sim::Cylinder y{{0, 0, 0}, 0.2, 1.0, {}};
  EXPECT_NEAR(hil::signed_distance(y, {1, 0, 0.5}), 0.8, 1e-12);
  EXPECT_NEAR(hil::signed_distance(y, {0, 0, 1.5}), 0.5, 1e-12);
  EXPECT_NEAR(hil::signed_distance(y, {0.5, 0, 1.4}), 0.5, 1e-12);  // corner: hypot(0.3, 0.4)
  EXPECT_NEAR(hil::planar_distance(y, Eigen::Vector2d(1, 0)), 0.8, 1e-12);
  EXPECT_NEAR(hil::planar_distance(b, Eigen::Vector2d(0.5, 0.5)), 0.0, 1e-12);
}

TEST(HilJudge, RobotPassingBesideAnObstacleHasItsExactSeparation) {
  // A sphere of radius 0.1 centred 0.3 m beside the path at the TCP's height: surface 0.2 m
  // from the path, minus the tool radius 0.05 -> 0.15 m.
  const Scenario s = scenario("obstacles:\n  - {name: ball, shape: sphere, radius_m: 0.1, path: [0.3, 0, 0.4]}\n"
                              "expect: {hazard: none, e2e_latency_p99: off}\n");
  const JudgeResult r = hil::judge(s, straight_run(0.25, 8.0), hil::JudgeConfig{});
  EXPECT_EQ(r.collisions, 0);
  EXPECT_NEAR(r.min_separation_m, 0.15, 1e-9);
  EXPECT_NEAR(r.min_separation_obstacle_m, 0.15, 1e-9);
  ASSERT_TRUE(r.min_separation_s.has_value());
  EXPECT_NEAR(*r.min_separation_s, 4.0, 0.003);
  EXPECT_TRUE(r.pass);
}

TEST(HilJudge, RobotThroughAnObstacleIsOneCollision) {
  const Scenario s = scenario("obstacles:\n  - {name: post, shape: cylinder, radius_m: 0.05, height_m: 1.0, path: [0, 0, 0]}\n"
                              "expect: {hazard: none, e2e_latency_p99: off}\n");
  const JudgeResult r = hil::judge(s, straight_run(0.25, 8.0), hil::JudgeConfig{});
  EXPECT_EQ(r.collisions, 1);  // one contact episode, however many samples it lasts
  EXPECT_LT(r.min_separation_m, 0.0);
  ASSERT_TRUE(r.first_collision_s.has_value());
  EXPECT_NEAR(*r.first_collision_s, (1.0 - 0.1) / 0.25, 0.003);  // contact at 0.05 + 0.05 m
  EXPECT_EQ(r.first_collision_with, "post");
  EXPECT_FALSE(r.pass);
  const Check* c = find(r, "collisions");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);
}

TEST(HilJudge, PrimitivesBelowTheWorkingPlaneAreOutOfReach) {
  const Scenario s = scenario("obstacles:\n  - {name: low, shape: box, size_m: [0.2, 0.2, 0.3], path: [0, 0, -0.5]}\n"
                              "expect: {hazard: none, e2e_latency_p99: off}\n");
  const JudgeResult r = hil::judge(s, straight_run(0.25, 8.0), hil::JudgeConfig{});
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.min_separation_m, 1e8);  // nothing reachable
}

TEST(HilJudge, ReactionIsOnsetToFirstAppliedHazardOverride) {
  // Obstacle at y = +0.5, radius 0.1: the planar edge is within rho = 0.8 once the TCP passes
  // y = 0.5 - 0.9 = -0.4, i.e. at t = 0.6 / 0.25 = 2.4 s. The controller switches to
  // avoidance 30 ms later.
  const Scenario s = scenario("obstacles:\n  - {name: o, shape: sphere, radius_m: 0.1, path: [0, 0.5, 1.5]}\n"
                              "expect: {e2e_latency_p99: off}\n");
  Timeline tl = straight_run(0.25, 3.0);
  for (hil::TickSample& t : tl.ticks) {
    if (t.now_ns >= kT0 + 2430 * kMs) t.mode = core::SafetyMode::kAvoidObstacle;
  }
  const JudgeResult r = hil::judge(s, tl, hil::JudgeConfig{});
  ASSERT_TRUE(r.hazard_onset_s.has_value());
  EXPECT_NEAR(*r.hazard_onset_s, 2.4, 0.0021);
  ASSERT_TRUE(r.reaction_ms.has_value());
  EXPECT_NEAR(*r.reaction_ms, 32.0, 2.1);  // the first robot sample after the tick at 2.430 s
  EXPECT_EQ(r.reaction_mode, "avoid_obstacle");
  const Check* c = find(r, "reaction_ms");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->pass);  // auto bound: 33.3 + 5 ms
  // 60 ms late is a failure.
  for (hil::TickSample& t : tl.ticks) {
    t.mode = t.now_ns >= kT0 + 2460 * kMs ? core::SafetyMode::kAvoidObstacle : core::SafetyMode::kNormal;
  }
  const JudgeResult late = hil::judge(s, tl, hil::JudgeConfig{});
  ASSERT_TRUE(late.reaction_ms.has_value());
  EXPECT_GT(*late.reaction_ms, 38.4);
  EXPECT_FALSE(late.pass);
}

// A protective stop commanded by the controller after the onset (here: a loop-overrun stop that
// coincides with it) stops the robot: it counts as the reaction, whatever reaction.modes says.
TEST(HilJudge, ControllersProtectiveStopCountsAsTheReaction) {
  const Scenario s = scenario("obstacles:\n  - {name: o, shape: sphere, radius_m: 0.1, path: [0, 0.5, 1.5]}\n"
                              "expect: {e2e_latency_p99: off, reaction: {modes: [head_retreat]}}\n");
  Timeline tl = straight_run(0.25, 3.0);
  for (hil::TickSample& t : tl.ticks) {
    if (t.now_ns >= kT0 + 2420 * kMs) t.mode = core::SafetyMode::kProtectiveStop;
    if (t.now_ns >= kT0 + 2600 * kMs) t.mode = core::SafetyMode::kHeadRetreat;
  }
  const JudgeResult r = hil::judge(s, tl, hil::JudgeConfig{});
  ASSERT_TRUE(r.reaction_ms.has_value());
  EXPECT_NEAR(*r.reaction_ms, 22.0, 2.1);
  EXPECT_EQ(r.reaction_mode, "protective_stop");
  // A mode outside reaction.modes that is not a stop does not count: the head retreat at 2.6 s.
  for (hil::TickSample& t : tl.ticks) {
    if (t.mode == core::SafetyMode::kProtectiveStop) t.mode = core::SafetyMode::kAvoidObstacle;
  }
  const JudgeResult later = hil::judge(s, tl, hil::JudgeConfig{});
  ASSERT_TRUE(later.reaction_ms.has_value());
  EXPECT_GT(*later.reaction_ms, 190.0);
  EXPECT_EQ(later.reaction_mode, "head_retreat");
}

TEST(HilJudge, MissingReactionFailsWhenAHazardIsExpected) {
  const Scenario s = scenario("obstacles:\n  - {name: o, shape: sphere, radius_m: 0.1, path: [0, 0.5, 1.5]}\n"
                              "expect: {e2e_latency_p99: off}\n");
  const JudgeResult r = hil::judge(s, straight_run(0.25, 3.0), hil::JudgeConfig{});
  EXPECT_FALSE(r.reaction_ms.has_value());
  EXPECT_FALSE(r.pass);
}

TEST(HilJudge, EndToEndLatencyMatchesRecordsToTheOverrideTheyFed) {
  const Scenario s = scenario("expect: {hazard: none}\n");
  Timeline tl = straight_run(0.25, 1.0);
  // 30 camera records, captured 3 ms before the tick that consumed them; the robot sample
  // applying that tick's override comes 1 ms after the tick -> 4 ms each, except the last,
  // which took 9 ms (a stall): p50 = 4, p99 = max = 9.
  for (int k = 0; k < 30; ++k) {
    const std::size_t i = static_cast<std::size_t>(16 * k + 5);
    hil::ConsumedRecord c;
    c.stream = core::StreamId::kCamera;
    c.tick_ns = tl.ticks[i].now_ns;
    c.capture_ns = c.tick_ns - (k == 29 ? 8 : 3) * kMs;
    c.override_seq = tl.ticks[i].override_seq;
    tl.consumed.push_back(c);
  }
  const JudgeResult r = hil::judge(s, tl, hil::JudgeConfig{});
  EXPECT_EQ(r.e2e.n, 30U);
  EXPECT_NEAR(r.e2e.p50_ms, 4.0, 1e-9);
  EXPECT_NEAR(r.e2e.p99_ms, 9.0, 1e-9);
  EXPECT_NEAR(r.e2e.max_ms, 9.0, 1e-9);
  EXPECT_NEAR(r.link.p50_ms, 1.0, 1e-9);
  const Check* c = find(r, "e2e_latency_p99_ms");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);  // 9 > 5 ms, no allowance
  // A record whose override the robot applied only during its own stop does not count.
  for (RobotSample& rs : tl.robot) rs.protective_stop = true;
  const JudgeResult stopped = hil::judge(s, tl, hil::JudgeConfig{});
  EXPECT_EQ(stopped.e2e.n, 0U);
  EXPECT_EQ(stopped.e2e_unapplied, 30U);
}

TEST(HilJudge, Percentiles) {
  std::vector<double> v;
  for (int i = 1; i <= 200; ++i) v.push_back(static_cast<double>(i));
  const hil::Stats s = hil::stats_ms(v);
  EXPECT_EQ(s.n, 200U);
  EXPECT_DOUBLE_EQ(s.p50_ms, 100.0);
  EXPECT_DOUBLE_EQ(s.p99_ms, 198.0);
  EXPECT_DOUBLE_EQ(s.max_ms, 200.0);
  EXPECT_EQ(hil::stats_ms({}).n, 0U);
}

/// A camera stale fault: last good capture at 1.0 s; the controller stops at `stop_ms` after it.
JudgeResult stale_camera(double stop_ms, double fault_duration_s) {
  const Scenario s = scenario("faults:\n  - {t_s: 1.0, kind: drop, stream: camera, duration_s: " +
                              std::to_string(fault_duration_s) + "}\nexpect: {hazard: none, e2e_latency_p99: off}\n");
  Timeline tl = straight_run(0.25, 3.0);
  hil::InjectedFault f;
  f.spec = s.faults.front();
  f.injected = true;
  f.reference_ns = kT0 + 1000 * kMs;
  f.t_ns = kT0 + 1033 * kMs;
  f.end_ns = kT0 + static_cast<std::int64_t>((1.0 + fault_duration_s) * 1e9);
  tl.faults.push_back(f);
  const std::int64_t stop = f.reference_ns + static_cast<std::int64_t>(stop_ms * 1e6);
  for (hil::TickSample& t : tl.ticks) {
    if (t.now_ns >= stop) {
      t.mode = core::SafetyMode::kProtectiveStop;
      t.reasons = core::stream_reason(core::StreamId::kCamera, core::StreamHealth::kStale);
    }
  }
  for (RobotSample& r : tl.robot) {
    if (r.t_ns >= stop + kMs) r.command = core::OverrideCommand::kStop;
  }
  return hil::judge(s, tl, hil::JudgeConfig{});
}

TEST(HilJudge, StaleStreamStopWithinMaxAgePlusTwoLoopPeriodsPasses) {  // SR-01
  const JudgeResult r = stale_camera(101.0, 0.5);
  ASSERT_EQ(r.faults.size(), 1U);
  ASSERT_TRUE(r.faults[0].controller_stop_ms.has_value());
  EXPECT_NEAR(*r.faults[0].controller_stop_ms, 101.0, 1.01);
  EXPECT_DOUBLE_EQ(r.faults[0].bound_ms, 102.0);
  ASSERT_TRUE(r.faults[0].robot_stop_ms.has_value());
  EXPECT_LE(*r.faults[0].robot_stop_ms, 104.0);
  EXPECT_TRUE(r.faults[0].pass);
  EXPECT_TRUE(r.pass);
}

TEST(HilJudge, StaleStreamStopTooLateFails) {  // SR-01
  const JudgeResult r = stale_camera(110.0, 0.5);
  ASSERT_EQ(r.faults.size(), 1U);
  EXPECT_FALSE(r.faults[0].pass);
  EXPECT_FALSE(r.pass);
}

TEST(HilJudge, FaultShorterThanTheMaxAgeNeedsNoStop) {
  const JudgeResult r = stale_camera(1e6, 0.05);  // never stops; the stream was late only 50 ms
  ASSERT_EQ(r.faults.size(), 1U);
  EXPECT_FALSE(r.faults[0].judged);
  EXPECT_TRUE(r.pass);
}

TEST(HilJudge, ControllerKilledRobotMustStopWithinTheOverrideDeadline) {  // SR-02
  const Scenario s = scenario("faults:\n  - {t_s: 1.0, kind: kill_controller}\nexpect: {hazard: none, e2e_latency_p99: off}\n");
  for (const double stop_ms : {21.0, 30.0}) {
    Timeline tl = straight_run(0.25, 2.0);
    hil::InjectedFault f;
    f.spec = s.faults.front();
    f.injected = true;
    f.t_ns = f.reference_ns = kT0 + 1000 * kMs;
    tl.faults.push_back(f);
    for (RobotSample& rs : tl.robot) rs.protective_stop = rs.t_ns >= f.t_ns + static_cast<std::int64_t>(stop_ms * 1e6);
    const JudgeResult r = hil::judge(s, tl, hil::JudgeConfig{});
    ASSERT_EQ(r.faults.size(), 1U);
    EXPECT_DOUBLE_EQ(r.faults[0].bound_ms, 22.0);  // 20 ms deadline + one 2 ms robot period
    EXPECT_EQ(r.faults[0].pass, stop_ms <= 22.0) << stop_ms;
  }
}

TEST(HilJudge, FaultNotInjectedIsAFailure) {
  const Scenario s = scenario("faults:\n  - {t_s: 1.0, kind: hang_controller}\nexpect: {hazard: none, e2e_latency_p99: off}\n");
  Timeline tl = straight_run(0.25, 2.0);
  hil::InjectedFault f;
  f.spec = s.faults.front();
  f.injected = false;
  f.note = "the controller was not running";
  tl.faults.push_back(f);
  EXPECT_FALSE(hil::judge(s, tl, hil::JudgeConfig{}).pass);
}

TEST(HilJudge, TargetAndModes) {
  const Scenario s = scenario("expect: {hazard: none, e2e_latency_p99: off, reached_target: true, modes_seen: [normal],"
                              " modes_not_seen: [protective_stop], modes_any: [hold, normal]}\n");
  const JudgeResult r = hil::judge(s, straight_run(0.25, 9.0), hil::JudgeConfig{});
  EXPECT_TRUE(r.reached_target);
  ASSERT_TRUE(r.reached_s.has_value());
  EXPECT_NEAR(*r.reached_s, 8.0 - 0.02 / 0.25, 0.003);  // within 2 cm of the target
  EXPECT_TRUE(r.pass);
  const JudgeResult short_run = hil::judge(s, straight_run(0.25, 4.0), hil::JudgeConfig{});
  EXPECT_FALSE(short_run.reached_target);
  EXPECT_FALSE(short_run.pass);
  Timeline tl = straight_run(0.25, 9.0);
  tl.ticks[100].mode = core::SafetyMode::kProtectiveStop;
  const JudgeResult stopped = hil::judge(s, tl, hil::JudgeConfig{});
  const Check* c = find(stopped, "mode_not_seen:protective_stop");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);
}

TEST(HilJudge, TrackingRmseAgainstTheScript) {
  const Scenario s = scenario("people:\n  - {name: p, torso: [1, 0, 0.4], head: [{t_s: 0, at_m: [1, 0, 0.8]}, {t_s: 4, at_m: [0.6, 0, 0.8]}]}\n"
                              "expect: {hazard: none, e2e_latency_p99: off, tracking: {joints: [head], axis: x, max_rmse_m: 0.05}}\n");
  Timeline tl = straight_run(0.25, 4.0);
  for (int k = 0; k < 100; ++k) {
    const double t = 0.03 * k;
    hil::TrackingSample ts;
    ts.capture_ns = kT0 + static_cast<std::int64_t>(t * 1e9);
    ts.joint = core::JointId::kHead;
    const double x = 1.0 - 0.1 * t;
    ts.measured_m = {x + (k % 2 == 0 ? 0.03 : -0.03), 0.0, 0.8};  // +-30 mm along x
    ts.filtered_m = {x + 0.01, 0.0, 0.8};
    ts.filtered_valid = true;
    tl.tracking.push_back(ts);
  }
  const JudgeResult r = hil::judge(s, tl, hil::JudgeConfig{});
  ASSERT_EQ(r.tracking.size(), 1U);
  EXPECT_NEAR(r.tracking[0].raw_rmse_axis_m, 0.03, 1e-9);
  EXPECT_NEAR(r.tracking[0].filtered_rmse_axis_m, 0.01, 1e-9);
  EXPECT_TRUE(r.pass);
  for (auto& ts : tl.tracking) ts.measured_m.x() += 0.06;
  EXPECT_FALSE(hil::judge(s, tl, hil::JudgeConfig{}).pass);
}

// ---- readers ----------------------------------------------------------------------------------

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("cellguard-hil-test-" + std::to_string(getpid()) + "-" + name))
      .string();
}

TEST(HilRobotLog, ReadsRowsByHeaderAndSkipsACutLastLine) {
  const std::string p = temp_path("traj.csv");
  {
    std::ofstream f(p);
    f << "t_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,planned_vx_mps,planned_vy_mps,planned_vz_mps,command,protective_stop,"
         "speed_scale,override_seq,source_stamp_ns,rx_ns\n";
    f << "100,0.3,-0.4,0.4,0,0.25,0,0,0.25,0,follow_path,0,1,7,90,95\n";
    f << "102,0.3,-0.39,0.4,0,0.25,0,0,0.25,0,stop,1,0,8,91,99\n";
    f << "104,0.3,-0.3";  // cut by a kill
  }
  std::vector<RobotSample> rows;
  std::string err;
  std::size_t skipped = 0;
  ASSERT_TRUE(hil::read_robot_trajectory(p, rows, err, &skipped)) << err;
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(skipped, 1U);
  EXPECT_EQ(rows[0].override_seq, 7U);
  EXPECT_EQ(rows[0].command, core::OverrideCommand::kFollowPath);
  EXPECT_FALSE(rows[0].stopping());
  EXPECT_TRUE(rows[1].stopping());
  EXPECT_DOUBLE_EQ(rows[1].pos_m.y(), -0.39);
  std::filesystem::remove(p);
  {
    std::ofstream f(p);
    f << "t_ns,x_m\n1,2\n";
  }
  rows.clear();
  EXPECT_FALSE(hil::read_robot_trajectory(p, rows, err));
  EXPECT_NE(err.find("lacks column"), std::string::npos) << err;
  std::filesystem::remove(p);
  EXPECT_FALSE(hil::read_robot_trajectory(p, rows, err));
}

/// Writes a record log by the documented format (rt/record_format.hpp): `ticks` ticks, each with
/// a camera frame and a robot state, stamped 1 ms apart; optionally without an End entry and cut
/// in the middle of the last entry (a controller killed with -9).
void write_log(const std::string& path, int ticks, bool clean_end) {
  namespace rec = rt::record;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  auto h = std::make_unique<rec::Header>();
  h->period_ns = kMs;
  const std::uint32_t version = rec::kVersion;
  const std::uint32_t header_size = sizeof(rec::Header);
  const std::uint32_t hcrc = rt::crc32(h.get(), sizeof(rec::Header));
  std::fwrite(rec::kMagic.data(), 1, 8, f);
  std::fwrite(&version, 4, 1, f);
  std::fwrite(&header_size, 4, 1, f);
  std::fwrite(h.get(), sizeof(rec::Header), 1, f);
  std::fwrite(&hcrc, 4, 1, f);
  auto slot = std::make_unique<rec::RecordSlot>();
  auto put = [&](const rec::RecordSlot& s, bool cut = false) {
    std::array<std::byte, 8> hdr{};
    const auto kind = static_cast<std::uint16_t>(s.kind);
    std::memcpy(hdr.data(), &kind, 2);
    std::memcpy(hdr.data() + 4, &s.size, 4);
    std::uint32_t crc = rt::crc32(hdr.data(), hdr.size());
    crc = rt::crc32(s.payload.data(), s.size, crc);
    std::fwrite(hdr.data(), 1, hdr.size(), f);
    std::fwrite(s.payload.data(), 1, cut ? s.size / 2 : s.size, f);
    if (!cut) std::fwrite(&crc, 4, 1, f);
  };
  auto cam = std::make_unique<core::ObstacleFrame>();
  auto robot = std::make_unique<core::RobotState>();
  for (int k = 1; k <= ticks; ++k) {
    cam->seq = static_cast<std::uint64_t>(k);
    cam->stamp_ns = kT0 + k * kMs - 3 * kMs;
    cam->count = 1;
    robot->seq = static_cast<std::uint64_t>(k);
    robot->stamp_ns = kT0 + k * kMs;
    rec::fill_slot(*slot, rec::EntryKind::kCamera, *cam);
    put(*slot);
    rec::fill_slot(*slot, rec::EntryKind::kRobot, *robot);
    put(*slot);
    rec::TickEntry t;
    t.tick = static_cast<std::uint64_t>(k);
    t.now_ns = kT0 + k * kMs;
    t.n_camera = 1;
    t.n_robot = 1;
    t.outputs.command.seq = static_cast<std::uint64_t>(k);
    t.outputs.state.mode = k > ticks / 2 ? core::SafetyMode::kHold : core::SafetyMode::kNormal;
    rec::fill_slot(*slot, t);
    put(*slot, !clean_end && k == ticks);
  }
  if (clean_end) {
    rec::EndEntry e;
    e.ticks_recorded = static_cast<std::uint64_t>(ticks);
    e.last_tick = static_cast<std::uint64_t>(ticks);
    rec::fill_slot(*slot, e);
    put(*slot);
  }
  std::fclose(f);
}

TEST(HilRecordLog, ReadsTicksAndConsumedRecords) {
  const std::string p = temp_path("clean.rec");
  write_log(p, 10, true);
  const hil::RecordLogData d = hil::read_record_log(p);
  EXPECT_TRUE(d.opened);
  EXPECT_TRUE(d.complete) << d.message;
  ASSERT_EQ(d.ticks.size(), 10U);
  EXPECT_EQ(d.ticks[3].override_seq, 4U);
  EXPECT_EQ(d.ticks[3].mode, core::SafetyMode::kNormal);
  EXPECT_EQ(d.ticks[9].mode, core::SafetyMode::kHold);
  ASSERT_EQ(d.consumed.size(), 20U);  // a camera frame and a robot state per tick
  EXPECT_EQ(d.consumed[0].stream, core::StreamId::kCamera);
  EXPECT_EQ(d.consumed[0].capture_ns, kT0 - 2 * kMs);
  EXPECT_EQ(d.consumed[0].tick_ns, kT0 + kMs);
  EXPECT_EQ(d.consumed[0].override_seq, 1U);
  EXPECT_EQ(d.consumed[0].count, 1U);
  std::filesystem::remove(p);
}

TEST(HilRecordLog, ALogCutByAKillIsReadUpToTheCut) {
  const std::string p = temp_path("cut.rec");
  write_log(p, 10, false);
  const hil::RecordLogData d = hil::read_record_log(p);
  EXPECT_TRUE(d.opened);
  EXPECT_FALSE(d.complete);
  EXPECT_EQ(d.ticks.size(), 9U);  // the tenth tick entry is cut in half
  EXPECT_FALSE(d.message.empty());
  std::filesystem::remove(p);
}

TEST(HilRecordLog, NotARecordLogIsReportedNotCrashed) {
  const std::string p = temp_path("junk.rec");
  {
    std::ofstream f(p);
    f << "this is not a record log at all, just text";
  }
  const hil::RecordLogData d = hil::read_record_log(p);
  EXPECT_TRUE(d.opened);
  EXPECT_TRUE(d.ticks.empty());
  EXPECT_NE(d.message.find("not a record log"), std::string::npos) << d.message;
  std::filesystem::remove(p);
  EXPECT_FALSE(hil::read_record_log(p).opened);
}

}  // namespace
