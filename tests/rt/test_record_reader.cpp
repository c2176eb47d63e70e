// The one record-log reader (rt/record_reader.hpp) and the record logs kept as test data
// (tests/rt/data/record_logs, recorded by the HIL rig with an earlier build):
//   - format: every committed log reads to its End entry, tick after tick, whatever core
//     decides today (old logs stay readable, CONVENTIONS 4);
//   - bit for bit: `cellguard replay`'s engine reproduces every recorded output (SR-11); a
//     change that deliberately alters core's decisions re-records them (record.sh);
//   - a gap does not end reading: the reader goes on at the tick after it (what the HIL needs).
#include <gtest/gtest.h>

#include <cellguard/rt/record_reader.hpp>
#include <cellguard/rt/replay.hpp>
#include <cstdlib>
#include <filesystem>

#include "record_helpers.hpp"

namespace {

namespace fs = std::filesystem;
namespace rec = cellguard::rt::record;
using rttest::kSec;

/// The logs of today's format (bit for bit) in record_logs/, the logs of older formats (read
/// only) in record_logs/v<N>/.
std::vector<fs::path> committed_logs(const char* sub = "") {
  const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
  std::vector<fs::path> out;
  if (src == nullptr) return out;
  for (const auto& e : fs::directory_iterator(fs::path(src) / "tests/rt/data/record_logs" / sub)) {
    if (e.path().extension() == ".rec") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(RecordLogData, SR11_CommittedLogsAreReadableToTheirEnd) {
  auto logs = committed_logs();
  ASSERT_GE(logs.size(), 4U) << "tests/rt/data/record_logs/*.rec (CELLGUARD_SOURCE_DIR set by CTest)";
  const auto v1 = committed_logs("v1");
  ASSERT_GE(v1.size(), 4U) << "tests/rt/data/record_logs/v1/*.rec: the format-1 logs of main @3c607be";
  logs.insert(logs.end(), v1.begin(), v1.end());
  const auto v2 = committed_logs("v2");
  ASSERT_GE(v2.size(), 4U) << "tests/rt/data/record_logs/v2/*.rec: the format-2 logs of main @33850b1";
  logs.insert(logs.end(), v2.begin(), v2.end());
  for (const fs::path& p : logs) {
    EXPECT_LT(fs::file_size(p), 3U << 19) << p << ": keep the test data small (1.5 MiB each)";
    rec::Reader r;
    ASSERT_EQ(r.open(p.string()), rec::ReadStatus::kOk) << p << ": " << r.message();
    std::uint64_t ticks = 0;
    std::uint64_t records = 0;
    std::uint64_t last_tick = 0;
    rec::ReadStatus st;
    while ((st = r.next()) == rec::ReadStatus::kTick) {
      ++ticks;
      records += r.tick().records();
      EXPECT_EQ(r.tick().tick.tick, last_tick + 1) << p;
      last_tick = r.tick().tick.tick;
    }
    ASSERT_EQ(st, rec::ReadStatus::kEnd) << p << ": " << r.message();
    EXPECT_EQ(r.end().ticks_recorded, ticks) << p;
    EXPECT_GT(ticks, 500U) << p;
    EXPECT_GT(records, ticks) << p << ": every tick of a real run consumes the robot state and more";
    EXPECT_EQ(r.next(), rec::ReadStatus::kEnd) << "after the end the reader stays at the end";
    // Robot states of either format carry the TCP (format 1 has no link capsules).
    const std::string dir = p.parent_path().filename().string();
    EXPECT_EQ(r.version(), dir == "v1" ? 1U : (dir == "v2" ? 2U : rec::kVersion)) << p;
  }
}

// A log of format 1 was recorded by a core that decided differently (issue 9 changed SSM): its
// replay reads the whole format and, where a decision differs, says so (CONVENTIONS 4) instead
// of failing to read it.
TEST(RecordLogData, SR11_OlderFormatLogsReplayOrReportTheOlderCore) {
  auto logs = committed_logs("v1");
  ASSERT_GE(logs.size(), 4U);
  const auto v2 = committed_logs("v2");  // issue 15 changed decisions again (head trigger, re-planner)
  ASSERT_GE(v2.size(), 4U);
  logs.insert(logs.end(), v2.begin(), v2.end());
  for (const fs::path& p : logs) {
    const auto r = cellguard::rt::replay::replay_file(p.string());
    const std::uint32_t version = p.parent_path().filename() == "v1" ? 1U : 2U;
    EXPECT_EQ(r.version, version) << p;
    if (r.outcome == cellguard::rt::replay::Outcome::kMismatch) {
      EXPECT_NE(r.message.find("recorded by an older core, format version " + std::to_string(version)),
                std::string::npos)
          << r.message;
    } else {
      EXPECT_EQ(r.outcome, cellguard::rt::replay::Outcome::kIdentical) << p << ": " << r.message;
    }
  }
}

TEST(RecordLogData, SR11_CommittedLogsReplayBitForBit) {
  const auto logs = committed_logs();
  ASSERT_FALSE(logs.empty()) << "tests/rt/data/record_logs/*.rec (CELLGUARD_SOURCE_DIR set by CTest)";
  for (const fs::path& p : logs) {
    const auto r = cellguard::rt::replay::replay_file(p.string());
    EXPECT_EQ(r.outcome, cellguard::rt::replay::Outcome::kIdentical)
        << p << ": " << r.message
        << "\n(a change that deliberately alters core's decisions re-records these logs with "
           "tests/rt/data/record_logs/record.sh and says so)";
    EXPECT_GT(r.ticks_verified, 500U);
  }
}

TEST(RecordReader, SR11_AGapDoesNotEndReadingAndTheNextTickFollowsIt) {
  const std::string path = rttest::temp_path("reader-gap.cgrec");
  rttest::write_scenario_log(path, 3 * kSec, [](std::uint64_t t) { return t >= 300 && t < 2800; });
  rec::Reader r;
  ASSERT_EQ(r.open(path), rec::ReadStatus::kOk) << r.message();
  std::uint64_t before = 0;
  rec::ReadStatus st;
  while ((st = r.next()) == rec::ReadStatus::kTick) before = r.tick().tick.tick;
  ASSERT_EQ(st, rec::ReadStatus::kGap) << r.message();
  EXPECT_EQ(r.gap().first_tick, before + 1);
  ASSERT_EQ(r.next(), rec::ReadStatus::kTick) << r.message();
  EXPECT_EQ(r.tick().tick.tick, r.gap().first_tick + r.gap().ticks_lost);
  while ((st = r.next()) == rec::ReadStatus::kTick) {
  }
  EXPECT_EQ(st, rec::ReadStatus::kEnd) << r.message();
  std::filesystem::remove(path);
}

TEST(RecordReader, SR11_EveryFieldOfTheOutputsIsCompared) {
  cellguard::core::TickOutputs a{};
  cellguard::core::TickOutputs b{};
  EXPECT_EQ(rec::first_difference(a, b), nullptr);
  b.command.speed_scale = 0.5;
  const rec::OutputField* f = rec::first_difference(a, b);
  ASSERT_NE(f, nullptr);
  EXPECT_STREQ(f->name, "command.speed_scale");
  EXPECT_NE(rec::format_field(*f, b).find("0.5"), std::string::npos);
}

TEST(RecordReader, MissingFileIsAnIoErrorWithThePath) {
  rec::Reader r;
  EXPECT_EQ(r.open("/nonexistent/x.cgrec"), rec::ReadStatus::kIoError);
  EXPECT_NE(r.message().find("/nonexistent/x.cgrec"), std::string::npos);
  EXPECT_EQ(r.next(), rec::ReadStatus::kIoError);
}

}  // namespace
