#pragma once
// Per-thread heap-operation counters (SR-07): the loop runner reads them around every tick, so
// an allocation on the loop thread after start-up is seen, counted and — in strict mode — turned
// into a fault (protective stop).
//
// How they count (see rt/README.md):
//  - normal builds: the global operator new/delete family is replaced and the malloc family
//    (malloc, calloc, realloc, free, posix_memalign, aligned_alloc, memalign, valloc, pvalloc)
//    is interposed, both forwarding to glibc's allocator; every call bumps a thread_local
//    (initial-exec TLS, so counting never allocates itself).
//  - ASan / TSan builds: those runtimes own malloc and operator new, so nothing is replaced;
//    the counters are bumped from the sanitizer's malloc/free hooks, which see every heap
//    operation of the program (malloc family and operator new alike).
// The counters are linked in with any use of this header's functions (the loop runner uses them).
#include <cstdint>

namespace cellguard::rt::alloc {

struct ThreadCounts {
  std::uint64_t allocations{0};  ///< malloc/calloc/realloc/new/aligned variants on this thread
  std::uint64_t frees{0};        ///< free/delete of a non-null pointer on this thread
};

/// The calling thread's counters since it started. Real-time safe (a TLS read).
[[nodiscard]] ThreadCounts this_thread() noexcept;

/// How counting works in this build (static string, for the evidence report).
[[nodiscard]] const char* mechanism() noexcept;

/// True when the counters are live (the hooks or replacements are installed).
[[nodiscard]] bool active() noexcept;

}  // namespace cellguard::rt::alloc
