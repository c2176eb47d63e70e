// fakenect dumps and the libfreenect API path (FreenectSource -> cellguard-kinect-host ->
// fakenect's libfreenect): writing, checking, converting, playing, and every bad dump the
// issue names (truncated or mis-sized PGM, an index naming missing files) plus helper
// failures -> a clear error, never a crash or a hang (SR-01: the driver sees the failure).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>

#include <chrono>
#include <cstring>
#include <string>
#include <vector>

#include "cellguard/kinect/depth_model.hpp"
#include "cellguard/kinect/fakenect_dump.hpp"
#include "cellguard/kinect/freenect_source.hpp"
#include "kinect_test_util.hpp"

namespace ck = cellguard::kinect;
namespace ku = cellguard::test::kinect_util;

namespace {

std::vector<std::uint16_t> ramp_frame(std::uint16_t base) {
  std::vector<std::uint16_t> raw(ck::kDepthPixels);
  for (std::size_t i = 0; i < raw.size(); ++i) {
    raw[i] = static_cast<std::uint16_t>((base + i) % 2048);
  }
  return raw;
}

// A valid dump of n ramp frames written by FakenectWriter.
std::string make_dump(const std::string& stem, int n, double gap_s = 1.0 / 30.0) {
  const std::string dir = ku::scratch_dir(stem);
  ck::FakenectWriter w;
  std::string err;
  EXPECT_TRUE(w.open(dir, false, err)) << err;
  for (int k = 0; k < n; ++k) {
    const auto raw = ramp_frame(static_cast<std::uint16_t>(100 * k));
    EXPECT_TRUE(w.add_depth(5.0 + k * gap_s, static_cast<std::uint32_t>(k + 1), raw.data(), err)) << err;
  }
  EXPECT_TRUE(w.finish(err)) << err;
  return dir;
}

ck::SourceParams fakenect_params(const std::string& dump) {
  ck::SourceParams p;
  p.kind = ck::SourceKind::kFakenect;
  p.fakenect_dump = dump;
  p.start_timeout_ns = 10'000'000'000;
  return p;
}

bool dump_ok(const std::string& dir, std::string& err) {
  ck::FakenectIndex idx;
  return ck::validate_dump(dir, ck::DumpCheckOptions{}, idx, err);
}

std::int64_t ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(FakenectDump, WriterFollowsTheRecorderFormat) {
  const std::string dir = make_dump("writer", 2);
  const std::string index = ku::read_bytes(dir + "/INDEX.txt");
  EXPECT_EQ(index, "d-5.000000-1.pgm\nd-5.033333-2.pgm\n");
  const std::string bytes = ku::read_bytes(dir + "/d-5.000000-1.pgm");
  ASSERT_EQ(bytes.size(), 17 + ck::kDepthFrameBytes);
  EXPECT_EQ(bytes.substr(0, 17), "P5 640 480 65535\n");
  std::uint16_t px1 = 0;
  std::memcpy(&px1, bytes.data() + 17 + 2, 2);  // host order, as fakenect memcpy()s it
  EXPECT_EQ(px1, 1);
  ck::FakenectIndex idx;
  std::string err;
  ASSERT_TRUE(ck::validate_dump(dir, {}, idx, err)) << err;
  ASSERT_EQ(idx.depth.size(), 2U);
  EXPECT_DOUBLE_EQ(idx.entries[1].time_s, 5.033333);
  EXPECT_EQ(idx.entries[1].timestamp, 2U);
  // The recorder refuses to overwrite an existing dump; so does the writer.
  ck::FakenectWriter again;
  EXPECT_FALSE(again.open(dir, false, err));
  EXPECT_NE(err.find("already exists"), std::string::npos);
}

TEST(FakenectDump, RejectsEveryBadDump) {
  const auto good = ramp_frame(7);
  struct Case {
    const char* name;
    std::string index;
    std::vector<std::pair<std::string, std::string>> files;
    const char* expect;  // substring of the error
  };
  const std::string ok_pgm = ku::pgm_bytes(good);
  std::string truncated = ok_pgm;
  truncated.resize(truncated.size() - 1000);
  std::vector<std::uint16_t> small(320 * 240, 500);
  const std::vector<Case> cases = {
      {"missing_file", "d-1.000000-1.pgm\nd-1.033333-2.pgm\n", {{"d-1.000000-1.pgm", ok_pgm}}, "file missing"},
      {"truncated", "d-1.000000-1.pgm\n", {{"d-1.000000-1.pgm", truncated}}, "truncated"},
      {"mis_sized", "d-1.000000-1.pgm\n", {{"d-1.000000-1.pgm", ku::pgm_bytes(small, "P5 320 240 65535\n")}},
       "320x240"},
      {"extra_bytes", "d-1.000000-1.pgm\n", {{"d-1.000000-1.pgm", ok_pgm + "xx"}}, "expected 614400"},
      {"two_line_header", "d-1.000000-1.pgm\n", {{"d-1.000000-1.pgm", ku::pgm_bytes(good, "P5\n640 480\n65535\n")}},
       "one line"},
      {"eight_bit", "d-1.000000-1.pgm\n", {{"d-1.000000-1.pgm", ku::pgm_bytes(good, "P5 640 480 255\n")}},
       "maxval 255"},
      {"not_pgm", "d-1.000000-1.pgm\n", {{"d-1.000000-1.pgm", "hello"}}, "PGM header"},
      {"backwards", "d-2.000000-1.pgm\nd-1.000000-2.pgm\n",
       {{"d-2.000000-1.pgm", ok_pgm}, {"d-1.000000-2.pgm", ok_pgm}}, "backwards"},
      {"long_gap", "d-1.000000-1.pgm\nd-100.000000-2.pgm\n",
       {{"d-1.000000-1.pgm", ok_pgm}, {"d-100.000000-2.pgm", ok_pgm}}, "would sleep"},
      {"after_empty_line", "d-1.000000-1.pgm\n\nd-1.033333-2.pgm\n",
       {{"d-1.000000-1.pgm", ok_pgm}, {"d-1.033333-2.pgm", ok_pgm}}, "empty line"},
      {"traversal", "../d-1.000000-1.pgm\n", {}, "plain file name"},
      {"crlf", "d-1.000000-1.pgm\r\n", {{"d-1.000000-1.pgm", ok_pgm}}, "plain file name"},
      {"bad_name", "depth-1.pgm\n", {{"depth-1.pgm", ok_pgm}}, "not a fakenect name"},
      {"no_depth", "a-1.000000-1.dump\n", {{"a-1.000000-1.dump", "acc"}}, "no depth frame"},
      {"no_index", "", {}, "INDEX.txt"},
  };
  for (const auto& c : cases) {
    const std::string dir = ku::scratch_dir(std::string("bad_") + c.name);
    if (std::string(c.name) != "no_index") {
      ku::write_bytes(dir + "/INDEX.txt", c.index);
    }
    for (const auto& f : c.files) {
      ku::write_bytes(dir + "/" + f.first, f.second);
    }
    std::string err;
    EXPECT_FALSE(dump_ok(dir, err)) << c.name;
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.name << ": " << err;
  }
}

TEST(FakenectConvert, MillimetresBecomeTheModelsRawCodes) {
  const std::string src = ku::scratch_dir("conv_src");
  std::vector<std::uint16_t> mm(ck::kDepthPixels, 0);
  for (std::size_t i = 0; i < mm.size(); i += 3) {
    mm[i] = static_cast<std::uint16_t>(600 + (i % 3400));
  }
  mm[1] = 100;  // nearer than the 11-bit code can express
  std::string le;
  for (const std::uint16_t v : mm) {
    le.push_back(static_cast<char>(v & 0xFF));
    le.push_back(static_cast<char>(v >> 8));
  }
  ku::write_bytes(src + "/frame-b", le);
  ku::write_bytes(src + "/frame-a", le);
  const std::string out = ku::scratch_dir("conv_out") + "/dump";
  ck::MmToFakenectReport rep;
  std::string err;
  ASSERT_TRUE(ck::convert_mm_to_fakenect(src, out, {}, rep, err)) << err;
  ASSERT_EQ(rep.frames, 2U);
  EXPECT_EQ(rep.sources[0], src + "/frame-a");  // file-name order
  EXPECT_EQ(rep.unrepresentable, 2U);
  ck::FakenectIndex idx;
  ASSERT_TRUE(ck::validate_dump(out, {}, idx, err)) << err;
  const std::string bytes = ku::read_bytes(out + "/" + idx.entries[0].file);
  ck::DepthModel model;
  ASSERT_TRUE(model.init({}).ok());
  for (std::size_t i : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{3000}, std::size_t{307197}}) {
    std::uint16_t raw = 0;
    std::memcpy(&raw, bytes.data() + 17 + 2 * i, 2);
    EXPECT_EQ(raw, model.mm_to_raw(mm[i])) << i;
  }
  // Errors: wrong-size input, missing source, existing dump.
  ku::write_bytes(src + "/frame-c", le.substr(0, 1000));
  EXPECT_FALSE(ck::convert_mm_to_fakenect(src, out + "2", {}, rep, err));
  EXPECT_NE(err.find("expected 614400"), std::string::npos) << err;
  struct stat st {};
  EXPECT_NE(::stat((out + "2/INDEX.txt").c_str(), &st), 0) << "no half-written dump";
  EXPECT_FALSE(ck::convert_mm_to_fakenect(src + "/nothing", out + "3", {}, rep, err));
  EXPECT_FALSE(ck::convert_mm_to_fakenect(src + "/frame-a", out, {}, rep, err));
  EXPECT_NE(err.find("already exists"), std::string::npos) << err;
}

