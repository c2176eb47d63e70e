// Scenario files (hil/README.md "Scenario files"): strict parsing with file:line:column errors,
// the scripted world (tracks, lighting, body model, scene tags). Bad scenario input must be a
// clear error, never a silent default (the rig's counterpart of SR-09).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cellguard/hil/scenario.hpp"
#include "cellguard/hil/world.hpp"

namespace {

using cellguard::hil::FaultKind;
using cellguard::hil::parse_scenario_file;
using cellguard::hil::parse_scenario_string;
using cellguard::hil::ScenarioResult;

const char* kMinimal = R"(duration_s: 5
robot:
  start_m: [0.3, -0.4, 0.4]
  target_m: [0.3, 0.3, 0.4]
)";

/// The only error of r, with its position.
::testing::AssertionResult one_error(const ScenarioResult& r, int line, int column, const std::string& key,
                                     const std::string& reason_part) {
  if (r.ok()) return ::testing::AssertionFailure() << "parsed, expected an error";
  if (r.errors.size() != 1) {
    std::string all;
    for (const auto& e : r.errors) all += e.format() + "\n";
    return ::testing::AssertionFailure() << r.errors.size() << " errors:\n" << all;
  }
  const auto& e = r.errors.front();
  if (e.line != line || e.column != column || e.key != key || e.reason.find(reason_part) == std::string::npos) {
    return ::testing::AssertionFailure() << "got " << e.format();
  }
  return ::testing::AssertionSuccess();
}

TEST(HilScenario, MinimalFileTakesDocumentedDefaults) {
  const ScenarioResult r = parse_scenario_string(kMinimal, "/tmp/some_name.yaml");
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  const auto& s = *r.scenario;
  EXPECT_EQ(s.name, "some_name");  // the file's stem
  EXPECT_DOUBLE_EQ(s.duration_s, 5.0);
  EXPECT_EQ(s.kinect, cellguard::hil::KinectMode::kSkeleton);
  EXPECT_DOUBLE_EQ(s.robot.speed_mps, 0.25);
  EXPECT_FALSE(s.robot.repeat);
  EXPECT_EQ(s.expect.max_collisions, 0);
  EXPECT_TRUE(s.expect.e2e_p99.set);
  EXPECT_DOUBLE_EQ(s.expect.e2e_p99.max_ms, 5.0);
  EXPECT_LT(s.expect.reaction.max_ms, 0.0);  // auto
  EXPECT_DOUBLE_EQ(s.light_gain(3.0), 1.0);
}

TEST(HilScenario, EveryShippedScenarioParses) {
  const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
  ASSERT_NE(src, nullptr) << "CELLGUARD_SOURCE_DIR is set by the test macro";
  std::size_t n = 0;
  for (const auto& dir : {std::string(src) + "/hil/scenarios", std::string(src) + "/hil/scenarios/extra"}) {
    for (const auto& f : std::filesystem::directory_iterator(dir)) {
      if (f.path().extension() != ".yaml") continue;
      const ScenarioResult r = parse_scenario_file(f.path().string());
      EXPECT_TRUE(r.ok()) << f.path() << ": " << (r.errors.empty() ? "" : r.errors.front().format());
      // CONVENTIONS 1: every shipped scenario says which requirements it verifies (the audit's matrix).
      if (r.ok()) {
        EXPECT_FALSE(r.scenario->requirements.empty()) << f.path() << ": no requirements: [SR-..] list";
      }
      ++n;
    }
  }
  // The issue's list: 4 from the paper + 10 beyond it (+ the depth tracking experiment).
  EXPECT_GE(n, 15U);
}

