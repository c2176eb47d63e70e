// `cellguard convert mm-to-fakenect` and `cellguard detect --kinect-dump` as a user runs them
// (the real executable): the JSON-lines format of issue 4 exactly, one line per frame in
// order, and bad input -> message on stderr, non-zero exit, nothing on stdout that could be
// taken for detections.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cellguard/kinect/params.hpp"
#include "kinect_test_util.hpp"

#ifndef CELLGUARD_EXE
#error "CELLGUARD_EXE must name the cellguard executable"
#endif

namespace ku = cellguard::test::kinect_util;
using nlohmann::json;

namespace {

struct Result {
  int code{-1};
  std::string out;
  std::string err;
};

std::string slurp(const std::string& path) { return ku::read_bytes(path); }

// Runs the executable with a time limit (timeout(1)), capturing stdout and stderr.
Result run(const std::string& args, const std::string& scratch) {
  const std::string out = scratch + "/stdout.txt";
  const std::string err = scratch + "/stderr.txt";
  const std::string cmd = "timeout 120 '" + std::string(CELLGUARD_EXE) + "' " + args + " >'" + out + "' 2>'" + err + "'";
  const int st = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) {
    v.push_back(l);
  }
  return v;
}

// Millimetre frames holding a small object (30 x 30 px at 1.5 m: 8 cm, far below a person).
std::string mm_folder(const std::string& scratch, int frames) {
  const std::string dir = scratch + "/mm";
  EXPECT_EQ(std::system(("mkdir -p '" + dir + "'").c_str()), 0);
  for (int k = 0; k < frames; ++k) {
    std::string le(cellguard::kinect::kDepthFrameBytes, '\0');
    for (int v = 200; v < 230; ++v) {
      for (int u = 300 + k; u < 330 + k; ++u) {
        const std::size_t i = 2 * (static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u));
        const int mm = 1500 + (u % 7);
        le[i] = static_cast<char>(mm & 0xFF);
        le[i + 1] = static_cast<char>(mm >> 8);
      }
    }
    char name[32];
    std::snprintf(name, sizeof name, "/f%02d", k);
    ku::write_bytes(dir + name, le);
  }
  return dir;
}

}  // namespace

TEST(KinectCli, DetectPrintsTheIssuesFormatOnRealData) {
  const std::string data = ku::shared_data("skeltrack-depth");
  if (data.empty()) {
    FAIL() << "shared data skeltrack-depth not found (CELLGUARD_SHARED_DATA): a data test must not pass without its data";
  }
  const std::string s = ku::scratch_dir("cli_real");
  const Result c = run("convert mm-to-fakenect '" + data + "' --out '" + s + "/dump'", s);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("wrote 12 depth frame(s)"), std::string::npos) << c.out;
  const Result d = run("detect --kinect-dump '" + s + "/dump'", s);
  ASSERT_EQ(d.code, 0) << d.err;
  const auto ls = lines(d.out);
  ASSERT_EQ(ls.size(), 12U) << "one line per frame";
  const std::set<std::string> names = {"head",        "neck",       "shoulder_left", "shoulder_right", "elbow_left",
                                       "elbow_right", "hand_left",  "hand_right",    "torso"};
  std::size_t persons = 0;
  for (std::size_t k = 0; k < ls.size(); ++k) {
    const json j = json::parse(ls[k]);  // throws (fails the test) on invalid JSON
    ASSERT_TRUE(j.is_object());
    EXPECT_EQ(j.size(), 3U) << ls[k];
    EXPECT_EQ(j.at("seq").get<std::uint64_t>(), k + 1);
    EXPECT_TRUE(j.at("stamp_ns").is_number_integer());
    EXPECT_NEAR(j.at("stamp_ns").get<double>(), 1e9 + static_cast<double>(k) * 1e9 / 30.0, 1e3) << "the dump's recording time";
    for (const auto& p : j.at("persons")) {
      ++persons;
      ASSERT_EQ(p.size(), 1U);
      ASSERT_TRUE(p.at("joints").is_object());
      EXPECT_TRUE(p.at("joints").contains("head"));
      for (const auto& [name, joint] : p.at("joints").items()) {
        EXPECT_TRUE(names.count(name)) << name;
        ASSERT_EQ(joint.size(), 3U);
        ASSERT_EQ(joint.at("px").size(), 2U);
        ASSERT_EQ(joint.at("world").size(), 3U);
        const double conf = joint.at("conf").get<double>();
        EXPECT_TRUE(conf >= 0.0 && conf <= 1.0);
      }
    }
  }
  EXPECT_EQ(persons, 14U);
}

