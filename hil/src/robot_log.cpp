#include "cellguard/hil/robot_log.hpp"

#include <array>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace cellguard::hil {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  std::istringstream in(line);
  while (std::getline(in, cur, ',')) f.push_back(cur);
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

bool to_double(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0';
}

bool to_i64(const std::string& s, std::int64_t& v) {
  char* end = nullptr;
  v = std::strtoll(s.c_str(), &end, 10);
  return end != s.c_str() && *end == '\0';
}

bool to_u64(const std::string& s, std::uint64_t& v) {
  char* end = nullptr;
  v = std::strtoull(s.c_str(), &end, 10);
  return end != s.c_str() && *end == '\0';
}

}  // namespace

bool read_robot_trajectory(const std::string& path, std::vector<RobotSample>& out, std::string& error,
                           std::size_t* skipped) {
  std::ifstream in(path);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::string line;
  if (!std::getline(in, line)) {
    error = path + ": empty (no header)";
    return false;
  }
  const std::vector<std::string> head = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
  static const std::array<const char*, 16> kNeeded{
      "t_ns",           "x_m",          "y_m",           "z_m",        "vx_mps",        "vy_mps",
      "vz_mps",         "planned_vx_mps", "planned_vy_mps", "planned_vz_mps", "command", "protective_stop",
      "speed_scale",    "override_seq", "source_stamp_ns", "rx_ns"};
  for (const char* n : kNeeded) {
    if (col.count(n) == 0) {
      error = path + ": header lacks column " + n;
      return false;
    }
  }
  std::size_t bad = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split(line);
    if (f.size() < head.size()) {
      ++bad;
      continue;
    }
    RobotSample s;
    double v[9];
    const char* vec_cols[9] = {"x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "planned_vx_mps", "planned_vy_mps",
                               "planned_vz_mps"};
    bool ok = to_i64(f[col["t_ns"]], s.t_ns);
    for (int i = 0; i < 9 && ok; ++i) ok = to_double(f[col[vec_cols[i]]], v[i]);
    std::int64_t stop = 0;
    ok = ok && to_i64(f[col["protective_stop"]], stop) && to_double(f[col["speed_scale"]], s.speed_scale) &&
         to_u64(f[col["override_seq"]], s.override_seq) && to_i64(f[col["source_stamp_ns"]], s.source_stamp_ns) &&
         to_i64(f[col["rx_ns"]], s.rx_ns);
    const std::string& cmd = f[col["command"]];
    if (cmd == "stop") {
      s.command = core::OverrideCommand::kStop;
    } else if (cmd == "follow_path") {
      s.command = core::OverrideCommand::kFollowPath;
    } else if (cmd == "velocity") {
      s.command = core::OverrideCommand::kVelocity;
    } else {
      ok = false;
    }
    if (!ok) {
      ++bad;
      continue;
    }
    s.pos_m = {v[0], v[1], v[2]};
    s.vel_mps = {v[3], v[4], v[5]};
    s.planned_mps = {v[6], v[7], v[8]};
    s.protective_stop = stop != 0;
    out.push_back(s);
  }
  if (skipped != nullptr) *skipped = bad;
  return true;
}

}  // namespace cellguard::hil
