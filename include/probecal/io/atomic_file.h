// Writing files whole or not at all.
//
// A calibration that ends up in a controller must never come from a truncated
// file: content goes to a temporary file beside the target, is flushed and
// synced, then renamed over the target (atomic on POSIX file systems).
#ifndef PROBECAL_IO_ATOMIC_FILE_H_
#define PROBECAL_IO_ATOMIC_FILE_H_

#include <string>
#include <string_view>

#include "probecal/status.h"

namespace probecal {

Status WriteFileAtomically(const std::string& path, std::string_view content);

// Reads a whole file into `content`.
Status ReadFile(const std::string& path, std::string* content);

}  // namespace probecal

#endif  // PROBECAL_IO_ATOMIC_FILE_H_
