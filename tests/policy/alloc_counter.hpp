#pragma once
// Heap allocation counting for tests (alloc_counter.cpp replaces global operator new).
namespace fuzzyrl::policy::test {
void start_counting_allocations();
// Allocations since start_counting_allocations().
long stop_counting_allocations();
}  // namespace fuzzyrl::policy::test