// The real libfreenect API through fakenect: every frame arrives bit for bit, in order, with
// the recording's time, then the end of playback.
TEST(FreenectSource, PlaysADumpThroughFakenect) {
  const std::string dir = make_dump("play", 4);
  ck::FreenectSource src(fakenect_params(dir));
  const bool st = src.open();
  ASSERT_TRUE(st) << src.error();
  EXPECT_NE(src.loaded_library().find("fakenect"), std::string::npos) << src.loaded_library();
  EXPECT_GT(src.helper_pid(), 0);
  EXPECT_EQ(src.dump_frames(), 4U);
  ck::DepthFrame f;
  for (int k = 0; k < 4; ++k) {
    ASSERT_EQ(src.read(f, 5'000'000'000), ck::ReadStatus::kFrame) << k << ": " << src.error();
    EXPECT_EQ(f.width, 640U);
    EXPECT_EQ(f.height, 480U);
    EXPECT_EQ(f.seq, static_cast<std::uint64_t>(k + 1));
    EXPECT_EQ(f.device_timestamp, static_cast<std::uint32_t>(k + 1));
    EXPECT_NEAR(static_cast<double>(f.source_time_ns) * 1e-9, 5.0 + k / 30.0, 1e-5);
    const auto want = ramp_frame(static_cast<std::uint16_t>(100 * k));
    EXPECT_EQ(std::memcmp(f.data(), want.data(), ck::kDepthFrameBytes), 0) << "frame " << k;
  }
  EXPECT_EQ(src.read(f, 5'000'000'000), ck::ReadStatus::kEnd);
  src.close();
  EXPECT_EQ(src.helper_pid(), 0);
}

TEST(FreenectSource, BadDumpsAreClearErrorsBeforeAnythingRuns) {
  const std::string dir = make_dump("bad_play", 2);
  ASSERT_EQ(::unlink((dir + "/d-5.033333-2.pgm").c_str()), 0);
  ck::FreenectSource src(fakenect_params(dir));
  const bool st = src.open();
  EXPECT_FALSE(st);
  EXPECT_EQ(std::string(src.error()).rfind("kinect.source.fakenect_dump: ", 0), 0U) << src.error();
  EXPECT_NE(std::string(src.error()).find("d-5.033333-2.pgm"), std::string::npos) << src.error();
  EXPECT_EQ(src.helper_pid(), 0);
  ck::DepthFrame f;
  EXPECT_EQ(src.read(f, 1'000'000), ck::ReadStatus::kError);
}

TEST(FreenectSource, LibraryProblemsAreClearErrors) {
  const std::string dir = make_dump("lib", 1);
  auto p = fakenect_params(dir);
  p.fakenect_library = "/nonexistent/libfreenect.so";
  ck::FreenectSource missing(p);
  bool st = missing.open();
  EXPECT_FALSE(st);
  EXPECT_EQ(std::string(missing.error()).rfind("kinect.source.fakenect_library: ", 0), 0U) << missing.error();
  EXPECT_NE(std::string(missing.error()).find("not found"), std::string::npos);
  // A shared object that is not libfreenect: the helper says so and exits.
  p.fakenect_library = "/lib/x86_64-linux-gnu/libz.so.1";
  ck::FreenectSource wrong(p);
  st = wrong.open();
  EXPECT_FALSE(st);
  EXPECT_NE(std::string(wrong.error()).find("not a libfreenect"), std::string::npos) << wrong.error();
  EXPECT_EQ(wrong.helper_pid(), 0);
  // No helper executable.
  p = fakenect_params(dir);
  p.host_executable = "/nonexistent/cellguard-kinect-host";
  ck::FreenectSource nohost(p);
  st = nohost.open();
  EXPECT_FALSE(st);
  EXPECT_EQ(std::string(nohost.error()).rfind("kinect.source.host_executable: ", 0), 0U) << nohost.error();
}

// A helper that dies mid-stream (crash, kill, fakenect's exit(1)) is an error at the next
// read, at once: no hang, no zombie.
TEST(FreenectSource, HelperDeathIsAnErrorNotAHang) {
  const std::string dir = make_dump("death", 30, 0.2);
  ck::FreenectSource src(fakenect_params(dir));
  ASSERT_TRUE(src.open()) << src.error();
  ck::DepthFrame f;
  ASSERT_EQ(src.read(f, 5'000'000'000), ck::ReadStatus::kFrame);
  ASSERT_EQ(::kill(src.helper_pid(), SIGKILL), 0);
  const auto t0 = std::chrono::steady_clock::now();
  ck::ReadStatus r = ck::ReadStatus::kFrame;
  while (r == ck::ReadStatus::kFrame) {  // frames already in the pipe may still come out
    r = src.read(f, 5'000'000'000);
  }
  EXPECT_EQ(r, ck::ReadStatus::kError);
  EXPECT_LT(ms_since(t0), 2000);
  EXPECT_NE(std::string(src.error()).find("signal 9"), std::string::npos) << src.error();
  EXPECT_EQ(src.helper_pid(), 0) << "reaped";
}

// fakenect sleeps for the recording's time steps; a read returns at its timeout regardless.
TEST(FreenectSource, ReadsAreBoundedByTheirTimeout) {
  const std::string dir = make_dump("slow", 2, 3.0);  // 3 s between the two frames
  ck::FreenectSource src(fakenect_params(dir));
  ASSERT_TRUE(src.open()) << src.error();
  ck::DepthFrame f;
  ASSERT_EQ(src.read(f, 5'000'000'000), ck::ReadStatus::kFrame);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(src.read(f, 100'000'000), ck::ReadStatus::kNoFrame);
  EXPECT_LT(ms_since(t0), 1000);
  const auto t1 = std::chrono::steady_clock::now();
  src.close();  // kills the sleeping helper
  EXPECT_LT(ms_since(t1), 1000);
  EXPECT_EQ(src.helper_pid(), 0);
}

// A real device: this machine has none, so libfreenect itself must report that cleanly.
TEST(FreenectSource, NoKinectAttachedIsAClearError) {
  ck::SourceParams p;
  p.kind = ck::SourceKind::kFreenect;
  p.start_timeout_ns = 10'000'000'000;
  ck::FreenectSource src(p);
  const bool st = src.open();
  if (st) {
    GTEST_SKIP() << "a Kinect is attached to this machine (" << src.loaded_library() << ")";
  }
  EXPECT_EQ(std::string(src.error()).rfind("kinect.source.start_timeout_ms: ", 0), 0U) << src.error();
  const std::string why = src.error();
  EXPECT_TRUE(why.find("no Kinect") != std::string::npos || why.find("freenect_init failed") != std::string::npos)
      << why;
  EXPECT_EQ(src.helper_pid(), 0);
}
