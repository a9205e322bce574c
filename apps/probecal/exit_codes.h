// Exit codes of the probecal tool (documented in README.md "Exit codes").
#ifndef PROBECAL_APPS_PROBECAL_EXIT_CODES_H_
#define PROBECAL_APPS_PROBECAL_EXIT_CODES_H_

namespace probecal::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInternal = 1;      // An unexpected failure (a bug).
inline constexpr int kExitBadInput = 2;      // Bad usage, bad option, bad file.
inline constexpr int kExitSolverFailed = 3;  // The solver failed or diverged.
inline constexpr int kExitUndetermined = 4;  // --strict and undetermined.

}  // namespace probecal::cli

#endif  // PROBECAL_APPS_PROBECAL_EXIT_CODES_H_
