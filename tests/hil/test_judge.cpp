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

// ISO/TS 15066 SSM promises a robot at standstill at contact, not that no contact happens: a
// contact with the robot at rest (every sample of the episode at <= 1 mm/s, from the applied
// motion) is counted apart from a collision (the robot moving in the contact) and fails too,
// unless the scenario allows it with a reason. The oracle is the scripted geometry: a ball of
// radius 0.1 m rolling at 0.125 m/s from 0.5 m beside the TCP (tool radius 0.05) touches it at
// t = (0.5 - 0.15) / 0.125 = 2.8 s and stays there.
const char* kBallRollsIntoTheTcp =
    "obstacles:\n  - name: ball\n    shape: sphere\n    radius_m: 0.1\n"
    "    path: [{t_s: 0, at_m: [0.5, -1, 0.4]}, {t_s: 4, at_m: [0.0, -1, 0.4]}]\n";

TEST(HilJudge, AContactWithTheRobotAtRestIsCountedApartAndFailsUnlessAllowed) {
  const Timeline rest = straight_run(0.0, 6.0);  // the TCP stands at (0, -1, 0.4)
  const JudgeResult r =
      hil::judge(scenario(std::string(kBallRollsIntoTheTcp) + "expect: {hazard: none, e2e_latency_p99: off}\n"), rest,
                 hil::JudgeConfig{});
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.contacts_at_rest, 1);
  ASSERT_TRUE(r.first_contact_at_rest_s.has_value());
  EXPECT_NEAR(*r.first_contact_at_rest_s, 2.8, 0.003);
  EXPECT_EQ(r.first_contact_at_rest_with, "ball");
  const Check* c = find(r, "contacts_at_rest");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);  // not allowed by default
  const Check* coll = find(r, "collisions");
  ASSERT_NE(coll, nullptr);
  EXPECT_TRUE(coll->pass);
  EXPECT_FALSE(r.pass);
  // Allowed with a reason: the same contact passes, still counted and reported.
  const JudgeResult a = hil::judge(
      scenario(std::string(kBallRollsIntoTheTcp) +
               "expect: {hazard: none, e2e_latency_p99: off, contact_at_rest: {allowed: true, reason: rolls in}}\n"),
      rest, hil::JudgeConfig{});
  EXPECT_EQ(a.contacts_at_rest, 1);
  EXPECT_EQ(a.collisions, 0);
  const Check* ca = find(a, "contacts_at_rest");
  ASSERT_NE(ca, nullptr);
  EXPECT_TRUE(ca->pass);
  EXPECT_NE(ca->detail.find("rolls in"), std::string::npos);
  EXPECT_TRUE(a.pass);
  const nlohmann::json j = a.to_json();
  EXPECT_EQ(j["contacts_at_rest"], 1);
  EXPECT_EQ(j["first_contact_at_rest_with"], "ball");
}

