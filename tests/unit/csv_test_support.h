// What the CSV unit tests share: a chunk reader that delivers a text in
// pieces, and the temporary directory of support/temp_file.h.
#ifndef PROBECAL_TESTS_UNIT_CSV_TEST_SUPPORT_H_
#define PROBECAL_TESTS_UNIT_CSV_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstring>
#include <string>
#include <utility>

#include "probecal/io/csv.h"
#include "probecal/status.h"
#include "support/temp_file.h"

namespace probecal::test {

// Delivers `text` in pieces of at most `piece` bytes.
inline CsvChunkReader Pieces(std::string text, std::size_t piece) {
  return [text = std::move(text), piece, pos = std::size_t{0}](
             char* buffer, std::size_t capacity, std::size_t* size) mutable {
    *size = std::min({piece, capacity, text.size() - pos});
    std::memcpy(buffer, text.data() + pos, *size);
    pos += *size;
    return Status::Ok();
  };
}

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_UNIT_CSV_TEST_SUPPORT_H_
