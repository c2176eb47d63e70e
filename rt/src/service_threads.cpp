// Common helpers of rt's service threads (non-real-time side).
#include "service_threads.hpp"

#include <pthread.h>

namespace cellguard::rt {

/// Names the calling thread (visible in top/gdb/perf); best effort.
void name_this_thread(const char* name) noexcept { pthread_setname_np(pthread_self(), name); }

}  // namespace cellguard::rt
