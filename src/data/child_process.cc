// See child_process.h. fork + exec rather than posix_spawn: the child must set
// its parent-death signal before it runs the program.
#include "data/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace wc {

bool RunChild(const std::vector<std::string>& argv, const std::string& log, bool append_log,
              ChildResult* result, std::string* error) {
  if (argv.empty()) return (*error = "no program to run", false);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int report[2];  // the child writes its errno here when exec fails
  if (pipe2(report, O_CLOEXEC) != 0) return (*error = "pipe failed", false);
  const pid_t parent = getpid();
  const int log_flags = O_WRONLY | O_CREAT | (append_log ? O_APPEND : O_TRUNC);
  const pid_t pid = fork();
  if (pid < 0) {
    close(report[0]);
    close(report[1]);
    *error = argv[0] + ": cannot be started (fork: " + std::strerror(errno) + ")";
    return false;
  }
  if (pid == 0) {  // the child: async-signal-safe calls only
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent died before prctl
    const int in = open("/dev/null", O_RDONLY);
    const int out = open(log.c_str(), log_flags, 0644);
    if (in >= 0 && out >= 0 && dup2(in, 0) >= 0 && dup2(out, 1) >= 0 && dup2(out, 2) >= 0) {
      if (in > 2) close(in);
      if (out > 2) close(out);
      execvp(args[0], args.data());
    }
    const int e = errno;
    (void)!write(report[1], &e, sizeof e);
    _exit(127);
  }
  close(report[1]);
  int child_errno = 0;
  ssize_t n;
  while ((n = read(report[0], &child_errno, sizeof child_errno)) < 0 && errno == EINTR) {
  }
  close(report[0]);
  int status = 0;
  struct rusage usage {};
  while (wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  if (n == static_cast<ssize_t>(sizeof child_errno)) {
    *error = argv[0] + ": cannot be started (" + std::strerror(child_errno) + ")";
    return false;
  }
  result->exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result->peak_rss_kb = usage.ru_maxrss;
  return true;
}

}  // namespace wc
