#pragma once
// Private helpers of rt's service threads.
namespace cellguard::rt {
/// Names the calling thread (visible in top/gdb/perf); best effort. Not RT.
void name_this_thread(const char* name) noexcept;
}  // namespace cellguard::rt
