// Temporary files for tests that write through the library.
#ifndef PROBECAL_TESTS_SUPPORT_TEMP_FILE_H_
#define PROBECAL_TESTS_SUPPORT_TEMP_FILE_H_

#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

namespace probecal::test {

// A fresh file path, removed at the end of the test.
class TempFile {
 public:
  TempFile() {
    std::string pattern = ::testing::TempDir() + "probecal_test_XXXXXX";
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    const int fd = ::mkstemp(buffer.data());
    EXPECT_GE(fd, 0);
    if (fd >= 0) ::close(fd);
    path_ = buffer.data();
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace probecal::test

#endif  // PROBECAL_TESTS_SUPPORT_TEMP_FILE_H_
