// PROBECAL_ENSURE: the core's one assertion macro.
//
// The firmware-safe core throws nothing and must not abort a machine
// controller on its own. By default PROBECAL_ENSURE compiles away. A build that
// defines PROBECAL_ENABLE_ENSURE gets a call to a handler it supplies:
//
//   extern "C" void probecal_ensure_failed(const char* file, int line,
//                                          const char* expression);
//
// (as Sophus' SOPHUS_ENSURE and fmt's FMT_THROW let the user decide). The
// handler may log, trap or reset; the core does not assume it returns or not.
// Invariants only: conditions a caller can cause are reported by status.
#ifndef PROBECAL_CORE_ENSURE_H_
#define PROBECAL_CORE_ENSURE_H_

#ifdef PROBECAL_ENABLE_ENSURE
extern "C" void probecal_ensure_failed(const char* file, int line,
                                       const char* expression);
#define PROBECAL_ENSURE(expr)                                       \
  do {                                                              \
    if (!(expr)) probecal_ensure_failed(__FILE__, __LINE__, #expr); \
  } while (false)
#else
#define PROBECAL_ENSURE(expr) \
  do {                        \
  } while (false && (expr))
#endif

// Eigen's own assertions in a firmware build. With PROBECAL_FIRMWARE defined
// (probecal::core_c and c_api_impl.h define it), eigen_assert becomes
// PROBECAL_ENSURE, so that a build without NDEBUG pulls no assert() (newlib's
// __assert_func brings fiprintf, malloc and abort). This works only if
// eigen_assert is defined before Eigen is first included: every core header
// includes this one first. A translation unit that included Eigen before the
// core, without NDEBUG or EIGEN_NO_DEBUG, is refused. A definition of
// eigen_assert the build already has is kept.
#ifdef PROBECAL_FIRMWARE
#if defined(EIGEN_CORE_H) && !defined(NDEBUG) && !defined(EIGEN_NO_DEBUG)
#error "probecal core (PROBECAL_FIRMWARE): Eigen was included before the core without NDEBUG or EIGEN_NO_DEBUG, so Eigen's asserts call assert() and pull __assert_func, printf, malloc and abort into the firmware. Include probecal/core headers before any Eigen header, or define EIGEN_NO_DEBUG (or NDEBUG) for this translation unit."
#endif
#if !defined(EIGEN_CORE_H) && !defined(eigen_assert)
#define eigen_assert(x) PROBECAL_ENSURE(x)
#endif
#ifndef EIGEN_CORE_H
// Eigen comes after this point with eigen_assert already decided.
#define PROBECAL_CORE_EIGEN_ASSERT_ROUTED 1
#endif
#endif  // PROBECAL_FIRMWARE

#endif  // PROBECAL_CORE_ENSURE_H_