TEST(HilJudge, AContactWhileTheRobotMovesIsACollisionEvenWhereRestIsAllowed) {
  const std::string allowed =
      "expect: {hazard: none, e2e_latency_p99: off, contact_at_rest: {allowed: true, reason: rolls in}}\n";
  // The TCP creeps at 2 mm/s (above the 1 mm/s standstill threshold) into the same ball.
  const JudgeResult creep = hil::judge(scenario(std::string(kBallRollsIntoTheTcp) + allowed), straight_run(0.002, 6.0),
                                       hil::JudgeConfig{});
  EXPECT_EQ(creep.collisions, 1);
  EXPECT_EQ(creep.contacts_at_rest, 0);
  EXPECT_FALSE(creep.pass);
  // At rest when the ball arrives (2.8 s), then the robot starts moving inside the contact at
  // 3.0 s: the episode is a contact at rest and then a collision.
  Timeline tl = straight_run(0.0, 6.0);
  for (RobotSample& rs : tl.robot) {
    const double t = static_cast<double>(rs.t_ns - kT0) * 1e-9;
    if (t > 3.0) {
      rs.pos_m.y() = -1.0 + 0.05 * (t - 3.0);
      rs.vel_mps = {0.0, 0.05, 0.0};
    }
  }
  const JudgeResult late = hil::judge(scenario(std::string(kBallRollsIntoTheTcp) + allowed), tl, hil::JudgeConfig{});
  EXPECT_EQ(late.contacts_at_rest, 1);
  EXPECT_EQ(late.collisions, 1);
  ASSERT_TRUE(late.first_collision_s.has_value());
  EXPECT_NEAR(*late.first_collision_s, 3.0, 0.003);
  EXPECT_FALSE(late.pass);
  // A robot whose logged velocity is 0 but whose position steps (the applied motion) is moving.
  Timeline jump = straight_run(0.0, 6.0);
  for (RobotSample& rs : jump.robot) {
    if (static_cast<double>(rs.t_ns - kT0) * 1e-9 > 3.0) rs.pos_m.y() = -0.99;
  }
  const JudgeResult j = hil::judge(scenario(std::string(kBallRollsIntoTheTcp) + allowed), jump, hil::JudgeConfig{});
  EXPECT_EQ(j.collisions, 1);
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

// ---- SSM against the truth (SR-03) ---------------------------------------------------------------

/// A person far beside the path whose right hand rests at (0, 0.5, 0.4) on the robot's line:
/// the hand sphere (r 0.05) is what the TCP ball (r 0.05) meets first.
const char* kHandOnThePath =
    "people:\n  - name: op\n    facing_deg: 180\n    torso: [2.0, 0.5, 0.35]\n    head: [2.0, 0.5, 0.82]\n"
    "    hand_right: [0.0, 0.5, 0.4]\n"
    "expect: {hazard: none, e2e_latency_p99: off, collisions: 1000}\n";

hil::JudgeConfig ssm_config(hil::HumanSpeed model) {
  hil::JudgeConfig c;
  c.ssm.tool_radius_m = 0.05;
  c.human_speed = model;
  return c;
}

TEST(HilSsm, ARobotClosingInsideSpIsAViolationForBothModels_SR03) {
  const Scenario s = scenario(kHandOnThePath);
  const JudgeResult r = hil::judge(s, straight_run(0.25, 8.0), ssm_config(hil::HumanSpeed::kMeasured));
  ASSERT_TRUE(r.ssm.people);
  EXPECT_GE(r.ssm.robot_primitives, 1U);
  // Measured (the hand is still): S_p(0.25) = 0.25 * 0.05 + 0.25^2 / 4 + 0.17 = 0.198 m; the
  // separation to the hand is 0.5 - y - 0.1, so the robot closes inside S_p from y = 0.202 to
  // the hand (y = 0.5); through it and beyond, moving away, S_p is 0.17 - 0.25 (0.05 + 0.0625)
  // = 0.142 m until y = 0.742: 0.54 m at 0.25 m/s = 2.16 s.
  EXPECT_NEAR(r.ssm.measured.violation_ms, 2160.0, 40.0);
  // Constant (ISO 13855): 2.0 m/s below 0.5 m: S_p = 2.0 (0.05 + 0.125) + 0.198 = 0.548 > 0.5,
  // so from the moment the separation drops below 0.5 m (y = -0.1); beyond the hand, moving
  // away, S_p = 0.35 + 0.142 = 0.492 m until y = 1.092, after the run's end (y = 1.0): 4.4 s.
  EXPECT_NEAR(r.ssm.constant.violation_ms, 4400.0, 40.0);
  EXPECT_GT(r.ssm.constant.worst_deficit_m, 0.5);  // through the hand: contact and beyond
  EXPECT_NE(r.ssm.constant.worst_pair.find("op:arm"), std::string::npos) << r.ssm.constant.worst_pair;
  const Check* c = find(r, "ssm_violation_ms");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->judged);
  EXPECT_FALSE(c->pass);
  EXPECT_DOUBLE_EQ(c->value, r.ssm.measured.violation_ms);  // the cell's model decides
  EXPECT_FALSE(r.pass);
}

