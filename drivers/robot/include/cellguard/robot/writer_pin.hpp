#pragma once
// One pinned override writer (SR-13): the robot interface follows exactly one writer of
// cellguard/velocity_override, never two interleaved. Pure logic over opaque writer handles (the
// DDS publication handles of the matched writers), so every rule is unit-tested:
//   - no writer pinned and exactly one matched: that one is pinned (the first permitted writer;
//     under DDS Security only permitted writers ever match);
//   - more than one matched: a conflict (a second writer appeared, or two appeared at once and
//     neither is pinned) — the robot interface holds a protective stop ("second_writer") while it
//     lasts;
//   - the pinned writer no longer matched (deleted, or its participant's lease expired): the pin
//     is released; the next single writer is pinned.
// Samples are admitted from the pinned writer only. Real-time safe (no allocation, no locks; the
// receiver thread owns it).
#include <cstddef>
#include <cstdint>

namespace cellguard::robot {

/// Most matched override writers tracked; more counts as a conflict all the same.
inline constexpr std::size_t kMaxTrackedWriters = 8;

class WriterPin {
 public:
  /// What an update changed.
  struct Change {
    bool pinned{false};          ///< a writer was pinned now (pinned_writer)
    bool released{false};        ///< the pinned writer went away
    bool conflict_began{false};  ///< a second writer appeared (or two at once)
    bool conflict_ended{false};  ///< back to at most one writer
    std::uint64_t pinned_writer{0};
    std::uint64_t released_writer{0};
    std::uint64_t other_writer{0};  ///< a writer that is not the pinned one (when conflict_began)
    std::size_t writers{0};         ///< matched writers now
  };

  /// The set of matched writers now (n may exceed what `matched` holds: then only the first
  /// kMaxTrackedWriters are looked at, and n > 1 is a conflict anyway).
  Change update(const std::uint64_t* matched, std::size_t n) noexcept;

  /// True for a sample of the pinned writer.
  [[nodiscard]] bool admits(std::uint64_t writer) const noexcept { return pinned_ != 0 && writer == pinned_; }
  [[nodiscard]] bool conflict() const noexcept { return conflict_; }
  [[nodiscard]] std::uint64_t pinned() const noexcept { return pinned_; }

 private:
  std::uint64_t pinned_{0};
  bool conflict_{false};
};

}  // namespace cellguard::robot
