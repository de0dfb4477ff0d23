// The replaced allocation functions behind AllocationGuard (see alloc_guard.hpp). In
// their own translation unit so that the compiler does not inline them into callers
// (and warn about new/free pairs that are in fact matched).
#include "tests/support/alloc_guard.hpp"

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>

#ifndef FUZZYRL_TEST_COUNT_MALLOC
#error "FUZZYRL_TEST_COUNT_MALLOC (0 or 1) comes from tests/support/CMakeLists.txt"
#endif
// A second line of defence if the build system's flag and the compiler disagree.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#undef FUZZYRL_TEST_COUNT_MALLOC
#define FUZZYRL_TEST_COUNT_MALLOC 0
#endif
#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#undef FUZZYRL_TEST_COUNT_MALLOC
#define FUZZYRL_TEST_COUNT_MALLOC 0
#endif
#endif

namespace {

// Always counting: a guard subtracts the values it started from. The per-thread
// counters are plain thread_locals of the executable (static TLS: reading them never
// allocates, so they are safe inside malloc).
std::atomic<long> g_allocations{0};
std::atomic<long> g_frees{0};
thread_local long t_allocations = 0;
thread_local long t_frees = 0;

void note_allocation() noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  ++t_allocations;
}
void note_free(const void* p) noexcept {
  if (p == nullptr) return;
  g_frees.fetch_add(1, std::memory_order_relaxed);
  ++t_frees;
}

}  // namespace

#if FUZZYRL_TEST_COUNT_MALLOC
// glibc's own allocator under its internal names ("Replacing malloc" in the glibc manual).
// NOLINTBEGIN(readability-identifier-naming): glibc's names
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
void __libc_free(void*);
// NOLINTEND(readability-identifier-naming)
}

namespace {
// The uncounted allocator under the counted operator new.
void* raw_malloc(std::size_t n) noexcept {
  return __libc_malloc(n);
}
void* raw_aligned(std::size_t alignment, std::size_t n) noexcept {
  return __libc_memalign(alignment, n);
}
void raw_free(void* p) noexcept {
  __libc_free(p);
}
}  // namespace

extern "C" {
void* malloc(std::size_t n) noexcept {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  note_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) noexcept {
  note_allocation();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) noexcept {
  note_allocation();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  note_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  note_allocation();
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) noexcept {
  note_allocation();
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) noexcept {
  note_allocation();
  return __libc_pvalloc(n);
}
void free(void* p) noexcept {
  note_free(p);
  __libc_free(p);
}
}
#else
namespace {
void* raw_malloc(std::size_t n) noexcept {
  return std::malloc(n);
}
void* raw_aligned(std::size_t alignment, std::size_t n) noexcept {
  void* p = nullptr;
  return posix_memalign(&p, alignment < sizeof(void*) ? sizeof(void*) : alignment, n) == 0 ? p : nullptr;
}
void raw_free(void* p) noexcept {
  std::free(p);
}
}  // namespace
#endif

namespace {
void* counted_new(std::size_t n) {
  note_allocation();
  if (void* p = raw_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* counted_new(std::size_t n, std::align_val_t alignment) {
  note_allocation();
  if (void* p = raw_aligned(static_cast<std::size_t>(alignment), n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* counted_new_nothrow(std::size_t n) noexcept {
  note_allocation();
  return raw_malloc(n == 0 ? 1 : n);
}
void* counted_new_nothrow(std::size_t n, std::align_val_t alignment) noexcept {
  note_allocation();
  return raw_aligned(static_cast<std::size_t>(alignment), n == 0 ? 1 : n);
}
void counted_delete(void* p) noexcept {
  note_free(p);
  raw_free(p);
}
}  // namespace

void* operator new(std::size_t n) {
  return counted_new(n);
}
void* operator new[](std::size_t n) {
  return counted_new(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_new(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_new(n, a);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted_new_nothrow(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted_new_nothrow(n);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new_nothrow(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_new_nothrow(n, a);
}
void operator delete(void* p) noexcept {
  counted_delete(p);
}
void operator delete[](void* p) noexcept {
  counted_delete(p);
}
void operator delete(void* p, std::size_t) noexcept {
  counted_delete(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  counted_delete(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  counted_delete(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  counted_delete(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  counted_delete(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  counted_delete(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  counted_delete(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  counted_delete(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  counted_delete(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  counted_delete(p);
}

namespace fuzzyrl::test_support {

AllocationGuard::AllocationGuard(AllocationScope scope) noexcept
    : scope_(scope),
      allocations_at_start_(scope == AllocationScope::kProcess ? g_allocations.load() : t_allocations),
      frees_at_start_(scope == AllocationScope::kProcess ? g_frees.load() : t_frees) {}

long AllocationGuard::allocations() const noexcept {
  return (scope_ == AllocationScope::kProcess ? g_allocations.load() : t_allocations) - allocations_at_start_;
}

long AllocationGuard::frees() const noexcept {
  return (scope_ == AllocationScope::kProcess ? g_frees.load() : t_frees) - frees_at_start_;
}

bool counts_malloc() noexcept {
  return FUZZYRL_TEST_COUNT_MALLOC != 0;
}

void* counting_malloc(std::size_t size) noexcept {
  if (!counts_malloc()) note_allocation();
  return std::malloc(size);
}

void counting_free(void* p) noexcept {
  if (!counts_malloc()) note_free(p);
  std::free(p);
}

}  // namespace fuzzyrl::test_support
