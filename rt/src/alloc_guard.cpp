// Heap-operation counting per thread (SR-07). Built with exceptions (rt/CMakeLists.txt): the
// replaced operator new must keep the standard contract for every other thread of the process.
#include "cellguard/rt/alloc_guard.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CELLGUARD_ALLOC_SANITIZER_HOOKS 1
#else
#define CELLGUARD_ALLOC_SANITIZER_HOOKS 0
#endif

namespace cellguard::rt::alloc {
namespace {
// initial-exec: static TLS, resolved at load time; touching it never calls malloc (which would
// recurse through the interposed malloc below).
__attribute__((tls_model("initial-exec"))) thread_local ThreadCounts t_counts{};
}  // namespace

ThreadCounts this_thread() noexcept { return t_counts; }
}  // namespace cellguard::rt::alloc

namespace {
inline void count_alloc(const void* p) noexcept {
  if (p != nullptr) {
    ++cellguard::rt::alloc::t_counts.allocations;
  }
}
inline void count_free(const void* p) noexcept {
  if (p != nullptr) {
    ++cellguard::rt::alloc::t_counts.frees;
  }
}
}  // namespace

#if CELLGUARD_ALLOC_SANITIZER_HOOKS

// NOLINTNEXTLINE(readability-identifier-naming, bugprone-reserved-identifier): the sanitizer API
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void* p, std::size_t /*size*/) { count_alloc(const_cast<const void*>(p)); }
void on_free(const volatile void* p) { count_free(const_cast<const void*>(p)); }

// Installed before main() (the runtime requires it before other threads start).
bool g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(&on_malloc, &on_free) != 0;
}  // namespace

namespace cellguard::rt::alloc {
const char* mechanism() noexcept {
#if defined(__SANITIZE_ADDRESS__)
  return "sanitizer malloc/free hooks (ASan build: malloc family and operator new counted)";
#else
  return "sanitizer malloc/free hooks (TSan build: malloc family and operator new counted)";
#endif
}
bool active() noexcept { return g_hooks_installed; }
}  // namespace cellguard::rt::alloc

#else  // normal build: replace operator new/delete and interpose the malloc family

// glibc's own allocator entry points (exported for exactly this use: interposing malloc).
// NOLINTBEGIN(readability-identifier-naming, bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void __libc_free(void* p);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void* __libc_valloc(std::size_t size);
void* __libc_pvalloc(std::size_t size);
// NOLINTEND(readability-identifier-naming, bugprone-reserved-identifier)

void* malloc(std::size_t size) noexcept {
  void* p = __libc_malloc(size);
  count_alloc(p);
  return p;
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  void* p = __libc_calloc(n, size);
  count_alloc(p);
  return p;
}
void* realloc(void* old, std::size_t size) noexcept {
  void* p = __libc_realloc(old, size);
  // Any realloc is a heap operation, whether it grows, shrinks, frees or moves.
  ++cellguard::rt::alloc::t_counts.allocations;
  return p;
}
void free(void* p) noexcept {
  count_free(p);
  __libc_free(p);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  void* p = __libc_memalign(alignment, size);
  count_alloc(p);
  return p;
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  void* p = __libc_memalign(alignment, size);
  count_alloc(p);
  return p;
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) {
    return 22;  // EINVAL
  }
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) {
    return 12;  // ENOMEM
  }
  count_alloc(p);
  *out = p;
  return 0;
}
void* valloc(std::size_t size) noexcept {
  void* p = __libc_valloc(size);
  count_alloc(p);
  return p;
}
void* pvalloc(std::size_t size) noexcept {
  void* p = __libc_pvalloc(size);
  count_alloc(p);
  return p;
}
}  // extern "C"

namespace {
// The standard contract: retry through the new-handler, throw std::bad_alloc when there is none.
void* new_impl(std::size_t size) {
  if (size == 0) {
    size = 1;
  }
  for (;;) {
    void* p = __libc_malloc(size);
    if (p != nullptr) {
      count_alloc(p);
      return p;
    }
    std::new_handler h = std::get_new_handler();
    if (h == nullptr) {
      throw std::bad_alloc();
    }
    h();
  }
}
void* new_aligned_impl(std::size_t size, std::size_t alignment) {
  if (size == 0) {
    size = 1;
  }
  for (;;) {
    void* p = __libc_memalign(alignment, size);
    if (p != nullptr) {
      count_alloc(p);
      return p;
    }
    std::new_handler h = std::get_new_handler();
    if (h == nullptr) {
      throw std::bad_alloc();
    }
    h();
  }
}
void delete_impl(void* p) noexcept {
  count_free(p);
  __libc_free(p);
}
}  // namespace

void* operator new(std::size_t size) { return new_impl(size); }
void* operator new[](std::size_t size) { return new_impl(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return new_impl(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return new_impl(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t a) { return new_aligned_impl(size, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t size, std::align_val_t a) {
  return new_aligned_impl(size, static_cast<std::size_t>(a));
}
void* operator new(std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return new_aligned_impl(size, static_cast<std::size_t>(a));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return new_aligned_impl(size, static_cast<std::size_t>(a));
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { delete_impl(p); }
void operator delete[](void* p) noexcept { delete_impl(p); }
void operator delete(void* p, std::size_t) noexcept { delete_impl(p); }
void operator delete[](void* p, std::size_t) noexcept { delete_impl(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { delete_impl(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { delete_impl(p); }
void operator delete(void* p, std::align_val_t) noexcept { delete_impl(p); }
void operator delete[](void* p, std::align_val_t) noexcept { delete_impl(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { delete_impl(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { delete_impl(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { delete_impl(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { delete_impl(p); }

namespace cellguard::rt::alloc {
const char* mechanism() noexcept {
  return "replaced operator new/delete + interposed malloc family (glibc __libc_* underneath)";
}
bool active() noexcept { return true; }
}  // namespace cellguard::rt::alloc

#endif
