// Kills a probecal command while it writes a file, and checks that the file is
// then either absent or its complete previous version, never truncated, and
// that no temporary is left behind ("nothing lost").
//
// Usage:
//   interrupt_write MODE TARGET [--previous TEXT] [--allow-leftover PREFIX]
//                   [--hook PATTERN] [--unchanged FILE] -- PROGRAM ARGS...
// MODE
//   mid       stop the command with half of TARGET's content written (the
//             PROBECAL_TEST_STOP_MID_WRITE hook of io/atomic_file.h), SIGKILL
//   synced    let it go on to the second stop (all written and synced, not
//             yet renamed), SIGKILL
//   complete  run it once without the hook (the reference), restore the
//             previous state, then through both stops to a normal exit: the
//             target must equal the reference
//   delays    the reference run without the hook timed at T, then eight runs
//             killed after T * k / 8, k = 0..7 (no hook): each leaves the
//             previous version or the reference, nothing else
// TARGET is written with TEXT before each run (--previous), or removed when
// it is not given. The hook matches TARGET's file name unless --hook gives a
// pattern (a trailing '*' matches a prefix: the staged truth JSON of
// `simulate`). In `mid` and `synced` the hook must fire: a command that wrote
// TARGET without WriteFileAtomically would exit instead, and fail here.
// A new directory entry is a leftover and fails the check unless its name
// begins with an --allow-leftover prefix (the option may repeat). Each
// --unchanged FILE (may repeat; another output of the same command) must be
// byte for byte what it was before the run, after a kill. TARGET's directory
// is created if missing; give each test its own, since every new entry in it
// counts.
// Exit status 0 when every check holds, 1 otherwise (messages on stderr).
#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

constexpr const char* kHookEnv = "PROBECAL_TEST_STOP_MID_WRITE";
constexpr int kDelayRuns = 8;

int failures = 0;

void Fail(const std::string& message) {
  std::fprintf(stderr, "FAIL: %s\n", message.c_str());
  ++failures;
}

bool ReadWhole(const std::string& path, std::string* content) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  *content = buffer.str();
  return true;
}

bool Exists(const std::string& path) {
  struct stat st;
  return ::lstat(path.c_str(), &st) == 0;
}

std::set<std::string> Entries(const std::string& dir) {
  std::set<std::string> names;
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return names;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name != "." && name != "..") names.insert(name);
  }
  ::closedir(d);
  return names;
}

struct Options {
  std::string mode;
  std::string target;
  bool has_previous = false;
  std::string previous;
  std::vector<std::string> allowed_leftovers;
  std::string hook;
  std::vector<std::string> unchanged;
  std::vector<std::string> command;
};

std::string DirOf(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string BaseOf(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Puts the target in its previous state; returns the directory's entries.
std::set<std::string> Prepare(const Options& o) {
  if (o.has_previous) {
    std::ofstream out(o.target, std::ios::binary | std::ios::trunc);
    out << o.previous;
  } else {
    std::remove(o.target.c_str());
  }
  return Entries(DirOf(o.target));
}

pid_t Start(const Options& o, bool with_hook) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (with_hook) {
      ::setenv(kHookEnv, o.hook.c_str(), 1);
    } else {
      ::unsetenv(kHookEnv);
    }
    std::vector<char*> argv;
    for (const std::string& a : o.command) {
      argv.push_back(const_cast<char*>(a.c_str()));
    }
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::perror("execv");
    ::_exit(127);
  }
  return pid;
}

// Waits for the child to stop (true) or end (false, `status` its status).
bool WaitForStop(pid_t pid, int* status) {
  while (::waitpid(pid, status, WUNTRACED) < 0) {
    if (errno != EINTR) return false;
  }
  return WIFSTOPPED(*status);
}

void KillAndReap(pid_t pid) {
  ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

// The target is its previous version (or absent) or, if `reference` is not
// null, the reference; no new entry beyond the allowed leftovers.
void Check(const Options& o, const std::set<std::string>& before,
           const std::string* reference, const std::string& when) {
  std::string content;
  const bool exists = ReadWhole(o.target, &content);
  const bool is_previous =
      o.has_previous ? (exists && content == o.previous) : !Exists(o.target);
  const bool is_reference =
      reference != nullptr && exists && content == *reference;
  if (!is_previous && !is_reference) {
    Fail(when + ": '" + o.target + "' is " +
         (exists ? "neither its previous version nor complete (" +
                       std::to_string(content.size()) + " bytes)"
                 : "missing"));
  }
  for (const std::string& name : Entries(DirOf(o.target))) {
    if (before.count(name) != 0 || name == BaseOf(o.target)) continue;
    bool allowed = false;
    for (const std::string& prefix : o.allowed_leftovers) {
      allowed |= name.rfind(prefix, 0) == 0;
    }
    if (allowed) {
      std::fprintf(stderr, "%s: allowed leftover '%s' (removed)\n",
                   when.c_str(), name.c_str());
    } else {
      Fail(when + ": leftover '" + name + "' in " + DirOf(o.target));
    }
    std::remove((DirOf(o.target) + "/" + name).c_str());
  }
}

// Runs the command without the hook to its end; its output is the reference.
bool Reference(const Options& o, std::string* reference, double* seconds) {
  Prepare(o);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = Start(o, false);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  *seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    Fail("the command without the hook did not exit 0");
    return false;
  }
  if (!ReadWhole(o.target, reference)) {
    Fail("the command without the hook did not write '" + o.target + "'");
    return false;
  }
  return true;
}

