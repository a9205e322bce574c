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

#endif  // PROBECAL_CORE_ENSURE_H_
