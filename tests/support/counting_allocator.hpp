#pragma once
// Counting global allocator for the "no heap allocation in the inner loop" tests.
// Include this header in exactly ONE .cpp of a test executable: it replaces the global
// operator new/delete of that executable with malloc/free versions that count allocations
// while a CountAllocations scope is alive on the calling thread.
#include <cstdlib>
#include <new>

namespace trajopt::testing_support {
inline thread_local bool counting_allocations = false;
inline thread_local long allocation_count = 0;

// Counts the allocations made on this thread while alive.
struct CountAllocations {
  CountAllocations() {
    allocation_count = 0;
    counting_allocations = true;
  }
  ~CountAllocations() { counting_allocations = false; }
  long count() const { return allocation_count; }
};
}  // namespace trajopt::testing_support

// The replaced new/delete pair is malloc/free on both sides; GCC's -Wmismatched-new-delete
// cannot see that after inlining.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (trajopt::testing_support::counting_allocations) ++trajopt::testing_support::allocation_count;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
