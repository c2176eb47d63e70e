// Timing evidence (SR-12): the JSON document every run leaves (stages, worst cases, deadline
// misses, overruns, drops, heap operations, real-time verdict and why), its periodic atomic
// writer, and the report tool that turns it into Markdown and plots.
#include <gtest/gtest.h>

#include <cellguard/rt/evidence.hpp>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "record_helpers.hpp"

namespace {

using namespace rttest;
using nlohmann::json;

/// A 1 s simulated run with six 3.5-period ticks (ticks 150, 300, ... 900), as an evidence document.
json sim_evidence() {
  Rig rig;
  EXPECT_TRUE(rig.init().ok());
  rig.hooked.after = [&rig](rt::TickContext& ctx) {
    if (ctx.tick % 150 == 0) rig.clock.advance(3 * kMs + kMs / 2);
  };
  rig.run_for(kSec);
  rt::RealtimeReport rep;
  rep.mode = rt::RealtimeMode::kPermissive;
  rep.add("sched_fifo", false, "SCHED_FIFO priority 80 refused: Operation not permitted");
  rep.add("mlockall", true, "MCL_CURRENT | MCL_FUTURE");
  json j = rt::realtime_to_json(rep);
  j["schema"] = rt::kEvidenceSchema;
  j["final"] = true;
  j["host"] = rt::host_to_json();
  j["timing"] = rt::timing_to_json(rig.runner->evidence(), rig.lp);
  j["loop"] = rt::loop_to_json(*rig.loop);
  return j;
}

TEST(Evidence, DocumentCarriesTheAuditFigures) {
  const json j = sim_evidence();
  EXPECT_EQ(j["real_time"], false);
  ASSERT_EQ(j["real_time_reasons"].size(), 1U);
  EXPECT_NE(j["real_time_reasons"][0].get<std::string>().find("sched_fifo"), std::string::npos);
  const json& t = j["timing"];
  const std::uint64_t ticks = t["ticks"];
  EXPECT_GT(ticks, 900U);
  EXPECT_EQ(t["deadline_misses"], 6);
  EXPECT_EQ(t["missed_periods"], 18);  // 3.5 ms tick -> 3 missed releases each
  EXPECT_EQ(t["max_consecutive_misses"], 3);
  EXPECT_EQ(t["overrun_faults"], 0);
  EXPECT_EQ(t["heap"]["allocations_on_loop_thread"], 0);
  for (const char* s : {"wakeup_latency", "read_inputs", "core_step", "handoff", "tick_total"}) {
    const json& h = t["stages"][s];
    EXPECT_EQ(h["count"], ticks) << s;
    std::uint64_t sum = 0;
    for (const auto& b : h["buckets"]) {
      EXPECT_LT(b[0].get<std::int64_t>(), b[1].get<std::int64_t>());
      sum += b[2].get<std::uint64_t>();
    }
    EXPECT_EQ(sum, ticks) << s << ": buckets must add up to the count";
  }
  EXPECT_EQ(t["stages"]["tick_total"]["max_ns"], 3 * kMs + kMs / 2);
  EXPECT_EQ(t["stages"]["tick_total"]["max_at_tick"], 150);
  EXPECT_TRUE(j["loop"]["dropped"].contains("outputs"));
  EXPECT_EQ(j["loop"]["streams"]["camera"]["health"], "ok");
  EXPECT_TRUE(j["host"].contains("preempt_rt"));
}

TEST(Evidence, WriterWritesPeriodicallyAndAFinalDocumentAtomically) {
  const std::string path = temp_path("periodic.json");
  std::atomic<int> built{0};
  rt::EvidenceWriter w(path, 20 * kMs, [&built](bool final) {
    ++built;
    return json{{"n", built.load()}, {"was_final", final}};
  });
  w.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  ASSERT_TRUE(w.stop());
  EXPECT_GE(w.writes(), 3U);
  std::ifstream f(path);
  const json j = json::parse(f);
  EXPECT_EQ(j["final"], true);
  EXPECT_EQ(j["was_final"], true);
  EXPECT_EQ(j["schema"], rt::kEvidenceSchema);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp")) << "written via a temporary and renamed";
}

TEST(Evidence, WriteFailureIsReportedNotThrown) {
  rt::EvidenceWriter w("/nonexistent/dir/e.json", kSec, [](bool) { return json::object(); });
  EXPECT_FALSE(w.write_now(true));
  EXPECT_EQ(w.failures(), 1U);
  EXPECT_NE(w.last_error().find("/nonexistent/dir/e.json"), std::string::npos);
}

std::string tool() {
  // ctest sets CELLGUARD_SOURCE_DIR; run by hand, find the tree from this file's path.
  const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
  const std::filesystem::path root =
      src != nullptr ? std::filesystem::path(src) : std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
  return (root / "rt/tools/evidence_report.py").string();
}

bool have_matplotlib() { return std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0; }

TEST(EvidenceReportTool, WritesMarkdownAndPngPlots) {
  ASSERT_TRUE(have_matplotlib()) << "/usr/bin/python3 with matplotlib is not installed (toolchain/setup.sh)";
  const std::string in = temp_path("evidence.json");
  std::string err;
  ASSERT_TRUE(rt::write_json_file(in, sim_evidence(), &err)) << err;
  const std::string out = temp_path("report");
  std::filesystem::remove_all(out);
  const std::string cmd = "/usr/bin/python3 " + tool() + " " + in + " --out-dir " + out + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = read_text(out + "/evidence.md");
  EXPECT_NE(text.find("**Real-time run: NO**"), std::string::npos) << text;
  EXPECT_NE(text.find("sched_fifo: SCHED_FIFO priority 80 refused"), std::string::npos);
  EXPECT_NE(text.find("| tick_total |"), std::string::npos);
  EXPECT_NE(text.find("deadline misses: 6"), std::string::npos) << text;
  EXPECT_NE(text.find("| 3500.0 |"), std::string::npos) << "the worst tick, in µs";
  for (const char* png : {"/stages.png", "/wakeup_latency.png"}) {
    const auto b = read_bytes(out + png);
    ASSERT_GT(b.size(), 1000U) << png;
    EXPECT_EQ(b[1], 'P');
    EXPECT_EQ(b[2], 'N');
    EXPECT_EQ(b[3], 'G');
  }
}

TEST(EvidenceReportTool, RejectsAFileThatIsNotEvidence) {
  ASSERT_TRUE(have_matplotlib()) << "/usr/bin/python3 with matplotlib is not installed (toolchain/setup.sh)";
  const std::string in = temp_path("other.json");
  std::ofstream(in) << "{\"schema\": \"something-else\"}";
  const std::string cmd = "/usr/bin/python3 " + tool() + " " + in + " --out-dir " + temp_path("x") + " 2>/dev/null";
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 1);
}

