// RunChild: exit codes and logs, a program that cannot start, and no orphan
// when the parent dies.
#include "data/child_process.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "testing/scratch_dir.h"

namespace wc {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RunChild, ExitCodeAndBothStreamsInTheLog) {
  const std::string log = test::ScratchPath("log");
  std::ofstream(log) << "before\n";
  ChildResult r;
  std::string error;
  ASSERT_TRUE(RunChild({"sh", "-c", "echo out; echo err >&2; exit 3"}, log, true, &r, &error))
      << error;
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_GT(r.peak_rss_kb, 0);
  EXPECT_EQ(Slurp(log), "before\nout\nerr\n");
  ASSERT_TRUE(RunChild({"sh", "-c", "kill -TERM $$"}, log, false, &r, &error)) << error;
  EXPECT_EQ(r.exit_code, 128 + SIGTERM);
  EXPECT_EQ(Slurp(log), "");  // truncated
  EXPECT_FALSE(RunChild({"/nonexistent/prog"}, log, false, &r, &error));
  EXPECT_EQ(error, "/nonexistent/prog: cannot be started (No such file or directory)");
}

// A process running a child is killed (as `kill` or a scheduler would): the
// child must not live on.
TEST(RunChild, TheChildDiesWithItsParent) {
  const std::string pid_file = test::ScratchPath("pid");
  std::remove(pid_file.c_str());
  const pid_t parent = fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {
    ChildResult r;
    std::string error;
    RunChild({"sh", "-c", "echo $$ > " + pid_file + "; exec sleep 30"}, "/dev/null", false, &r,
             &error);
    _exit(0);
  }
  pid_t child = 0;
  for (int i = 0; i < 200 && child == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::ifstream(pid_file) >> child;
  }
  ASSERT_GT(child, 0) << "the child never started";
  kill(parent, SIGKILL);
  waitpid(parent, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 200 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    // Gone, or a zombie waiting for init to reap it.
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string pid, name, state;
    gone = !(stat >> pid >> name >> state) || state == "Z";
  }
  EXPECT_TRUE(gone) << "pid " << child << " outlived its parent";
  if (!gone) kill(child, SIGKILL);
}

}  // namespace
}  // namespace wc
