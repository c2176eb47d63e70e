#pragma once
// The known override pattern of the link tests: every field a function of the sequence number,
// so a receiver can check each sample intact.
#include <cmath>
#include <cstdint>
#include <ctime>

#include "cellguard/core/supervisor.hpp"
#include "cellguard/rt/clock.hpp"

namespace cellguard::test {

using rt::sleep_until_ns;

/// Velocity of override seq: a slow rotation in x-y, 0.2 m/s, within every limit used.
inline core::Vec3 pattern_velocity(std::uint64_t seq) {
  const double a = static_cast<double>(seq % 1000) * 2.0 * M_PI / 1000.0;
  return {0.2 * std::cos(a), 0.2 * std::sin(a), 0.0};
}
inline double pattern_scale(std::uint64_t seq) { return static_cast<double>(seq % 101) / 100.0; }
inline std::int64_t pattern_source_stamp(std::uint64_t seq) { return static_cast<std::int64_t>(seq) * 1000 + 7; }

inline core::TickOutputs pattern_outputs(std::uint64_t seq, core::OverrideCommand cmd, std::int64_t now_ns) {
  core::TickOutputs out;
  out.state.stamp_ns = now_ns;
  out.state.seq = seq;
  out.state.mode = cmd == core::OverrideCommand::kStop ? core::SafetyMode::kHold : core::SafetyMode::kNormal;
  out.command.stamp_ns = now_ns;
  out.command.seq = seq;
  out.command.command = cmd;
  out.command.mode = out.state.mode;
  out.command.tcp_vel_mps = pattern_velocity(seq);
  out.command.speed_scale = pattern_scale(seq);
  out.command.source_stamp_ns = pattern_source_stamp(seq);
  return out;
}

}  // namespace cellguard::test