TEST(HilSsm, AStandingRobotNeverViolatesARetreatingOneOnlyUntilItCanStopInTime_SR03) {
  const Scenario s = scenario(kHandOnThePath);
  // Standing 0.05 m from the hand: inside every S_p, but at rest (what a stop ends in).
  Timeline still = straight_run(0.0, 4.0);
  for (RobotSample& rs : still.robot) rs.pos_m.y() = 0.35;
  JudgeResult r = hil::judge(s, still, ssm_config(hil::HumanSpeed::kConstant));
  EXPECT_EQ(r.ssm.constant.violation_ms, 0.0);
  EXPECT_EQ(r.ssm.measured.violation_ms, 0.0);
  // Moving away from the hand (-y) at 0.25 m/s from right beside it (separation 0.05 + 0.25 t):
  // a stop now would take T_s = 0.125 s, the point backing off 0.25 (0.05 + 0.0625) = 0.028 m
  // meanwhile. Measured (the hand is still): S_p = 0.17 - 0.028 = 0.142 m, inside until
  // t = 0.369 s. Constant: the hand may close at 2.0 m/s (0.35 m): S_p = 0.492 m, until 1.768 s.
  Timeline away = straight_run(-0.25, 4.0);
  for (RobotSample& rs : away.robot) rs.pos_m.y() += 1.35;
  r = hil::judge(s, away, ssm_config(hil::HumanSpeed::kConstant));
  EXPECT_NEAR(r.ssm.measured.violation_ms, 369.0, 6.0);
  EXPECT_NEAR(r.ssm.constant.violation_ms, 1768.0, 6.0);
  // The same retreat from 0.55 m: the constant S_p there (1.6 m/s beyond 0.5 m) is 0.422 m.
  Timeline far = straight_run(-0.25, 4.0);
  for (RobotSample& rs : far.robot) rs.pos_m.y() += 0.85;
  r = hil::judge(s, far, ssm_config(hil::HumanSpeed::kConstant));
  EXPECT_EQ(r.ssm.constant.violation_ms, 0.0);
  EXPECT_EQ(r.ssm.measured.violation_ms, 0.0);
  const Check* c = find(r, "ssm_violation_ms");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->pass);
}

TEST(HilSsm, ProtectiveDistanceIsTheStopOfARobotBrakingAlongItsPath_SR03) {
  // The judge's S_p against a step-by-step simulation of the stop (the simulated robot's rule:
  // the velocity moves towards 0 by at most a dt per step, i.e. along its path) and of a human
  // closing at v_h: the separation left at rest must be exactly C + Z_d + Z_r.
  hil::SsmJudgeTerms t;
  const Eigen::Vector3d u(1.0, 0.0, 0.0);  // robot -> human
  for (const Eigen::Vector3d& v0 : {Eigen::Vector3d(0.3, 0.9, 0.0), Eigen::Vector3d(0.25, 0.0, 0.0),
                                    Eigen::Vector3d(-0.2, 0.5, 0.1), Eigen::Vector3d(0.05, -1.0, 0.0)}) {
    for (const double v_h : {0.0, 1.0, 1.6}) {
      const double dt = 1e-6;
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      Eigen::Vector3d v = v0;
      double human = 0.0;
      double time = 0.0;
      for (; time < t.t_r_s; time += dt) {
        p += v * dt;
        human += v_h * dt;
      }
      while (v.norm() > 0.0) {
        const double dv = t.a_mps2 * dt;
        v = v.norm() <= dv ? Eigen::Vector3d::Zero() : Eigen::Vector3d(v - v.normalized() * dv);
        p += v * dt;
        human += v_h * dt;
      }
      const double needed = human + p.dot(u) + t.c_m + t.z_d_m + t.z_r_m;
      EXPECT_NEAR(hil::protective_distance(v_h, v0, u, t), needed, 1e-5) << v0.transpose() << " v_h " << v_h;
    }
  }
  // Mostly across the human (0.9 m/s) with a small closing part (0.3 m/s): the stop takes
  // |v| / a = 0.47 s, not 0.15 s, in which a 1.6 m/s human closes 0.76 m.
  EXPECT_GT(hil::protective_distance(1.6, Eigen::Vector3d(0.3, 0.9, 0.0), u, t), 1.09);
}

