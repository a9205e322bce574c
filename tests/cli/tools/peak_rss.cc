// peak_rss MAX_MIB PROGRAM [ARGS...]: runs PROGRAM, passes its output
// through, and exits with its exit code, or 125 if its peak resident memory
// (getrusage's ru_maxrss of the child) exceeded MAX_MIB mebibytes; the peak
// is printed to stderr either way. A test of bounded memory: unlike
// `ulimit -v`, it works under AddressSanitizer (which maps terabytes of
// shadow memory it never touches).
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: peak_rss MAX_MIB PROGRAM [ARGS...]\n");
    return 2;
  }
  char* end = nullptr;
  const long max_mib = std::strtol(argv[1], &end, 10);
  if (*end != '\0' || max_mib <= 0) {
    std::fprintf(stderr, "peak_rss: bad MAX_MIB '%s'\n", argv[1]);
    return 2;
  }
  const pid_t child = fork();
  if (child < 0) {
    std::fprintf(stderr, "peak_rss: fork: %s\n", std::strerror(errno));
    return 2;
  }
  if (child == 0) {
    execvp(argv[2], argv + 2);
    std::fprintf(stderr, "peak_rss: cannot run '%s': %s\n", argv[2],
                 std::strerror(errno));
    _exit(127);
  }
  int status = 0;
  struct rusage usage;
  while (wait4(child, &status, 0, &usage) < 0) {
    if (errno != EINTR) {
      std::fprintf(stderr, "peak_rss: wait4: %s\n", std::strerror(errno));
      return 2;
    }
  }
  const long peak_mib = usage.ru_maxrss / 1024;  // ru_maxrss is in KiB.
  std::fprintf(stderr, "peak_rss: %ld MiB (limit %ld MiB)\n", peak_mib,
               max_mib);
  if (peak_mib > max_mib) {
    std::fprintf(stderr, "peak_rss: '%s' used more memory than %ld MiB\n",
                 argv[2], max_mib);
    return 125;
  }
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WEXITSTATUS(status);
}
