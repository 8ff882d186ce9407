// An interrupted run stops at once and leaves no output file, complete or partial.
#include <dirent.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

// Files in dir whose name contains part.
int count_files(const std::string& dir, const std::string& part) {
  int n = 0;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d)) n += std::string(e->d_name).find(part) != std::string::npos;
    ::closedir(d);
  }
  return n;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(HRAD_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_status(pid_t pid, bool& exited) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  exited = WIFEXITED(status);
  return WEXITSTATUS(status);
}

// SIGINT while the finished output sits in its temporary, just before the rename: the
// temporary is removed and the target never appears.
TEST(Interrupt, SigintWhileWritingLeavesNoFile) {
  const std::string dir = ::testing::TempDir() + "/hrad_interrupt";
  ::mkdir(dir.c_str(), 0755);
  const std::string out = dir + "/result.json";
  std::remove(out.c_str());
  ::setenv("HRAD_TEST_HOLD_OUTPUT_MS", "20000", 1);
  const pid_t pid = spawn({HRAD_BINARY, "solve", "furnace", "--method", "flat", "--flat-subdiv",
                           "1", "--json", out});
  ::unsetenv("HRAD_TEST_HOLD_OUTPUT_MS");
  ASSERT_GT(pid, 0);
  bool seen = false;
  for (int k = 0; k < 1000 && !seen; ++k) {
    seen = count_files(dir, "result.json.tmp") > 0;
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(seen) << "the run never wrote its temporary";
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  bool exited = false;
  const int code = wait_status(pid, exited);
  ASSERT_TRUE(exited) << "killed by the signal instead of stopping cleanly";
  EXPECT_EQ(code, 128 + SIGINT);
  EXPECT_EQ(count_files(dir, "result.json"), 0) << "a temporary or partial output was left";
}

// SIGINT in the middle of a long solve: stops promptly, nothing written.
TEST(Interrupt, SigintDuringSolveStopsPromptly) {
  const std::string dir = ::testing::TempDir() + "/hrad_interrupt2";
  ::mkdir(dir.c_str(), 0755);
  const std::string out = dir + "/result.json";
  const pid_t pid = spawn({HRAD_BINARY, "solve", "cornell", "--method", "flat", "--flat-subdiv",
                           "20", "--json", out});
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  bool exited = false;
  const int code = wait_status(pid, exited);
  ASSERT_TRUE(exited);
  EXPECT_EQ(code, 128 + SIGINT);
  EXPECT_EQ(count_files(dir, "result.json"), 0);
}

}  // namespace