TEST(KinectCli, OneLinePerFrameAlsoWithoutPersons) {
  const std::string s = ku::scratch_dir("cli_empty");
  const std::string mm = mm_folder(s, 3);  // a small object: not a person
  ASSERT_EQ(run("convert mm-to-fakenect '" + mm + "' --out '" + s + "/dump' --fps 10 --start-time 2", s).code, 0);
  const Result d = run("detect --kinect-dump '" + s + "/dump'", s);
  ASSERT_EQ(d.code, 0) << d.err;
  const auto ls = lines(d.out);
  ASSERT_EQ(ls.size(), 3U);
  for (std::size_t k = 0; k < 3; ++k) {
    const json j = json::parse(ls[k]);
    EXPECT_EQ(j.at("seq").get<std::uint64_t>(), k + 1);
    EXPECT_TRUE(j.at("persons").empty());
    EXPECT_NEAR(j.at("stamp_ns").get<double>(), 2e9 + static_cast<double>(k) * 1e8, 1e3);
  }
}

TEST(KinectCli, BadInputIsAnErrorWithNothingOnStdout) {
  const std::string s = ku::scratch_dir("cli_bad");
  // No such dump.
  Result d = run("detect --kinect-dump '" + s + "/nothing'", s);
  EXPECT_NE(d.code, 0);
  EXPECT_TRUE(d.out.empty()) << d.out;
  EXPECT_NE(d.err.find("not a folder"), std::string::npos) << d.err;
  // An index naming a missing file.
  const std::string mm = mm_folder(s, 2);
  ASSERT_EQ(run("convert mm-to-fakenect '" + mm + "' --out '" + s + "/dump'", s).code, 0);
  const std::string second = lines(slurp(s + "/dump/INDEX.txt"))[1];
  ASSERT_EQ(std::remove((s + "/dump/" + second).c_str()), 0);
  d = run("detect --kinect-dump '" + s + "/dump'", s);
  EXPECT_EQ(d.code, 1);
  EXPECT_TRUE(d.out.empty()) << d.out;
  EXPECT_NE(d.err.find(second), std::string::npos) << d.err;
  EXPECT_NE(d.err.find("file missing"), std::string::npos) << d.err;
  // A truncated PGM.
  ASSERT_EQ(run("convert mm-to-fakenect '" + mm + "' --out '" + s + "/dump2'", s).code, 0);
  const std::string first = lines(slurp(s + "/dump2/INDEX.txt"))[0];
  const std::string bytes = slurp(s + "/dump2/" + first);
  ku::write_bytes(s + "/dump2/" + first, bytes.substr(0, bytes.size() / 2));
  d = run("detect --kinect-dump '" + s + "/dump2'", s);
  EXPECT_EQ(d.code, 1);
  EXPECT_TRUE(d.out.empty());
  EXPECT_NE(d.err.find("truncated"), std::string::npos) << d.err;
  // Converter: a mis-sized input frame, a missing --out.
  ku::write_bytes(mm + "/zz-short", "abc");
  Result c = run("convert mm-to-fakenect '" + mm + "' --out '" + s + "/dump3'", s);
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("expected 614400"), std::string::npos) << c.err;
  c = run("convert mm-to-fakenect '" + mm + "'", s);
  EXPECT_EQ(c.code, 2);
  // Both pipelines at once is a usage error.
  d = run("detect --kinect-dump '" + s + "/dump' --camera x.mp4", s);
  EXPECT_EQ(d.code, 2);
}
