// Record and replay (SR-11): a recorded run is reproduced bit for bit; any changed output or
// input is found at its tick; a record-ring overflow is marked in the log as a gap (never lost
// silently); truncated, corrupted or foreign files give a clear error with a byte offset and
// never crash (random truncations and byte flips).
#include <gtest/gtest.h>

#include <cellguard/rt/replay.hpp>
#include <random>

#include "record_helpers.hpp"

namespace {

using namespace rttest;
using rt::replay::Outcome;

class RecordReplay : public ::testing::Test {
 protected:
  // One scenario log shared by the tests of this suite (2 s, 2000 ticks).
  static void SetUpTestSuite() {
    scenario_path = new std::string(std::filesystem::temp_directory_path() / "cellguard-rt-tests-scenario.cgrec");
    std::filesystem::create_directories(std::filesystem::temp_directory_path());
    scenario_run = new ScenarioLog();
    *scenario_run = write_scenario_log(*scenario_path, 2 * kSec);
    // A shorter log for the fuzz tests (each replay of a damaged copy runs up to the damage).
    short_path = new std::string(std::filesystem::temp_directory_path() / "cellguard-rt-tests-short.cgrec");
    short_run = new ScenarioLog();
    *short_run = write_scenario_log(*short_path, 500 * kMs);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove(*scenario_path);
    std::filesystem::remove(*short_path);
    delete scenario_path;
    delete scenario_run;
    delete short_path;
    delete short_run;
  }
  static std::string* scenario_path;
  static ScenarioLog* scenario_run;
  static std::string* short_path;
  static ScenarioLog* short_run;
};
std::string* RecordReplay::scenario_path = nullptr;
ScenarioLog* RecordReplay::scenario_run = nullptr;
std::string* RecordReplay::short_path = nullptr;
ScenarioLog* RecordReplay::short_run = nullptr;

TEST_F(RecordReplay, ScenarioIsNotTrivial) {
  EXPECT_EQ(scenario_run->ticks, 2000U);
  // Start-up stop, normal running and at least one human-related mode.
  EXPECT_TRUE(scenario_run->modes.count(SafetyMode::kProtectiveStop));
  EXPECT_TRUE(scenario_run->modes.count(SafetyMode::kNormal));
  EXPECT_GE(scenario_run->modes.size(), 3U) << "the person must change the decisions";
}

TEST_F(RecordReplay, ReplayReproducesEveryOutputBitForBit) {
  const auto r = rt::replay::replay_file(*scenario_path);
  EXPECT_EQ(r.outcome, Outcome::kIdentical) << r.message;
  EXPECT_EQ(r.ticks_verified, scenario_run->ticks);
  EXPECT_TRUE(r.end_seen);
  EXPECT_EQ(r.end.ticks_recorded, scenario_run->ticks);
  EXPECT_EQ(r.end.gaps, 0U);
  // Camera and Kinect at 30 Hz for 2 s, robot every tick.
  EXPECT_GT(r.records, scenario_run->ticks + 100);
  EXPECT_EQ(r.params.recovery_holdoff_ns, rig_supervisor_params().recovery_holdoff_ns)
      << "the header carries the parameters core ran with";
}

TEST_F(RecordReplay, ACompactLogLeavesOutUnusedArraySlots) {
  // A full-size ObstacleFrame/SkeletonFrame/RobotState per entry would be far larger.
  const std::uint64_t full = scenario_run->ticks * (sizeof(core::RobotState) + sizeof(rt::record::TickEntry));
  EXPECT_LT(std::filesystem::file_size(*scenario_path), full);
}

TEST_F(RecordReplay, AChangedOutputIsReportedAtItsTickWithFieldAndValues) {
  auto b = read_bytes(*scenario_path);
  const auto entries = list_entries(b);
  std::size_t seen = 0;
  const std::uint64_t target_tick = 1234;
  for (const EntryPos& e : entries) {
    if (e.kind != rt::record::EntryKind::kTick || ++seen != target_tick) continue;
    rt::record::TickEntry t;
    std::memcpy(&t, &b[e.offset + 8], sizeof t);
    ASSERT_EQ(t.tick, target_tick);
    // The controller "published" a slightly different speed scale on that tick.
    t.outputs.command.speed_scale = std::nextafter(t.outputs.command.speed_scale, 2.0);
    std::memcpy(&b[e.offset + 8], &t, sizeof t);
    fix_crc(b, e);
  }
  const auto r = rt::replay::replay_bytes(b.data(), b.size());
  EXPECT_EQ(r.outcome, Outcome::kMismatch) << r.message;
  EXPECT_EQ(r.tick, target_tick);
  EXPECT_EQ(r.ticks_verified, target_tick - 1);
  EXPECT_EQ(r.field, "command.speed_scale");
  EXPECT_NE(r.recorded, r.replayed);
  EXPECT_NE(r.message.find("tick 1234"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("byte"), std::string::npos) << r.message;
}

TEST_F(RecordReplay, AChangedInputIsFoundByReplay) {
  auto b = read_bytes(*scenario_path);
  const auto entries = list_entries(b);
  // Move the person in one Kinect frame around the middle of the run by 20 cm.
  std::size_t kinect_seen = 0;
  std::size_t edited_index = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const EntryPos& e = entries[i];
    if (e.kind != rt::record::EntryKind::kKinect || ++kinect_seen != 30) continue;
    core::SkeletonFrame f;
    ASSERT_TRUE(rt::record::decode(reinterpret_cast<const std::byte*>(&b[e.offset + 8]), e.size, f));
    ASSERT_EQ(f.count, 1U);
    for (auto& j : f.persons[0].joints) j.pos_m.y += 0.2;
    std::vector<std::byte> payload(rt::record::kMaxPayloadBytes);
    ASSERT_EQ(rt::record::encode(f, payload.data()), e.size);
    std::memcpy(&b[e.offset + 8], payload.data(), e.size);
    fix_crc(b, e);
    edited_index = i;
  }
  ASSERT_GT(edited_index, 0U);
  // The tick that consumed the edited frame.
  std::uint64_t edited_tick = 0;
  for (std::size_t i = edited_index; i < entries.size(); ++i) {
    if (entries[i].kind == rt::record::EntryKind::kTick) {
      rt::record::TickEntry t;
      std::memcpy(&t, &b[entries[i].offset + 8], sizeof t);
      edited_tick = t.tick;
      break;
    }
  }
  const auto r = rt::replay::replay_bytes(b.data(), b.size());
  EXPECT_EQ(r.outcome, Outcome::kMismatch) << r.message;
  EXPECT_GE(r.tick, edited_tick) << "no output before the edit can differ";
}

TEST_F(RecordReplay, EveryTruncationIsReportedAsTruncatedWithAnOffsetInsideTheFile) {
  const auto b = read_bytes(*short_path);
  std::mt19937_64 rng(1);
  std::vector<std::size_t> lengths{0, 1, 7, 8, 15, 16, 17, b.size() - 1, b.size() - 4, b.size() - 5};
  for (int i = 0; i < 100; ++i) lengths.push_back(std::uniform_int_distribution<std::size_t>(0, b.size() - 1)(rng));
  std::sort(lengths.begin(), lengths.end());
  std::uint64_t prev_verified = 0;
  for (const std::size_t len : lengths) {
    const auto r = rt::replay::replay_bytes(b.data(), len);
    ASSERT_EQ(r.outcome, Outcome::kTruncated) << "length " << len << ": " << r.message;
    EXPECT_LE(r.byte_offset, len) << r.message;
    EXPECT_FALSE(r.message.empty());
    EXPECT_GE(r.ticks_verified, prev_verified) << "a longer prefix verifies at least as much";
    EXPECT_LE(r.ticks_verified, short_run->ticks);
    prev_verified = r.ticks_verified;
  }
}

TEST_F(RecordReplay, RandomByteFlipsAreAlwaysDetectedNeverCrash) {
  const auto orig = read_bytes(*short_path);
  std::mt19937_64 rng(2);
  int corrupt = 0;
  for (int i = 0; i < 150; ++i) {
    auto b = orig;
    // Every 10th flip lands in the preamble or header, the rest anywhere.
    const std::size_t hi = (i % 10 == 0) ? rt::record::kFilePreambleBytes + sizeof(rt::record::Header) + 3 : b.size() - 1;
    const std::size_t pos = std::uniform_int_distribution<std::size_t>(0, hi)(rng);
    const auto mask = static_cast<std::uint8_t>(std::uniform_int_distribution<int>(1, 255)(rng));
    b[pos] ^= mask;
    const auto r = rt::replay::replay_bytes(b.data(), b.size());
    ASSERT_TRUE(r.outcome == Outcome::kCorrupt || r.outcome == Outcome::kIncompatible ||
                r.outcome == Outcome::kTruncated)
        << "flip at byte " << pos << " gave " << rt::replay::to_string(r.outcome) << ": " << r.message;
    EXPECT_LE(r.byte_offset, pos) << "the error is reported at or before the damaged byte: " << r.message;
    EXPECT_FALSE(r.message.empty());
    corrupt += r.outcome == Outcome::kCorrupt ? 1 : 0;
  }
  EXPECT_GT(corrupt, 100) << "most flips land in CRC-protected payload";
}

TEST(RecordReplayFiles, ForeignEmptyAndMissingFiles) {
  const std::string text = "this is not a record log at all, it is just text\n";
  auto r = rt::replay::replay_bytes(text.data(), text.size());
  EXPECT_EQ(r.outcome, Outcome::kCorrupt);
  EXPECT_NE(r.message.find("bad magic at byte 0"), std::string::npos) << r.message;
  r = rt::replay::replay_bytes(text.data(), 0);
  EXPECT_EQ(r.outcome, Outcome::kTruncated);
  r = rt::replay::replay_file("/nonexistent/dir/log.cgrec");
  EXPECT_EQ(r.outcome, Outcome::kIoError);
  EXPECT_NE(r.message.find("cannot open"), std::string::npos);
}

TEST(RecordReplayFiles, OtherVersionAndLayoutAreIncompatible) {
  const std::string path = temp_path("v.cgrec");
  write_scenario_log(path, 50 * kMs);
  auto b = read_bytes(path);
  auto v = b;
  v[8] = 9;  // version 9
  auto r = rt::replay::replay_bytes(v.data(), v.size());
  EXPECT_EQ(r.outcome, Outcome::kIncompatible);
  EXPECT_EQ(r.byte_offset, 8U);
  // A header from a build with another record layout (CRC recomputed: a consistent file).
  auto l = b;
  rt::record::Header h;
  std::memcpy(&h, &l[16], sizeof h);
  h.sizeof_robot_state += 8;
  std::memcpy(&l[16], &h, sizeof h);
  const std::uint32_t crc = rt::crc32(&l[16], sizeof h);
  std::memcpy(&l[16 + sizeof h], &crc, 4);
  r = rt::replay::replay_bytes(l.data(), l.size());
  EXPECT_EQ(r.outcome, Outcome::kIncompatible);
  EXPECT_NE(r.message.find("layout"), std::string::npos) << r.message;
  // Parameters that core would reject.
  auto p = b;
  std::memcpy(&h, &p[16], sizeof h);
  h.params.danger.rho_m = -3.0;
  std::memcpy(&p[16], &h, sizeof h);
  const std::uint32_t crc2 = rt::crc32(&p[16], sizeof h);
  std::memcpy(&p[16 + sizeof h], &crc2, 4);
  r = rt::replay::replay_bytes(p.data(), p.size());
  EXPECT_EQ(r.outcome, Outcome::kIncompatible);
  std::filesystem::remove(path);
}

TEST(RecordReplayGap, RecordRingOverflowIsMarkedInTheLogAndReplayStopsThere) {
  const std::string path = temp_path("gap.cgrec");
  // The writer stalls for ticks 300..2800: far more than the record ring holds.
  const ScenarioLog run = write_scenario_log(path, 3 * kSec, [](std::uint64_t t) { return t >= 300 && t < 2800; });
  const auto r = rt::replay::replay_file(path);
  EXPECT_EQ(r.outcome, Outcome::kGap) << r.message;
  EXPECT_GT(r.tick, 300U);
  EXPECT_EQ(r.ticks_verified, r.tick - 1) << "everything before the gap is verified";
  EXPECT_NE(r.message.find("gap"), std::string::npos);
  EXPECT_NE(r.message.find("not recorded"), std::string::npos) << r.message;
  (void)run;
  std::filesystem::remove(path);
}

TEST(RecordReplayGap, AnOverflowAtShutdownIsReportedByTheEndEntry) {
  const std::string path = temp_path("tailgap.cgrec");
  // The writer stalls for the last 2.5 s: the ring overflows and no tick closes the gap.
  write_scenario_log(path, 3 * kSec, [](std::uint64_t t) { return t >= 500; });
  const auto r = rt::replay::replay_file(path);
  EXPECT_EQ(r.outcome, Outcome::kGap) << r.message;
  EXPECT_TRUE(r.end_seen);
  EXPECT_GT(r.end.unrecorded_tail_ticks, 0U);
  EXPECT_NE(r.message.find("were not recorded"), std::string::npos) << r.message;
  std::filesystem::remove(path);
}

TEST(RecordWriterErrors, UnwritablePathIsAnErrorNamingTheKey) {
  rt::RecordWriter w;
  const core::Status s = w.open("/nonexistent/dir/x.cgrec", rig_supervisor_params());
  EXPECT_FALSE(s.ok());
  EXPECT_STREQ(s.field, "record.path");
  EXPECT_NE(w.last_error().find("/nonexistent/dir/x.cgrec"), std::string::npos);
}

TEST(RecordFormat, CompactEncodingRoundTripsAndRejectsInconsistentPayloads) {
  core::RobotState r;
  r.seq = 5;
  r.capsule_count = 2;
  r.capsules[0].radius_m = 0.1;
  r.capsules[1].radius_m = 0.2;
  r.applied_override_seq = 77;  // after the array: the suffix must survive
  std::vector<std::byte> buf(rt::record::kMaxPayloadBytes);
  const std::uint32_t n = rt::record::encode(r, buf.data());
  EXPECT_EQ(n, sizeof(core::RobotState) - (core::kMaxCapsules - 2) * sizeof(core::Capsule));
  core::RobotState back;
  ASSERT_TRUE(rt::record::decode(buf.data(), n, back));
  EXPECT_EQ(back.seq, 5U);
  EXPECT_EQ(back.capsules[1].radius_m, 0.2);
  EXPECT_EQ(back.applied_override_seq, 77U);
  EXPECT_FALSE(rt::record::decode(buf.data(), n - 1, back)) << "size not a whole number of elements";
  EXPECT_FALSE(rt::record::decode(buf.data(), n + static_cast<std::uint32_t>(sizeof(core::Capsule)), back))
      << "more elements than the count says";
  // An out-of-range count is preserved (core will reject the record), only capacity elements kept.
  core::ObstacleFrame f;
  f.count = 99;
  const std::uint32_t m = rt::record::encode(f, buf.data());
  core::ObstacleFrame g;
  ASSERT_TRUE(rt::record::decode(buf.data(), m, g));
  EXPECT_EQ(g.count, 99U);
}

}  // namespace
