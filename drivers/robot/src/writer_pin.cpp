#include "cellguard/robot/writer_pin.hpp"

namespace cellguard::robot {

WriterPin::Change WriterPin::update(const std::uint64_t* matched, std::size_t n) noexcept {
  Change c;
  c.writers = n;
  const std::size_t seen = n < kMaxTrackedWriters ? n : kMaxTrackedWriters;
  if (pinned_ != 0) {
    bool still = false;
    for (std::size_t i = 0; i < seen; ++i) still = still || matched[i] == pinned_;
    if (!still) {
      c.released = true;
      c.released_writer = pinned_;
      pinned_ = 0;
    }
  }
  if (pinned_ == 0 && n == 1) {
    pinned_ = matched[0];
    c.pinned = true;
    c.pinned_writer = pinned_;
  }
  const bool conflict = n > 1;
  if (conflict && !conflict_) {
    c.conflict_began = true;
    for (std::size_t i = 0; i < seen; ++i) {
      if (matched[i] != pinned_) {
        c.other_writer = matched[i];
        break;
      }
    }
  }
  if (!conflict && conflict_) c.conflict_ended = true;
  conflict_ = conflict;
  return c;
}

}  // namespace cellguard::robot