TEST(HilSsm, EveryLinkOfTheTrajectoryLogIsJudgedWithItsOwnSpeed_SR03) {
  const Scenario s = scenario(kHandOnThePath);
  // The TCP stands far away; a link of the robot sweeps its free end along +y towards the hand.
  Timeline tl = straight_run(0.0, 5.6);  // the link's end travels from y = -1.0 to 0.4
  for (std::size_t i = 0; i < tl.robot.size(); ++i) {
    RobotSample& rs = tl.robot[i];
    rs.pos_m = {0.0, -1.5, 0.4};
    rs.link_count = 1;
    rs.links[0].a_m = {0.0, -1.5, 0.4};
    rs.links[0].b_m = {0.0, -1.0 + 0.25 * 0.002 * static_cast<double>(i), 0.4};
    rs.links[0].radius_m = 0.05;
  }
  const JudgeResult r = hil::judge(s, tl, ssm_config(hil::HumanSpeed::kMeasured));
  EXPECT_EQ(r.ssm.robot_primitives, 2U);  // the TCP ball and the link
  // Inside the measured S_p (0.198 m) from y = 0.202 to the end at 0.4: 0.198 m at 0.25 m/s.
  EXPECT_NEAR(r.ssm.measured.violation_ms, 792.0, 40.0);
  EXPECT_NE(r.ssm.measured.worst_pair.find("link0"), std::string::npos) << r.ssm.measured.worst_pair;
}

TEST(HilSsm, MeasuredModelUsesTheHumansTrueClosingSpeed_SR03) {
  // The hand comes at 1 m/s towards a robot creeping towards it at 0.02 m/s (just above the
  // judge's closing epsilon): the measured S_p grows with the hand's true speed.
  const Scenario s = scenario(
      "people:\n  - name: op\n    facing_deg: 180\n    torso: [2.0, 0.5, 0.35]\n    head: [2.0, 0.5, 0.82]\n"
      "    hand_right:\n      - {t_s: 0.0, at_m: [0.0, 2.5, 0.4]}\n      - {t_s: 4.0, at_m: [0.0, -1.5, 0.4]}\n"
      "expect: {hazard: none, e2e_latency_p99: off, collisions: 1000}\n");
  const JudgeResult slow = hil::judge(s, straight_run(0.02, 4.0), ssm_config(hil::HumanSpeed::kMeasured));
  // Robot 0.02 m/s, hand 1 m/s: measured S_p = 1.0 (0.05 + 0.01) + 0.02 * 0.05 + 0.0001 + 0.17
  // ~ 0.231 m (0.171 m if the hand stood still), the constant one 2.0 (0.06) + 0.171 = 0.291 m
  // or more: the measured model is inside S_p for a shorter time.
  EXPECT_GT(slow.ssm.measured.violation_ms, 0.0);
  EXPECT_LT(slow.ssm.measured.violation_ms, slow.ssm.constant.violation_ms);
  EXPECT_NEAR(slow.ssm.measured.worst_human_closing_mps, 1.0, 0.05);
}

// A narrow overhead camera 2 m above the working plane: it sees x in [-0.2, 0.2] there.
bool narrow_overhead_camera(core::CameraModel& cam) {
  core::CameraIntrinsics in;
  in.fx = in.fy = 2000.0;
  in.cx = 320.0;
  in.cy = 240.0;
  in.width = 640;
  in.height = 480;
  Eigen::Matrix4d cfw = Eigen::Matrix4d::Identity();
  cfw(1, 1) = -1.0;  // looking down: camera z = -world z
  cfw(2, 2) = -1.0;
  cfw(2, 3) = 2.0;   // 2 m above the plane
  return cam.init(in, cfw).ok();
}

TEST(HilJudge, InViewOnsetOfAHeadNeedsTheHeadInView) {
  // The narrow overhead camera: the person's hand is in view, the head (within rho of the TCP)
  // is not.
  core::CameraModel cam;
  ASSERT_TRUE(narrow_overhead_camera(cam));
  const std::string people =
      "people:\n  - name: op\n    facing_deg: 180\n    torso: [0.7, 0.0, 0.35]\n    head: [0.6, 0.0, 0.8]\n"
      "    hand_right: [0.1, 0.1, 0.4]\n";
  hil::JudgeConfig cfg;
  cfg.camera = &cam;
  const Scenario head = scenario(people + "expect: {e2e_latency_p99: off, reaction: {max_ms: 100, hazard_of: op, part: head, onset: in_view}}\n");
  const JudgeResult rh = hil::judge(head, straight_run(0.25, 4.0), cfg);
  EXPECT_FALSE(rh.hazard_onset_s.has_value()) << "the hand in view made the head count as seen";
  const Scenario arm = scenario(people + "expect: {e2e_latency_p99: off, reaction: {max_ms: 100, hazard_of: op, part: arm, onset: in_view}}\n");
  const JudgeResult ra = hil::judge(arm, straight_run(0.25, 4.0), cfg);
  EXPECT_TRUE(ra.hazard_onset_s.has_value());
}

