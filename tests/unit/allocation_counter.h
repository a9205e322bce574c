// A counting replacement of the global operator new, for tests that show a
// path allocates nothing. Include in exactly one translation unit of a test
// executable (it defines the replacement). Eigen's dynamic-size storage goes
// through malloc, not operator new: such tests use fixed-size Eigen only.
#ifndef PROBECAL_TESTS_UNIT_ALLOCATION_COUNTER_H_
#define PROBECAL_TESTS_UNIT_ALLOCATION_COUNTER_H_

#include <cstddef>
#include <cstdlib>
#include <new>

namespace probecal::test {
inline bool g_count_allocations = false;
inline std::size_t g_allocations = 0;
}  // namespace probecal::test

void* operator new(std::size_t size) {
  if (probecal::test::g_count_allocations)
    ++probecal::test::g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// GCC sees the replacement's malloc and free across inlining and mistakes
// them for a mismatched pair.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif  // PROBECAL_TESTS_UNIT_ALLOCATION_COUNTER_H_
