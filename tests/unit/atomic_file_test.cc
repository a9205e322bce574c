// Writing files whole or not at all (io/atomic_file.h): failures leave no
// trace, modes are kept; and under interruption, where a child process
// writes through the PROBECAL_TEST_STOP_MID_WRITE hook and the parent
// inspects the directory at each stop and kills it. ReadFile too.
#include "probecal/io/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <string>

namespace probecal {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/probecal_atomic_XXXXXX";
    ASSERT_NE(::mkdtemp(pattern), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return dir_ + "/" + name; }

  std::set<std::string> Entries() const {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_)) {
      names.insert(e.path().filename().string());
    }
    return names;
  }

  std::string Content(const std::string& name) const {
    std::string content;
    EXPECT_TRUE(ReadFile(Path(name), &content).ok()) << name;
    return content;
  }

  // Forks a child that writes `content` to `name` with the hook set to
  // `hook` and exits 0 on success, 1 on failure.
  pid_t StartWriter(const std::string& name, const std::string& content,
                    const std::string& hook) const {
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setenv(kStopMidWriteEnv, hook.c_str(), 1);
      ::_exit(WriteFileAtomically(Path(name), content).ok() ? 0 : 1);
    }
    return pid;
  }

  std::string dir_;
};

using WriteFileAtomicallyTest = AtomicFileTest;
using ReadFileTest = AtomicFileTest;

TEST_F(WriteFileAtomicallyTest, MissingDirectoryLeavesNothing) {
  const std::string path = Path("missing/out.csv");
  const Status status = WriteFileAtomically(path, "content");
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(status.message().find(Path("missing")), std::string::npos)
      << status.message();
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(Entries().empty());
}

// The rename fails after the temporary was written: it must be removed.
TEST_F(WriteFileAtomicallyTest, FailedRenameRemovesTheTemporary) {
  const std::string path = Path("target");
  ASSERT_TRUE(fs::create_directory(path));
  ASSERT_TRUE(fs::create_directory(path + "/occupied"));  // Not empty.
  const Status status = WriteFileAtomically(path, "content");
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
  EXPECT_EQ(Entries(), (std::set<std::string>{"target"}));
  EXPECT_TRUE(fs::is_directory(path + "/occupied"));
}

TEST_F(WriteFileAtomicallyTest, ReplacesAnExistingFileKeepingItsMode) {
  const std::string path = Path("data.csv");
  ASSERT_TRUE(
      WriteFileAtomically(path, "old content, longer than the new").ok());
  ASSERT_EQ(::chmod(path.c_str(), 0640), 0);
  ASSERT_TRUE(WriteFileAtomically(path, "new").ok());
  std::string content;
  ASSERT_TRUE(ReadFile(path, &content).ok());
  EXPECT_EQ(content, "new");
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(Entries(), (std::set<std::string>{"data.csv"}));
}

TEST_F(WriteFileAtomicallyTest, NewFileIsReadableByOthers) {
  const std::string path = Path("new.csv");
  ASSERT_TRUE(WriteFileAtomically(path, "").ok());
  struct stat st;
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);  // Not mkstemp's 0600.
  EXPECT_EQ(st.st_size, 0);
}

TEST_F(WriteFileAtomicallyTest, NotAFilePath) {
  EXPECT_EQ(WriteFileAtomically(Path(""), "x").code(), StatusCode::kIoError);
  EXPECT_EQ(WriteFileAtomically("", "x").code(), StatusCode::kIoError);
  EXPECT_TRUE(Entries().empty());
}

TEST_F(ReadFileTest, ReadsBinaryContentWhole) {
  const std::string path = Path("blob");
  std::string blob(300000, '\0');
  std::mt19937_64 rng(7);
  for (char& c : blob) c = static_cast<char>(rng());
  ASSERT_TRUE(WriteFileAtomically(path, blob).ok());
  std::string content = "previous";
  ASSERT_TRUE(ReadFile(path, &content).ok());
  EXPECT_EQ(content, blob);
}

TEST_F(ReadFileTest, MissingFileLeavesContentAlone) {
  std::string content = "previous";
  const Status status = ReadFile("/nonexistent/probecal/file", &content);
  EXPECT_EQ(status.code(), StatusCode::kIoError);
  EXPECT_NE(status.message().find("/nonexistent/probecal/file"),
            std::string::npos);
  EXPECT_EQ(content, "previous");
}