TEST(HilJudge, DangerIndexOnsetOfAHeadTheKinectTracksNeedsNoCamera) {
  // The head strategy's trigger (core views.cpp) is a camera obstacle with the person's joints
  // or a Kinect-only hazard: a head outside the overhead camera's image but on the skeleton
  // stream is a hazard (two_people: anna's head at y = 0.35 projects beyond the image edge).
  core::CameraModel cam;
  ASSERT_TRUE(narrow_overhead_camera(cam));
  hil::JudgeConfig cfg;
  cfg.camera = &cam;
  const std::string person =
      "people:\n  - name: op\n    facing_deg: 180\n    torso: [0.7, 0.0, 0.35]\n    head: [0.6, 0.0, 0.8]\n";
  const std::string expect =
      "expect: {e2e_latency_p99: off, reaction: {max_ms: 100, hazard_of: op, part: head, onset: danger_index}}\n";
  const JudgeResult tracked = hil::judge(scenario(person + expect), straight_run(0.25, 4.0), cfg);
  ASSERT_TRUE(tracked.hazard_onset_s.has_value()) << "a head the Kinect tracks is a hazard without the camera";
  EXPECT_GT(*tracked.hazard_onset_s, 0.5);  // within rho and DI > F only once the TCP is close enough
  const JudgeResult hidden =
      hil::judge(scenario(person + "    kinect_hidden: {from_s: 0.0, until_s: 4.0}\n" + expect), straight_run(0.25, 4.0), cfg);
  EXPECT_FALSE(hidden.hazard_onset_s.has_value()) << "neither sensor sees the head";
}

