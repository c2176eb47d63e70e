#include "cellguard/hil/robot_log.hpp"

#include <cmath>

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "cellguard/core/names.hpp"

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
  // "nan"/"inf" parse, but the robot never writes them: such a row is malformed (fuzzing, SR-14).
  return end != s.c_str() && *end == '\0' && std::isfinite(v);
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
  // Link columns (convention 3): cap<k>_ax ... cap<k>_r for k = 0, 1, ... while present.
  std::vector<std::array<std::size_t, 7>> links;
  for (std::size_t k = 0; k < core::kMaxCapsules; ++k) {
    static const char* const kSuffix[7] = {"ax", "ay", "az", "bx", "by", "bz", "r"};
    std::array<std::size_t, 7> idx{};
    bool all = true;
    for (std::size_t e = 0; e < 7 && all; ++e) {
      const auto it = col.find("cap" + std::to_string(k) + "_" + kSuffix[e]);
      all = it != col.end();
      if (all) idx[e] = it->second;
    }
    if (!all) break;
    links.push_back(idx);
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
    ok = ok && core::parse_enum(core::kOverrideCommandNames, f[col["command"]].c_str(), s.command);
    if (!ok) {
      ++bad;
      continue;
    }
    s.pos_m = {v[0], v[1], v[2]};
    s.vel_mps = {v[3], v[4], v[5]};
    s.planned_mps = {v[6], v[7], v[8]};
    s.protective_stop = stop != 0;
    // Optional columns (robot interfaces since issue 13): the override's own stamp and the
    // earliest local time it can have been made.
    if (col.count("override_stamp_ns") != 0) (void)to_i64(f[col["override_stamp_ns"]], s.override_stamp_ns);
    if (col.count("override_made_ns") != 0) (void)to_i64(f[col["override_made_ns"]], s.made_ns);
    for (const auto& idx : links) {
      double c[7];
      bool lok = true;
      for (std::size_t e = 0; e < 7 && lok; ++e) lok = to_double(f[idx[e]], c[e]);
      if (!lok || !std::isfinite(c[0]) || !std::isfinite(c[6])) break;  // "nan": the robot reported fewer links
      s.links[s.link_count++] = {{c[0], c[1], c[2]}, {c[3], c[4], c[5]}, c[6]};
    }
    out.push_back(s);
  }
  if (skipped != nullptr) *skipped = bad;
  return true;
}

}  // namespace cellguard::hil
