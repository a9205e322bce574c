#include "probecal/io/matrix_text.h"

#include <charconv>
#include <cmath>
#include <string>

namespace probecal {

Status ParseMatrixText(std::string_view text, Eigen::Matrix3d* matrix) {
  Eigen::Matrix3d m;
  std::size_t pos = 0;
  for (int entry = 0; entry < 9; ++entry) {
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
    const std::size_t start = pos;
    const char* first = text.data() + pos;
    const char* last = text.data() + text.size();
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    const std::string where = "column " + std::to_string(start + 1) +
                              " (entry " + std::to_string(entry + 1) + " of 9)";
    if (ec != std::errc() || !std::isfinite(value)) {
      return Status::InvalidArgument("expected a finite number at " + where);
    }
    pos = static_cast<std::size_t>(ptr - text.data());
    while (pos < text.size() && (text[pos] == ' ' || text[pos] == '\t')) ++pos;
    if (entry < 8) {
      if (pos >= text.size() || text[pos] != ',') {
        return Status::InvalidArgument("expected ',' after entry " +
                                       std::to_string(entry + 1) +
                                       " at column " + std::to_string(pos + 1) +
                                       "; a matrix has 9 entries");
      }
      ++pos;
    }
    m(entry / 3, entry % 3) = value;
  }
  if (pos != text.size()) {
    return Status::InvalidArgument("unexpected text at column " +
                                   std::to_string(pos + 1) +
                                   " after the 9th entry");
  }
  *matrix = m;
  return Status::Ok();
}

}  // namespace probecal