TEST(HilScenario, RequirementsAreAListOfWellFormedDistinctIds) {
  ScenarioResult r = parse_scenario_string(std::string(kMinimal) + "requirements: [SR-04, SR-03]\n", "f.yaml");
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  EXPECT_EQ(r.scenario->requirements, (std::vector<std::string>{"SR-04", "SR-03"}));
  EXPECT_TRUE(parse_scenario_string(kMinimal, "f.yaml").scenario->requirements.empty());  // optional key
  r = parse_scenario_string(std::string(kMinimal) + "requirements: [SR-04, SR-4]\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 23, "requirements[1]", "not a requirement ID"));
  r = parse_scenario_string(std::string(kMinimal) + "requirements: [SR-04, sr-05]\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 23, "requirements[1]", "not a requirement ID"));
  r = parse_scenario_string(std::string(kMinimal) + "requirements: [SR-04, SR-04]\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 23, "requirements[1]", "listed twice"));
  r = parse_scenario_string(std::string(kMinimal) + "requirements: SR-04\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 15, "requirements", "non-empty list"));
  r = parse_scenario_string(std::string(kMinimal) + "requirements: []\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 15, "requirements", "non-empty list"));
  r = parse_scenario_string(std::string(kMinimal) + "requirements: [[SR-04]]\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 16, "requirements[0]", "must be a string"));
}

TEST(HilScenario, UnknownTopLevelKeyIsAnErrorWithItsPosition) {
  const ScenarioResult r = parse_scenario_string(std::string(kMinimal) + "durration_s: 3\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 1, "durration_s", "unknown key"));
}

TEST(HilScenario, UnknownNestedKeyIsAnErrorWithItsPosition) {
  const ScenarioResult r = parse_scenario_string(std::string(kMinimal) + "  sped_mps: 0.2\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 3, "robot.sped_mps", "unknown key"));
  EXPECT_EQ(r.errors.front().format().rfind("f.yaml:5:3: robot.sped_mps: unknown key", 0), 0U)
      << r.errors.front().format();
}

TEST(HilScenario, WrongTypeAndRangeAreErrors) {
  EXPECT_TRUE(one_error(parse_scenario_string("duration_s: ten\nrobot: {}\n", "f.yaml"), 1, 13, "duration_s",
                        "must be a number"));
  const ScenarioResult r = parse_scenario_string(std::string(kMinimal) + "  speed_mps: 5\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 14, "robot.speed_mps", "must be in [0.01, 2]"));
  EXPECT_TRUE(one_error(parse_scenario_string("duration_s: 5\nrobot: {start_m: [1, 2], target_m: [0, 0, 0]}\n", "f.yaml"),
                        2, 18, "robot.start_m", "3 numbers"));
}

TEST(HilScenario, DuplicateKeysAreErrors) {
  const ScenarioResult r = parse_scenario_string(std::string(kMinimal) + "  target_m: [1, 2, 3]\n", "f.yaml");
  EXPECT_TRUE(one_error(r, 5, 3, "robot.target_m", "duplicate key"));
}

TEST(HilScenario, SyntaxErrorReportsYamlPosition) {
  const ScenarioResult r = parse_scenario_string("duration_s: 5\nrobot: {start_m: [0.3, 0.1\n", "f.yaml");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 1U);
  EXPECT_EQ(r.errors.front().key, "<syntax>");
  EXPECT_GE(r.errors.front().line, 2);
}

TEST(HilScenario, MissingRequiredKeysAreNamed) {
  const ScenarioResult r = parse_scenario_string("seed: 3\n", "f.yaml");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.errors.size(), 2U);
  EXPECT_EQ(r.errors[0].key, "duration_s");
  EXPECT_EQ(r.errors[1].key, "robot");
}

TEST(HilScenario, WaypointsMustBeInTimeOrder) {
  const std::string text = std::string(kMinimal) +
                           "obstacles:\n"
                           "  - shape: sphere\n"
                           "    path:\n"
                           "      - {t_s: 2.0, at_m: [0, 0, 0]}\n"
                           "      - {t_s: 1.0, at_m: [0, 0, 0]}\n";
  EXPECT_TRUE(one_error(parse_scenario_string(text, "f.yaml"), 9, 15, "obstacles[0].path[1].t_s", "non-decreasing"));
}

TEST(HilScenario, ShapeKeysOfAnotherShapeAreErrors) {
  const std::string text = std::string(kMinimal) +
                           "obstacles:\n"
                           "  - {shape: box, radius_m: 0.1, path: [0, 0, 0]}\n";
  EXPECT_TRUE(one_error(parse_scenario_string(text, "f.yaml"), 6, 28, "obstacles[0].radius_m", "not used by shape box"));
}

TEST(HilScenario, FaultEntriesAreChecked) {
  auto with_fault = [](const std::string& f) {
    return parse_scenario_string(std::string(kMinimal) + "faults:\n  - " + f + "\n", "f.yaml");
  };
  EXPECT_TRUE(one_error(with_fault("{t_s: 1, kind: explode}"), 6, 20, "faults[0].kind", "unknown fault"));
  EXPECT_TRUE(one_error(with_fault("{t_s: 1, kind: drop}"), 6, 5, "faults[0].stream", "camera | kinect"));
  EXPECT_TRUE(one_error(with_fault("{t_s: 1, kind: delay, stream: camera}"), 6, 5, "faults[0].delay_ms", "delay_ms"));
  EXPECT_TRUE(one_error(with_fault("{t_s: 1, kind: drop, stream: camera, gain: 2}"), 6, 48, "faults[0].gain",
                        "not used"));
  EXPECT_TRUE(one_error(with_fault("{t_s: 9, kind: kill_controller}"), 6, 11, "faults[0].t_s", "must be in [0, 5]"));
  EXPECT_TRUE(one_error(with_fault("{t_s: 1, kind: kill_controller, duration_s: 1}"), 6, 49, "faults[0].duration_s",
                        "final"));
  const ScenarioResult ok = with_fault("{t_s: 1.5, kind: delay, stream: kinect, delay_ms: 150, duration_s: 0.5}");
  ASSERT_TRUE(ok.ok()) << ok.errors.front().format();
  const auto& f = ok.scenario->faults.front();
  EXPECT_EQ(f.kind, FaultKind::kDelay);
  EXPECT_EQ(f.stream, cellguard::hil::StreamSel::kKinect);
  EXPECT_DOUBLE_EQ(f.delay_ms, 150.0);
  EXPECT_DOUBLE_EQ(f.duration_s, 0.5);
}

TEST(HilScenario, ExpectationsNameRealModesAndObjects) {
  EXPECT_TRUE(one_error(parse_scenario_string(std::string(kMinimal) + "expect: {modes_seen: [hover]}\n", "f.yaml"), 5,
                        23, "expect.modes_seen[0]", "unknown mode"));
  EXPECT_TRUE(one_error(
      parse_scenario_string(std::string(kMinimal) + "expect: {reaction: {hazard_of: nobody}}\n", "f.yaml"), 5, 32,
      "expect.reaction.hazard_of", "no obstacle or person"));
  const ScenarioResult r =
      parse_scenario_string(std::string(kMinimal) +
                                "expect:\n  reaction: {max_ms: 40, allowance_ms: 5, modes: [hold], onset: in_view}\n"
                                "  e2e_latency_p99: off\n",
                            "f.yaml");
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  EXPECT_DOUBLE_EQ(r.scenario->expect.reaction.max_ms, 40.0);
  EXPECT_DOUBLE_EQ(r.scenario->expect.reaction.allowance_ms, 5.0);
  EXPECT_FALSE(r.scenario->expect.e2e_p99.set);
  EXPECT_EQ(r.scenario->expect.onset, cellguard::hil::Expectations::Onset::kInView);
}

TEST(HilScenario, ContactAtRestNeedsAllowedAndAReason) {
  const ScenarioResult ok = parse_scenario_string(
      std::string(kMinimal) + "expect: {contact_at_rest: {allowed: true, reason: walks into the robot at rest}}\n", "f.yaml");
  ASSERT_TRUE(ok.ok()) << ok.errors.front().format();
  EXPECT_TRUE(ok.scenario->expect.contact_at_rest_allowed);
  EXPECT_EQ(ok.scenario->expect.contact_at_rest_reason, "walks into the robot at rest");
  const ScenarioResult dflt = parse_scenario_string(kMinimal, "f.yaml");
  ASSERT_TRUE(dflt.ok());
  EXPECT_FALSE(dflt.scenario->expect.contact_at_rest_allowed);
  EXPECT_FALSE(parse_scenario_string(std::string(kMinimal) + "expect: {contact_at_rest: {allowed: true}}\n", "f.yaml").ok());
  EXPECT_FALSE(
      parse_scenario_string(std::string(kMinimal) + "expect: {contact_at_rest: {allowed: true, reason: \" \"}}\n", "f.yaml").ok());
  EXPECT_FALSE(parse_scenario_string(std::string(kMinimal) + "expect: {contact_at_rest: allowed}\n", "f.yaml").ok());
  EXPECT_FALSE(parse_scenario_string(std::string(kMinimal) +
                                         "expect: {contact_at_rest: {allowed: true, reason: x, why: y}}\n", "f.yaml")
                   .ok());
}

TEST(HilScenario, ControllerConfigMustBeAMapping) {
  EXPECT_TRUE(one_error(parse_scenario_string(std::string(kMinimal) + "controller_config: [1]\n", "f.yaml"), 5, 20,
                        "controller_config", "mapping"));
}

TEST(HilScenario, MissingFileIsAnError) {
  const ScenarioResult r = parse_scenario_file("/nonexistent/cellguard/scenario.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors.front().format(), "/nonexistent/cellguard/scenario.yaml:0:0: <file>: cannot open the file");
}

TEST(HilWorld, TracksInterpolateAndHoldTheirEnds) {
  const cellguard::hil::Track t({{1.0, {0.0, 0.0, 0.0}}, {3.0, {2.0, 0.0, 1.0}}});
  EXPECT_TRUE(t.at(0.0).isApprox(Eigen::Vector3d(0.0, 0.0, 0.0)));
  EXPECT_TRUE(t.at(2.0).isApprox(Eigen::Vector3d(1.0, 0.0, 0.5)));
  EXPECT_TRUE(t.at(9.0).isApprox(Eigen::Vector3d(2.0, 0.0, 1.0)));
  EXPECT_TRUE(t.velocity(2.0).isApprox(Eigen::Vector3d(1.0, 0.0, 0.5)));
  EXPECT_TRUE(t.velocity(5.0).isZero());
}

TEST(HilWorld, LightingStepsRampsAndLightingFaults) {
  const ScenarioResult r = parse_scenario_string(std::string(kMinimal) +
                                                     "lighting:\n  - {t_s: 1, gain: 0.5}\n  - {t_s: 3, gain: 1.5, ramp_s: 1}\n"
                                                     "faults:\n  - {t_s: 4.5, kind: lighting, gain: 0.8}\n",
                                                 "f.yaml");
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  const auto& s = *r.scenario;
  EXPECT_DOUBLE_EQ(s.light_gain(0.5), 1.0);
  EXPECT_DOUBLE_EQ(s.light_gain(2.0), 0.5);
  EXPECT_DOUBLE_EQ(s.light_gain(3.5), 1.0);  // half-way through the ramp 0.5 -> 1.5
  EXPECT_DOUBLE_EQ(s.light_gain(4.2), 1.5);
  EXPECT_DOUBLE_EQ(s.light_gain(4.9), 0.8);
}

TEST(HilWorld, BodyModelFollowsTheScriptedJoints) {
  const ScenarioResult r = parse_scenario_string(std::string(kMinimal) +
                                                     "people:\n  - name: p\n    facing_deg: 180\n"
                                                     "    torso: [1.0, 0.0, 0.4]\n"
                                                     "    hand_right: [{t_s: 0, at_m: [0.9, 0, 0.3]}, {t_s: 2, at_m: [0.5, 0, 0.3]}]\n",
                                                 "f.yaml");
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  const auto& p = r.scenario->people.front();
  const auto pose = cellguard::hil::pose_at(p, 1.0);
  using J = cellguard::core::JointId;
  EXPECT_TRUE(pose.joint[static_cast<std::size_t>(J::kHandRight)].isApprox(Eigen::Vector3d(0.7, 0.0, 0.3)));
  EXPECT_TRUE(pose.joint[static_cast<std::size_t>(J::kTorso)].isApprox(Eigen::Vector3d(1.0, 0.0, 0.4)));
  // Default head above the torso; facing -x, so the person's left is -y.
  EXPECT_GT(pose.joint[static_cast<std::size_t>(J::kHead)].z(), 0.8);
  EXPECT_LT(pose.joint[static_cast<std::size_t>(J::kShoulderLeft)].y(), 0.0);
  EXPECT_GT(pose.joint[static_cast<std::size_t>(J::kShoulderRight)].y(), 0.0);
}

TEST(HilWorld, SceneIsEmptyBeforeTheStartAndTagsItsPrimitives) {
  const ScenarioResult r = parse_scenario_string(std::string(kMinimal) +
                                                     "obstacles:\n  - {name: u, shape: cylinder, radius_m: 0.1, height_m: 0.5,"
                                                     " path: [0.5, 0, 0], present: {from_s: 1}}\n"
                                                     "people:\n  - {name: p, torso: [1.2, 0, 0.4]}\n",
                                                 "f.yaml");
  ASSERT_TRUE(r.ok()) << r.errors.front().format();
  const auto& s = *r.scenario;
  const auto warm = cellguard::hil::world_at(s, -1.0);
  EXPECT_EQ(warm.scene.sphere_count + warm.scene.capsule_count + warm.scene.cylinder_count, 0U);
  const auto early = cellguard::hil::world_at(s, 0.5);
  EXPECT_EQ(early.scene.cylinder_count, 0U);  // not yet present
  const auto w = cellguard::hil::world_at(s, 2.0);
  ASSERT_EQ(w.scene.cylinder_count, 1U);
  EXPECT_EQ(w.cylinder_tag[0].owner, cellguard::hil::PrimitiveTag::Owner::kObstacle);
  ASSERT_GE(w.scene.sphere_count, 3U);  // head and two hands
  EXPECT_EQ(w.sphere_tag[0].owner, cellguard::hil::PrimitiveTag::Owner::kPerson);
  EXPECT_EQ(w.sphere_tag[0].part, cellguard::core::BodyPart::kHead);
  EXPECT_EQ(w.overflow, 0U);
  // Nothing of a person is drawn below the working plane (the table hides it).
  for (std::uint32_t i = 0; i < w.scene.capsule_count; ++i) {
    EXPECT_GE(std::min(w.scene.capsules[i].a_m.z, w.scene.capsules[i].b_m.z), 0.0);
  }
}

}  // namespace

TEST(HilScenario, CameraPhantomExpectationIsParsedAndChecked) {
  const ScenarioResult ok = parse_scenario_string(
      std::string(kMinimal) + "expect:\n  camera_phantom: {max_area_ratio: 2.0, margin_px: 500, fraction: 0.9}\n", "f.yaml");
  ASSERT_TRUE(ok.ok()) << (ok.errors.empty() ? "" : ok.errors.front().format());
  EXPECT_TRUE(ok.scenario->expect.camera_phantom.set);
  EXPECT_EQ(ok.scenario->expect.camera_phantom.max_area_ratio, 2.0);
  EXPECT_EQ(ok.scenario->expect.camera_phantom.margin_px, 500.0);
  EXPECT_EQ(ok.scenario->expect.camera_phantom.fraction, 0.9);
  const ScenarioResult none = parse_scenario_string(kMinimal, "f.yaml");
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none.scenario->expect.camera_phantom.set);  // opt-in per scenario
  const ScenarioResult bad = parse_scenario_string(
      std::string(kMinimal) + "expect:\n  camera_phantom: {max_area_ratio: 0.5}\n", "f.yaml");
  EXPECT_TRUE(one_error(bad, 6, 36, "expect.camera_phantom.max_area_ratio", "must be in [1, 100]"));
}