// The child's next state change: true if it stopped.
bool Stopped(pid_t pid, int* status) {
  EXPECT_EQ(::waitpid(pid, status, WUNTRACED), pid);
  return WIFSTOPPED(*status);
}

void Kill(pid_t pid) {
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
}

// A megabyte: the write is many pages, the halfway stop in the middle.
std::string Big() {
  std::string s(1 << 20, 'x');
  for (std::size_t i = 0; i < s.size(); i += 64) s[i] = '\n';
  return s;
}

TEST_F(AtomicFileTest, KilledMidWriteLeavesThePreviousVersionAndNoTrace) {
  ASSERT_TRUE(WriteFileAtomically(Path("cal.json"), "previous\n").ok());
  const pid_t pid = StartWriter("cal.json", Big(), "cal.json");
  int status = 0;
  ASSERT_TRUE(Stopped(pid, &status)) << "the hook did not stop the writer";
  // Half written: the temporary is unnamed (O_TMPFILE), nothing to see.
  EXPECT_EQ(Entries(), (std::set<std::string>{"cal.json"}));
  EXPECT_EQ(Content("cal.json"), "previous\n");
  Kill(pid);
  EXPECT_EQ(Entries(), (std::set<std::string>{"cal.json"}));
  EXPECT_EQ(Content("cal.json"), "previous\n");
}

TEST_F(AtomicFileTest, KilledAfterTheSyncLeavesNoTargetAndNoTrace) {
  const pid_t pid = StartWriter("new.csv", Big(), "new.csv");
  int status = 0;
  ASSERT_TRUE(Stopped(pid, &status));
  ::kill(pid, SIGCONT);
  ASSERT_TRUE(Stopped(pid, &status)) << "no second stop";
  EXPECT_TRUE(Entries().empty());
  Kill(pid);
  EXPECT_TRUE(Entries().empty());
}

TEST_F(AtomicFileTest, ContinuedWriteCompletes) {
  ASSERT_TRUE(WriteFileAtomically(Path("out.csv"), "previous\n").ok());
  const std::string big = Big();
  const pid_t pid = StartWriter("out.csv", big, "out.csv");
  int status = 0;
  for (int stop = 0; stop < 2; ++stop) {
    ASSERT_TRUE(Stopped(pid, &status)) << "stop " << stop;
    EXPECT_EQ(Content("out.csv"), "previous\n");
    ::kill(pid, SIGCONT);
  }
  ASSERT_FALSE(Stopped(pid, &status));
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(Content("out.csv"), big);
  EXPECT_EQ(Entries(), (std::set<std::string>{"out.csv"}));
}

TEST_F(AtomicFileTest, EmptyContentStopsTwiceToo) {
  const pid_t pid = StartWriter("empty", "", "empty");
  int status = 0;
  for (int stop = 0; stop < 2; ++stop) {
    ASSERT_TRUE(Stopped(pid, &status)) << "stop " << stop;
    ::kill(pid, SIGCONT);
  }
  ASSERT_FALSE(Stopped(pid, &status));
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(Content("empty"), "");
}

TEST_F(AtomicFileTest, HookMatchesItsTargetOrAPrefixPattern) {
  // Another name, an empty pattern, a prefix without the star, a star not
  // at the end: no stop.
  for (const std::string hook : {"other.csv", "", "out", "*x"}) {
    const pid_t pid = StartWriter("out.csv", "data\n", hook);
    int status = 0;
    EXPECT_FALSE(Stopped(pid, &status)) << "hook '" << hook << "'";
    if (WIFSTOPPED(status)) Kill(pid);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << hook;
  }
  // A prefix with '*' (a staged file named after its target), and '*'.
  for (const std::string hook : {"out.*", "*"}) {
    const pid_t pid = StartWriter("out.csv", "data\n", hook);
    int status = 0;
    EXPECT_TRUE(Stopped(pid, &status)) << "hook '" << hook << "'";
    Kill(pid);
  }
}

}  // namespace
}  // namespace probecal
