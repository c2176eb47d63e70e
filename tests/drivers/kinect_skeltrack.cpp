// Quality on real data (issue 4): the 12 Kinect v1 frames of ../shared/data/skeltrack-depth
// (Skeltrack's test resources; two of them hold two people) go through the real libfreenect
// API path -- `convert mm-to-fakenect` -> fakenect dump -> FreenectSource (helper process with
// fakenect's libfreenect) -> KinectDriver -- and every frame is checked against hand-made
// annotations (tests/drivers/data/kinect/, README there): the right number of persons, the
// head on the head, each visible hand on that hand with the right side (the person's own
// left/right, facing the Kinect). Needs the shared data; skips with a message without it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cellguard/kinect/fakenect_dump.hpp"
#include "cellguard/kinect/freenect_source.hpp"
#include "cellguard/kinect/kinect_driver.hpp"
#include "kinect_test_util.hpp"

namespace ck = cellguard::kinect;
namespace core = cellguard::core;
namespace ku = cellguard::test::kinect_util;
using nlohmann::json;

namespace {

constexpr int kMarginPx = 6;  // annotation boxes are drawn tight around the visible part

struct Sink final : cellguard::driver_common::RecordSink<core::SkeletonFrame> {
  std::vector<core::SkeletonFrame> records;
  bool try_push(const core::SkeletonFrame& r) noexcept override {
    records.push_back(r);
    return true;
  }
};

bool in_box(const core::Joint& j, const json& box) {
  if (!j.valid || box.is_null()) {
    return false;
  }
  const auto u = static_cast<double>(j.u_px);
  const auto v = static_cast<double>(j.v_px);
  return u >= box[0].get<double>() - kMarginPx && u <= box[2].get<double>() + kMarginPx &&
         v >= box[1].get<double>() - kMarginPx && v <= box[3].get<double>() + kMarginPx;
}

// Median millimetre depth under a person's valid joints, to pair it with an annotation.
double person_depth_mm(const core::Person& p, const std::vector<std::uint16_t>& mm) {
  std::vector<double> d;
  for (const auto& j : p.joints) {
    if (!j.valid) {
      continue;
    }
    const int u = std::clamp(static_cast<int>(j.u_px + 0.5F), 0, 639);
    const int v = std::clamp(static_cast<int>(j.v_px + 0.5F), 0, 479);
    const std::uint16_t z = mm[static_cast<std::size_t>(v) * 640 + static_cast<std::size_t>(u)];
    if (z != 0) {
      d.push_back(z);
    }
  }
  if (d.empty()) {
    return 0.0;
  }
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

}  // namespace

TEST(KinectSkeltrack, HeadsAndHandsOnEveryRealFrameViaFakenect) {
  const std::string data = ku::shared_data("skeltrack-depth");
  if (data.empty()) {
    FAIL() << "shared data skeltrack-depth not found (CELLGUARD_SHARED_DATA): a data test must not pass without its data";
  }
  std::ifstream af(ku::source_dir() + "/tests/drivers/data/kinect/skeltrack_annotations.json");
  ASSERT_TRUE(af.good()) << "annotations missing";
  const json ann = json::parse(af);
  std::map<std::string, json> by_file;
  for (const auto& f : ann["frames"]) {
    by_file[f["file"].get<std::string>()] = f["persons"];
  }

  // 1. convert: the same code `cellguard convert mm-to-fakenect` runs.
  const std::string dump = ku::scratch_dir("skeltrack") + "/dump";
  ck::MmToFakenectReport rep;
  std::string err;
  ASSERT_TRUE(ck::convert_mm_to_fakenect(data, dump, {}, rep, err)) << err;
  ASSERT_EQ(rep.frames, 12U);
  ASSERT_EQ(rep.unrepresentable, 0U);

  // 2. play it through libfreenect's API (fakenect) in the driver.
  ck::KinectParams p;  // defaults: background mode none, as the data had it removed
  p.source.kind = ck::SourceKind::kFakenect;
  p.source.fakenect_dump = dump;
  Sink sink;
  ck::KinectDriver driver;
  ASSERT_TRUE(driver.init(p, std::make_unique<ck::FreenectSource>(p.source), sink).ok());
  for (int guard = 0; guard < 200; ++guard) {
    const ck::StepResult r = driver.step(2'000'000'000);
    ASSERT_NE(r, ck::StepResult::kFailed) << driver.last_error();
    if (r == ck::StepResult::kEnd) {
      break;
    }
  }
  ASSERT_EQ(sink.records.size(), 12U) << "one record per frame of the dump";

  // 3. score against the annotations.
  int heads = 0;
  int heads_expected = 0;
  int hands = 0;
  int hands_expected = 0;
  int persons_right = 0;
  std::printf("\n%-22s %8s %6s %10s %11s\n", "frame", "persons", "head", "hand_left", "hand_right");
  for (std::size_t k = 0; k < sink.records.size(); ++k) {
    const std::string file = rep.sources[k].substr(rep.sources[k].rfind('/') + 1);
    SCOPED_TRACE(file);
    ASSERT_TRUE(by_file.count(file)) << "no annotation for " << file;
    const json& want = by_file[file];
    const core::SkeletonFrame& rec = sink.records[k];
    EXPECT_EQ(rec.flags, 0U);
    EXPECT_EQ(rec.count, want.size()) << "number of persons";
    persons_right += rec.count == want.size() ? 1 : 0;
    std::vector<std::uint16_t> mm(ck::kDepthPixels);
    ASSERT_TRUE(ck::read_mm_frame(rep.sources[k], mm.data(), err)) << err;
    std::string cells[3];
    for (std::uint32_t i = 0; i < rec.count && i < core::kMaxPersons; ++i) {
      const core::Person& person = rec.persons[i];
      const double depth = person_depth_mm(person, mm);
      const json* a = nullptr;
      for (const auto& cand : want) {
        if (depth >= cand["depth_mm"][0].get<double>() && depth <= cand["depth_mm"][1].get<double>()) {
          a = &cand;
        }
      }
      ASSERT_NE(a, nullptr) << "person " << i << " at " << depth << " mm matches no annotated person";
      const auto& head = person.joints[static_cast<std::size_t>(core::JointId::kHead)];
      if (!(*a)["head"].is_null()) {
        ++heads_expected;
        const bool ok = in_box(head, (*a)["head"]);
        heads += ok ? 1 : 0;
        EXPECT_TRUE(ok) << "person " << i << " head at (" << head.u_px << ", " << head.v_px << ") valid "
                        << int(head.valid);
        cells[0] += ok ? "ok " : "MISS ";
      }
      const std::pair<const char*, core::JointId> sides[2] = {{"hand_left", core::JointId::kHandLeft},
                                                              {"hand_right", core::JointId::kHandRight}};
      for (int s = 0; s < 2; ++s) {
        const auto& hand = person.joints[static_cast<std::size_t>(sides[s].second)];
        const json& box = (*a)[sides[s].first];
        if (box.is_null()) {
          // Not visible: whatever is reported there must at least not be the head.
          EXPECT_FALSE(in_box(hand, (*a)["head"])) << sides[s].first << " reported on the head";
          cells[1 + s] += "n/a ";
          continue;
        }
        ++hands_expected;
        const bool ok = in_box(hand, box);
        hands += ok ? 1 : 0;
        EXPECT_TRUE(ok) << "person " << i << " " << sides[s].first << " at (" << hand.u_px << ", " << hand.v_px
                        << ") valid " << int(hand.valid);
        cells[1 + s] += ok ? "ok " : "MISS ";
      }
    }
    std::printf("%-22s %4u/%-3zu %6s %10s %11s\n", file.c_str(), rec.count, want.size(), cells[0].c_str(),
                cells[1].c_str(), cells[2].c_str());
  }
  std::printf("persons right %d/12, heads %d/%d, hands %d/%d\n", persons_right, heads, heads_expected, hands,
              hands_expected);
  RecordProperty("persons_right", persons_right);
  RecordProperty("heads", heads);
  RecordProperty("hands", hands);
  EXPECT_EQ(heads_expected, 14);
  EXPECT_EQ(hands_expected, 26);
}