TEST(EvidenceReportTool, PutsTheCoreInstructionCountFirstAndRejectsAMalformedOne) {
  ASSERT_TRUE(have_matplotlib()) << "/usr/bin/python3 with matplotlib is not installed (toolchain/setup.sh)";
  const std::string in = temp_path("evidence_cg.json");
  std::string err;
  ASSERT_TRUE(rt::write_json_file(in, sim_evidence(), &err)) << err;
  const std::string core = temp_path("core_cg.json");
  std::ofstream(core) << R"({"core_step_instructions": 50242, "steps": 2000, "scene": "test scene"})";
  const std::string out = temp_path("report_cg");
  std::filesystem::remove_all(out);
  const std::string cmd =
      "/usr/bin/python3 " + tool() + " " + in + " --out-dir " + out + " --no-plots --core-instructions " + core + " >/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = read_text(out + "/evidence.md");
  const auto cg = text.find("**50,242 instructions**");
  ASSERT_NE(cg, std::string::npos) << text;
  EXPECT_LT(cg, text.find("**Real-time run:")) << "the instruction count is the first entry";
  for (const char* bad : {R"({"steps": 2000})", R"({"core_step_instructions": 0})", R"({"core_step_instructions": "many"})",
                          "not json"}) {
    std::ofstream(core) << bad;
    const std::string c2 = "/usr/bin/python3 " + tool() + " " + in + " --out-dir " + out +
                           " --no-plots --core-instructions " + core + " 2>/dev/null";
    const int rc = std::system(c2.c_str());
    EXPECT_TRUE(WIFEXITED(rc));
    EXPECT_EQ(WEXITSTATUS(rc), 1) << bad;
  }
}

}  // namespace
