// What the CSV unit tests share: a temporary directory and a chunk reader
// that delivers a text in pieces.
#ifndef PROBECAL_TESTS_UNIT_CSV_TEST_SUPPORT_H_
#define PROBECAL_TESTS_UNIT_CSV_TEST_SUPPORT_H_

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "probecal/io/csv.h"
#include "probecal/status.h"

namespace probecal::test {

// A fresh directory, removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    std::string pattern = ::testing::TempDir() + "probecal_csv_test_XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    const char* made = ::mkdtemp(buffer.data());
    EXPECT_NE(made, nullptr) << std::strerror(errno);
    path_ = made ? made : "";
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }
  std::set<std::string> Entries() const {
    std::set<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(path_)) {
      names.insert(entry.path().filename().string());
    }
    return names;
  }

 private:
  std::string path_;
};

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
