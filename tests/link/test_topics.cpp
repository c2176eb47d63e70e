// Topic naming (SPEC §9): native and ROS 2 conventions, the guarantee that both generated type
// variants serialise identically (so one C struct serves both), and the ROS 2 .msg files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <vector>

#include <cstring>
#include <string>

#include <dds/dds.h>

#include "cellguard/link/params.hpp"
#include "cellguard/link/topics.hpp"

namespace cellguard::link {
namespace {

TEST(Topics, NamesPerConvention) {
  EXPECT_EQ(topic_name(Topic::kVelocityOverride, Naming::kCellguard), "cellguard/velocity_override");
  EXPECT_EQ(topic_name(Topic::kVelocityOverride, Naming::kRos2), "rt/cellguard/velocity_override");
  EXPECT_EQ(topic_name(Topic::kRobotState, Naming::kRos2), "rt/cellguard/robot_state");
  EXPECT_STREQ(topic_descriptor(Topic::kSafetyState, Naming::kCellguard).m_typename, "cellguard::msg::SafetyState");
  EXPECT_STREQ(topic_descriptor(Topic::kSafetyState, Naming::kRos2).m_typename,
               "cellguard_msgs::msg::dds_::SafetyState_");
  EXPECT_STREQ(topic_descriptor(Topic::kExternalSkeletons, Naming::kRos2).m_typename,
               "cellguard_msgs::msg::dds_::SkeletonFrame_");
}

TEST(Topics, BothNamingsHaveIdenticalSerialisation) {
  for (std::size_t i = 0; i < kTopicCount; ++i) {
    const auto t = static_cast<Topic>(i);
    const dds_topic_descriptor_t& a = topic_descriptor(t, Naming::kCellguard);
    const dds_topic_descriptor_t& b = topic_descriptor(t, Naming::kRos2);
    EXPECT_EQ(a.m_size, b.m_size) << topic_base_name(t);
    EXPECT_EQ(a.m_align, b.m_align);
    EXPECT_EQ(a.m_nkeys, 0U) << "topics are keyless";
    EXPECT_EQ(a.m_nops, b.m_nops);
    ASSERT_EQ(a.m_nops, b.m_nops);
    // The op programs differ only in nothing: same layout, same field order, same types.
    EXPECT_EQ(std::memcmp(a.m_ops, b.m_ops, sizeof(uint32_t) * a.m_nops), 0) << topic_base_name(t);
    EXPECT_NE((a.m_flagset & DDS_TOPIC_FIXED_SIZE), 0U) << topic_base_name(t) << " must be fixed-size";
  }
}

TEST(Topics, ParamsValidation) {
  LinkParams p;
  EXPECT_TRUE(validate(p).ok());
  p.partition = "cell*";
  EXPECT_STREQ(validate(p).field, "link.partition");
  p = LinkParams{};
  p.override_lease_ns = p.override_deadline_ns - 1;
  EXPECT_STREQ(validate(p).field, "link.override_lease_ms");
  p = LinkParams{};
  p.domain_id = 233;
  EXPECT_STREQ(validate(p).field, "link.domain_id");
  p = LinkParams{};
  p.publish_obstacles = true;
  p.subscribe_obstacles = true;
  EXPECT_STREQ(validate(p).field, "link.publish_obstacles");
  p = LinkParams{};
  p.override_deadline_ns = 0;
  EXPECT_STREQ(validate(p).field, "link.override_deadline_ms");
  // Security (SR-13): on by default; Cyclone's access control reads domain ids up to 230 only.
  p = LinkParams{};
  EXPECT_TRUE(p.security.enabled);
  p.domain_id = 231;
  EXPECT_STREQ(validate(p).field, "link.domain_id");
  p.security.enabled = false;
  EXPECT_TRUE(validate(p).ok());
  p = LinkParams{};
  p.security.permissions.clear();
  EXPECT_STREQ(validate(p).field, "link.security.permissions");
  p.security.enabled = false;
  EXPECT_TRUE(validate(p).ok());
}

}  // namespace
}  // namespace cellguard::link

// The ROS 2 .msg files (drivers/dds/ros2/cellguard_msgs/msg) must describe exactly the IDL
// types, field by field, or a ROS 2 node would deserialise garbage.

namespace cellguard::link {
namespace {

struct Field {
  std::string type;
  std::string name;
  int array{0};
  bool operator==(const Field& o) const { return type == o.type && name == o.name && array == o.array; }
};

std::string read_all(const std::string& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::map<std::string, std::vector<Field>> parse_idl(const std::string& text) {
  static const std::map<std::string, std::string> kTypes = {
      {"double", "float64"}, {"float", "float32"}, {"boolean", "bool"}, {"int64", "int64"}, {"uint64", "uint64"},
      {"int32", "int32"},   {"uint32", "uint32"}, {"uint16", "uint16"}, {"uint8", "uint8"}};
  std::map<std::string, std::vector<Field>> out;
  std::istringstream in(std::regex_replace(text, std::regex("//[^\n]*"), ""));
  std::string line;
  std::string current;
  const std::regex head(R"(@final struct (\w+)@S@ \{)");
  const std::regex field(R"(^\s*(\w+)(@S@)?\s+(\w+)(\[(\d+)\])?;)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, head)) {
      current = m[1];
      out[current];
    } else if (line.find("};") != std::string::npos) {
      current.clear();
    } else if (!current.empty() && std::regex_search(line, m, field)) {
      std::string t = m[1];
      if (m[2].matched == false) t = kTypes.count(t) ? kTypes.at(t) : "?" + t;
      out[current].push_back({t, m[3], m[5].matched ? std::stoi(m[5]) : 0});
    }
  }
  return out;
}

std::vector<Field> parse_msg(const std::string& text) {
  std::vector<Field> out;
  std::istringstream in(text);
  std::string line;
  const std::regex field(R"(^(\w+)(\[(\d+)\])?\s+(\w+)\s*$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, field)) out.push_back({m[1], m[4], m[3].matched ? std::stoi(m[3]) : 0});
  }
  return out;
}

TEST(Topics, Ros2MessageFilesMatchTheIdl) {
  const char* src = std::getenv("CELLGUARD_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  const auto idl = parse_idl(read_all(std::string(src) + "/drivers/dds/idl/cellguard_types.idl.in"));
  ASSERT_GE(idl.size(), 13U);
  for (const auto& [name, fields] : idl) {
    const std::string path = std::string(src) + "/drivers/dds/ros2/cellguard_msgs/msg/" + name + ".msg";
    const std::string text = read_all(path);
    ASSERT_FALSE(text.empty()) << "missing " << path;
    const auto msg = parse_msg(text);
    ASSERT_EQ(msg.size(), fields.size()) << name;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      EXPECT_EQ(msg[i], fields[i]) << name << " field " << i << ": msg " << msg[i].type << " " << msg[i].name << "["
                                   << msg[i].array << "] vs idl " << fields[i].type << " " << fields[i].name << "["
                                   << fields[i].array << "]";
    }
  }
}

}  // namespace
}  // namespace cellguard::link
