#pragma once
// Allocation counting for the tests that prove a path allocates nothing (STYLE.md
// "The proof"; Drake's limit-malloc test is the model):
//
//   fuzzyrl::test_support::AllocationGuard guard;           // every thread
//   core.cycle(t);
//   EXPECT_EQ(guard.allocations(), 0);
//
// What is counted: global operator new/delete in all their forms (replaced by
// alloc_guard.cpp) and, in builds without a sanitizer, the C allocator too (malloc,
// calloc, realloc, memalign, aligned_alloc, posix_memalign, valloc, pvalloc, free),
// which Eigen and Bullet use. The C allocator is replaced through glibc's documented
// replacement of malloc: the replacements count and forward to __libc_malloc and its
// siblings. ASan and TSan intercept malloc themselves (their runtime defines it), so
// in the sanitizer builds (FUZZYRL_SANITIZE set; presets asan and tsan) only operator
// new/delete are counted: counts_malloc() says which, and an allocation hook of a
// library (Bullet's btAlignedAllocSetCustom) can use counting_malloc/counting_free to
// be counted in every build.
//
// Linking: the replacements must be in a test executable exactly once and never in a
// library, so they live in the object library fuzzyrl::test_alloc_counter, which a test
// executable links directly (target_link_libraries(<test> PRIVATE
// fuzzyrl::test_alloc_counter)). A test that uses the guard without it fails to link
// rather than counting nothing.
#include <cstddef>

namespace fuzzyrl::test_support {

enum class AllocationScope {
  kProcess,     // allocations of every thread of the process
  kThisThread,  // only those of the thread that made the guard
};

// Counts from its construction on; allocations() and frees() may be read any number
// of times. Any thread may make one; guards nest and overlap freely (nothing is
// switched on or off, each guard remembers the counters it started from).
class AllocationGuard {
 public:
  explicit AllocationGuard(AllocationScope scope = AllocationScope::kProcess) noexcept;
  // Allocations (operator new, and the C allocator where counted; a realloc counts as
  // one) since construction.
  long allocations() const noexcept;
  // Frees of non-null pointers (operator delete, and free where counted).
  long frees() const noexcept;

 private:
  AllocationScope scope_;
  long allocations_at_start_;
  long frees_at_start_;
};

// Makes `p` visible outside the compiler's view, so that an allocation a test makes only
// to see it counted is not dropped (C++14 lets compilers elide a new/delete pair).
inline void escape(const void* p) { asm volatile("" : : "g"(p) : "memory"); }

// Whether malloc and its siblings are counted in this build (false under sanitizers).
bool counts_malloc() noexcept;

// malloc/free that are counted once in every build (for a library's allocation hooks).
void* counting_malloc(std::size_t size) noexcept;
void counting_free(void* p) noexcept;

}  // namespace fuzzyrl::test_support
