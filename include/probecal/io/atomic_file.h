// Writing files whole or not at all.
//
// A calibration that ends up in a controller must never come from a truncated
// file: content goes to a temporary file beside the target, is flushed and
// synced, then renamed over the target (atomic on POSIX file systems). A
// process killed at any point (SIGKILL, power cut after the sync) leaves the
// target either as it was or with the complete new content.
//
// Leftovers. On Linux the content is written to an unnamed file (O_TMPFILE in
// the target's directory), which the kernel discards if the process dies
// before it is given a name: a kill during the write leaves nothing behind.
// Only for the two system calls between naming it and renaming it over the
// target does it carry a name. Where O_TMPFILE is not available (other
// systems, file systems without it, no /proc to name it through) the
// temporary is created named from the start. Either way its name is
//   <dir>/.<target name>.probecal-tmp.XXXXXX     (XXXXXX random)
// hidden, next to its target and recognisable: after a crash, files matching
// `.*.probecal-tmp.*` are incomplete writes and may be deleted.
//
// Test hook. With the environment variable PROBECAL_TEST_STOP_MID_WRITE set to
// the target's file name (the part after the last '/'; a trailing '*'
// matches any name that begins with what precedes it), the process stops
// itself (SIGSTOP) twice while writing that target: once with half the
// content written to the temporary, once with all of it written and synced
// but before the temporary is named and renamed. A test can then kill it at
// either point deterministically (tests/cli/interrupt_tests.cmake). The hook
// only ever stops the calling process, which whoever sets its environment can
// do anyway; unset or not matching, it costs one getenv per write.
#ifndef PROBECAL_IO_ATOMIC_FILE_H_
#define PROBECAL_IO_ATOMIC_FILE_H_

#include <string>
#include <string_view>

#include "probecal/status.h"

namespace probecal {

// The suffix, before the random part, of every temporary name (see above).
inline constexpr const char* kAtomicTempMarker = ".probecal-tmp.";

// The environment variable of the test hook (see above).
inline constexpr const char* kStopMidWriteEnv = "PROBECAL_TEST_STOP_MID_WRITE";

Status WriteFileAtomically(const std::string& path, std::string_view content);

// Reads a whole file into `content`.
Status ReadFile(const std::string& path, std::string* content);

}  // namespace probecal

#endif  // PROBECAL_IO_ATOMIC_FILE_H_
