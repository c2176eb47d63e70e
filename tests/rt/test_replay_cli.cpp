// `cellguard replay LOG` end to end (SR-11): exit 0 on an identical replay, 1 with the first
// mismatching tick, 3 for a gap, 4 truncated, 5 corrupt/unreadable, 2 for bad arguments.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "record_helpers.hpp"

namespace {

using namespace rttest;

struct CliResult {
  int code{-1};
  std::string out;
};

CliResult run_cli(const std::string& args) {
  const std::string cmd = std::string(CELLGUARD_EXE) + " " + args + " 2>&1";
  CliResult r;
  std::FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.out += buf;
  const int st = pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

class ReplayCli : public ::testing::Test {
 protected:
  void SetUp() override {
    log_ = temp_path("run.cgrec");
    write_scenario_log(log_, 400 * kMs);
  }
  void TearDown() override { std::filesystem::remove(log_); }
  std::string log_;
};

TEST_F(ReplayCli, IdenticalReplayExitsZero) {
  const CliResult r = run_cli("replay " + log_);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("identical"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("400 ticks"), std::string::npos) << r.out;
}

TEST_F(ReplayCli, MismatchExitsOneAndNamesTheTick) {
  auto b = read_bytes(log_);
  std::size_t n = 0;
  for (const EntryPos& e : list_entries(b)) {
    if (e.kind != rt::record::EntryKind::kTick || ++n != 250) continue;
    rt::record::TickEntry t;
    std::memcpy(&t, &b[e.offset + 8], sizeof t);
    t.outputs.state.reasons ^= 1ULL << 40;
    std::memcpy(&b[e.offset + 8], &t, sizeof t);
    fix_crc(b, e);
  }
  write_bytes(log_, b);
  const CliResult r = run_cli("replay " + log_);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("MISMATCH at tick 250"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("state.reasons"), std::string::npos) << r.out;
}

TEST_F(ReplayCli, TruncatedCorruptAndMissingLogs) {
  auto b = read_bytes(log_);
  const std::string cut = log_ + ".cut";
  write_bytes(cut, std::vector<std::uint8_t>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(b.size() / 2)));
  CliResult r = run_cli("replay " + cut);
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_NE(r.out.find("byte"), std::string::npos) << r.out;
  r = run_cli("replay --allow-truncated " + cut);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warning"), std::string::npos) << r.out;

  b[b.size() / 3] ^= 0x40;
  const std::string bad = log_ + ".bad";
  write_bytes(bad, b);
  r = run_cli("replay " + bad);
  EXPECT_TRUE(r.code == 5 || r.code == 4) << r.out;
  EXPECT_NE(r.out.find("at byte"), std::string::npos) << r.out;

  r = run_cli("replay /nonexistent/file.cgrec");
  EXPECT_EQ(r.code, 5) << r.out;
  r = run_cli("replay");
  EXPECT_EQ(r.code, 2) << r.out;
  std::filesystem::remove(cut);
  std::filesystem::remove(bad);
}

TEST_F(ReplayCli, GapExitsThree) {
  const std::string gap = log_ + ".gap";
  write_scenario_log(gap, 2500 * kMs, [](std::uint64_t t) { return t >= 100; });
  const CliResult r = run_cli("replay " + gap);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("not recorded"), std::string::npos) << r.out;
  std::filesystem::remove(gap);
}

}  // namespace
