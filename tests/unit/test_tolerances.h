// Named tolerances for the unit tests.
//
// Arithmetic tolerances are a few ulps of the scalar scaled by the size of the
// quantities involved; physical ones are in mm.
#ifndef PROBECAL_TESTS_UNIT_TEST_TOLERANCES_H_
#define PROBECAL_TESTS_UNIT_TEST_TOLERANCES_H_

#include <limits>

namespace probecal::test {

// Rounding tolerance for O(1) quantities after O(10) flops: 64 ulps.
template <typename T>
constexpr T kRoundingTol = T(64) * std::numeric_limits<T>::epsilon();

// Rounding tolerance relative to a coordinate of magnitude `scale_mm`.
template <typename T>
constexpr T RoundingTolAt(T scale_mm) {
  return kRoundingTol<T> * (scale_mm > T(1) ? scale_mm : T(1));
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_UNIT_TEST_TOLERANCES_H_
