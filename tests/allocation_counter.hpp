// Counting allocator for the allocation tests: global operator new/delete (every form) is replaced
// by counting versions, armed only by a CountAllocations object. C-level allocation is counted
// too: on glibc by replacing malloc/calloc/realloc/aligned_alloc (through __libc_malloc), and
// under AddressSanitizer, whose own allocator cannot share malloc with a replacement, through the
// sanitizer's allocation hook instead. Replacement functions cannot be inline: include this header
// from exactly one source file of a test executable.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define EXOREHAB_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define EXOREHAB_UNDER_ASAN 1
#endif
#endif

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

std::atomic<bool> g_armed{false};
std::atomic<long> g_news{0};
std::atomic<long> g_mallocs{0};

void countNew() {
  if (g_armed.load(std::memory_order_relaxed)) g_news.fetch_add(1, std::memory_order_relaxed);
}

void* allocate(std::size_t size) {
  countNew();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

void* allocateAligned(std::size_t size, std::align_val_t align) {
  countNew();
  const std::size_t a = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + a - 1) / a * a;
  if (void* p = std::aligned_alloc(a, rounded == 0 ? a : rounded)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) {
  return allocate(size);
}
void* operator new[](std::size_t size) {
  return allocate(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  countNew();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  countNew();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new(std::size_t size, std::align_val_t align) {
  return allocateAligned(size, align);
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return allocateAligned(size, align);
}
void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  try {
    return allocateAligned(size, align);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  try {
    return allocateAligned(size, align);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

#if defined(EXOREHAB_UNDER_ASAN)
// Under ASan: its allocator calls this hook for every malloc, calloc, realloc and aligned_alloc
// (and so for every operator new above, which allocates through malloc).
#define EXOREHAB_COUNTS_MALLOC 1
extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void* pointer, std::size_t size),
    void (*free_hook)(const volatile void* pointer));

namespace {

void countMalloc(const volatile void*, std::size_t) {
  if (g_armed.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
}

/// The sanitizer takes hooks in pairs; frees are not counted.
void ignoreFree(const volatile void*) {}

/// Installed before main(): the hook must be in place before any test arms the counters.
const int g_malloc_hook_installed =
    __sanitizer_install_malloc_and_free_hooks(countMalloc, ignoreFree);

}  // namespace

// Elsewhere: malloc itself, through glibc's exported implementation.
#elif defined(__GLIBC__) && !defined(EXOREHAB_NO_MALLOC_HOOK)
#define EXOREHAB_COUNTS_MALLOC 1
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t align, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) noexcept {
  if (g_armed.load(std::memory_order_relaxed)) g_mallocs.fetch_add(1, std::memory_order_relaxed);
  return __libc_memalign(align, size);
}
void free(void* p) noexcept {
  __libc_free(p);
}
}
#else
#define EXOREHAB_COUNTS_MALLOC 0
#endif

namespace exorehab::testing {

/// Arms the counters for its lifetime (pause() / resume() leave work out of the count).
class CountAllocations {
 public:
  CountAllocations() {
#if defined(EXOREHAB_UNDER_ASAN)
    // Zero means the sanitizer took no hook (its table is full): mallocs would go uncounted.
    if (g_malloc_hook_installed == 0) std::abort();
#endif
    g_news.store(0);
    g_mallocs.store(0);
    g_armed.store(true);
  }
  ~CountAllocations() {
    g_armed.store(false);
  }
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  void pause() {
    g_armed.store(false);
  }
  void resume() {
    g_armed.store(true);
  }
  long news() const {
    return g_news.load();
  }
  long mallocs() const {
    return g_mallocs.load();
  }
};

}  // namespace exorehab::testing