TEST(HilRobotLog, ReadsTheLinkColumnsOfConvention3) {
  const std::string p = (std::filesystem::temp_directory_path() / "cellguard_links.csv").string();
  {
    std::ofstream f(p);
    f << "t_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,planned_vx_mps,planned_vy_mps,planned_vz_mps,command,protective_stop,"
         "speed_scale,override_seq,source_stamp_ns,rx_ns,cap0_ax,cap0_ay,cap0_az,cap0_bx,cap0_by,cap0_bz,cap0_r,"
         "cap1_ax,cap1_ay,cap1_az,cap1_bx,cap1_by,cap1_bz,cap1_r\n";
    f << "1,0.3,0,0.4,0,0,0,0,0,0,stop,1,0,0,0,0,0,0,0,0.3,0,0.4,0.06,0.3,0,0.4,0.3,0,0.4,0.05\n";
    f << "2,0.3,0,0.4,0,0,0,0,0,0,stop,1,0,0,0,0,0,0,0,0.3,0,0.4,0.06,nan,nan,nan,nan,nan,nan,nan\n";
  }
  std::vector<RobotSample> rows;
  std::string err;
  ASSERT_TRUE(hil::read_robot_trajectory(p, rows, err)) << err;
  ASSERT_EQ(rows.size(), 2U);
  EXPECT_EQ(rows[0].link_count, 2);
  EXPECT_DOUBLE_EQ(rows[0].links[0].b_m.x(), 0.3);
  EXPECT_DOUBLE_EQ(rows[0].links[0].radius_m, 0.06);
  EXPECT_DOUBLE_EQ(rows[0].links[1].radius_m, 0.05);
  EXPECT_EQ(rows[1].link_count, 1);  // the robot reported one link fewer
  std::filesystem::remove(p);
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

// ---- phantom check (expect.camera_phantom, issue 15) ----------------------------------------
// The crate (0.2 x 0.2 x 0.3 m) seen by the paper's camera, 1.8 m above the floor, f = 1100 px at
// 1280x960: its top face alone is 0.2 * 1100 / 1.5 = 147 px square (21 500 px), so the truth's
// projected area is at least that. A blob of 20 000 px is the crate; one of 600 000 px (half the
// frame) is the phantom.
namespace {
core::CameraModel paper_camera() {
  core::CameraIntrinsics in;
  in.fx = in.fy = 1100.0;
  in.cx = 639.5;
  in.cy = 479.5;
  in.width = 1280;
  in.height = 960;
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.block<3, 3>(0, 0) << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  t.block<3, 1>(0, 3) << 0.428, -0.105, 1.8;
  core::CameraModel m;
  EXPECT_TRUE(m.init(in, t).ok());
  return m;
}

JudgeResult judge_camera_areas(const std::vector<std::pair<double, std::uint32_t>>& area_flags, bool with_camera = true) {
  const Scenario s = scenario(
      "obstacles:\n  - {name: crate, shape: box, size_m: [0.2, 0.2, 0.3], grey: 200, path: [0.3, -0.2, 0.0]}\n"
      "expect: {hazard: none, camera_phantom: {max_area_ratio: 1.5, margin_px: 2000, fraction: 0.98}}\n");
  Timeline tl = straight_run(0.0, 2.0);
  for (std::size_t k = 0; k < area_flags.size(); ++k) {
    hil::ConsumedRecord c;
    c.stream = core::StreamId::kCamera;
    const std::size_t i = 16 * k + 5;
    c.tick_ns = tl.ticks[i].now_ns;
    c.capture_ns = c.tick_ns - 3 * kMs;
    c.override_seq = tl.ticks[i].override_seq;
    c.count = 1;
    c.area_px = area_flags[k].first;
    c.flags = area_flags[k].second;
    tl.consumed.push_back(c);
  }
  static const core::CameraModel cam = paper_camera();
  hil::JudgeConfig cfg;
  cfg.camera = with_camera ? &cam : nullptr;
  return hil::judge(s, tl, cfg);
}
}  // namespace

TEST(HilJudge, PhantomCheckFailsOneGiantBlobAndPassesTheCrate) {
  std::vector<std::pair<double, std::uint32_t>> frames(60, {20'000.0, 0U});
  JudgeResult r = judge_camera_areas(frames);
  const Check* c = find(r, "camera_phantom");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->pass) << c->detail;
  EXPECT_EQ(r.camera_phantom_frames, 0U);
  EXPECT_LT(r.camera_worst_area_ratio, 1.0);
  EXPECT_GT(r.camera_worst_area_ratio, 0.2);  // 20 000 px against at least 1.5 x 21 500 + 2000
  // Two frames of the giant blob among 60: 96.7 % < 98 % -> fails, and both counted.
  frames[30].first = 600'000.0;
  frames[31].first = 600'000.0;
  r = judge_camera_areas(frames);
  c = find(r, "camera_phantom");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);
  EXPECT_EQ(r.camera_phantom_frames, 2U);
  EXPECT_NE(c->detail.find("phantom frames 2"), std::string::npos) << c->detail;
}

TEST(HilJudge, PhantomCheckCountsBlindFramesApartAndNeedsACamera) {
  // Frames flagged learning (lighting unknown: the controller stops) are not trusted claims:
  // counted as blind, not as phantoms, whatever their blob area.
  std::vector<std::pair<double, std::uint32_t>> frames(60, {20'000.0, 0U});
  for (std::size_t k = 20; k < 30; ++k) frames[k] = {900'000.0, core::kObstacleLearning};
  JudgeResult r = judge_camera_areas(frames);
  const Check* c = find(r, "camera_phantom");
  ASSERT_NE(c, nullptr);
  EXPECT_TRUE(c->pass) << c->detail;
  EXPECT_EQ(r.camera_blind_frames, 10U);
  EXPECT_EQ(r.camera_phantom_frames, 0U);
  // Without the camera model the truth cannot be projected: the check fails, it does not pass.
  r = judge_camera_areas(frames, false);
  c = find(r, "camera_phantom");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);
  // Only blind frames: nothing trusted to judge -> fails.
  std::vector<std::pair<double, std::uint32_t>> blind(60, {0.0, core::kObstacleLearning});
  r = judge_camera_areas(blind);
  c = find(r, "camera_phantom");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->pass);
}