// Content of each --unchanged file ("\1absent" if there is none).
std::vector<std::string> Snapshot(const Options& o) {
  std::vector<std::string> contents;
  for (const std::string& path : o.unchanged) {
    std::string content;
    contents.push_back(ReadWhole(path, &content) ? content : "\1absent");
  }
  return contents;
}

void RunStopped(const Options& o, int stops_before_kill) {
  const std::set<std::string> before = Prepare(o);
  const std::vector<std::string> unchanged = Snapshot(o);
  const pid_t pid = Start(o, true);
  int status = 0;
  for (int stop = 1; stop <= stops_before_kill; ++stop) {
    if (!WaitForStop(pid, &status)) {
      Fail("the command ended (status " + std::to_string(status) +
           ") before stop " + std::to_string(stop) + ": it did not write '" +
           o.target + "' through WriteFileAtomically, or failed");
      return;
    }
    if (stop < stops_before_kill) ::kill(pid, SIGCONT);
  }
  Check(o, before, nullptr, "stopped at " + o.mode);
  KillAndReap(pid);
  Check(o, before, nullptr, "killed at " + o.mode);
  if (Snapshot(o) != unchanged) {
    Fail("killed at " + o.mode + ": another output of the command changed");
  }
}

void RunComplete(const Options& o) {
  std::string reference;
  double seconds = 0.0;
  if (!Reference(o, &reference, &seconds)) return;
  const std::set<std::string> before = Prepare(o);
  const pid_t pid = Start(o, true);
  int status = 0;
  for (int stop = 1; stop <= 2; ++stop) {
    if (!WaitForStop(pid, &status)) {
      Fail("the command ended before stop " + std::to_string(stop));
      return;
    }
    ::kill(pid, SIGCONT);
  }
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    Fail("the continued command did not exit 0");
  }
  std::string content;
  if (!ReadWhole(o.target, &content) || content != reference) {
    Fail("after the stops '" + o.target + "' differs from the reference");
  }
  Check(o, before, &reference, "completed");
}

void RunDelays(const Options& o) {
  std::string reference;
  double seconds = 0.0;
  if (!Reference(o, &reference, &seconds)) return;
  std::fprintf(stderr, "reference run: %.3f s, %zu bytes\n", seconds,
               reference.size());
  for (int k = 0; k < kDelayRuns; ++k) {
    const std::set<std::string> before = Prepare(o);
    const pid_t pid = Start(o, false);
    std::this_thread::sleep_for(
        std::chrono::duration<double>(seconds * k / kDelayRuns));
    KillAndReap(pid);
    std::string content;
    const bool complete = ReadWhole(o.target, &content) && content == reference;
    std::fprintf(stderr, "killed after %.3f s: target %s\n",
                 seconds * k / kDelayRuns,
                 complete ? "complete" : "previous (or checked below)");
    Check(o, before, &reference, "killed after " + std::to_string(k) + "/8");
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  int i = 1;
  if (argc < 5) {
    std::fprintf(stderr,
                 "usage: interrupt_write mid|synced|complete|delays TARGET "
                 "[--previous TEXT] [--allow-leftover PREFIX] [--hook "
                 "PATTERN] -- PROGRAM ARGS...\n");
    return 2;
  }
  o.mode = argv[i++];
  o.target = argv[i++];
  for (; i < argc && std::strcmp(argv[i], "--") != 0; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) break;
    if (flag == "--previous") {
      o.has_previous = true;
      o.previous = argv[++i];
    } else if (flag == "--allow-leftover") {
      o.allowed_leftovers.push_back(argv[++i]);
    } else if (flag == "--hook") {
      o.hook = argv[++i];
    } else if (flag == "--unchanged") {
      o.unchanged.push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "unknown option '%s'\n", flag.c_str());
      return 2;
    }
  }
  for (++i; i < argc; ++i) o.command.push_back(argv[i]);
  if (o.command.empty()) {
    std::fprintf(stderr, "no command after --\n");
    return 2;
  }
  if (o.hook.empty()) o.hook = BaseOf(o.target);
  ::mkdir(DirOf(o.target).c_str(), 0755);  // EEXIST is fine
  if (o.mode == "mid") {
    RunStopped(o, 1);
  } else if (o.mode == "synced") {
    RunStopped(o, 2);
  } else if (o.mode == "complete") {
    RunComplete(o);
  } else if (o.mode == "delays") {
    RunDelays(o);
  } else {
    std::fprintf(stderr, "unknown mode '%s'\n", o.mode.c_str());
    return 2;
  }
  if (failures == 0)
    std::fprintf(stderr, "%s: all checks hold\n", o.mode.c_str());
  return failures == 0 ? 0 : 1;
}
