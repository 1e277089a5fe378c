// A worker child process and its pipes, with /bin/sh standing in for talus-engine: lines both
// ways, the read timeout and its wake-up, how a child ended (exit status, signal, failed exec),
// stderr to the log file, and a child found dead while idle.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "worker_process.h"

using namespace talus::orch;
using Read = WorkerProcess::Read;
namespace fs = std::filesystem;

namespace {

constexpr double kPatience = 30;  // [s] upper bound of every wait below (they end on a condition)

std::vector<std::string> sh(const std::string& script) { return {"/bin/sh", "-c", script}; }

// Reads until the child closes its stdout.
void read_to_eof(WorkerProcess& p, const WakePipe& wake) {
  std::string line;
  while (p.read_line(kPatience, line, wake) == Read::line) {
  }
}

}  // namespace

TEST(WorkerProcess, ExchangesLines) {
  WorkerProcess p;
  WakePipe wake;
  ASSERT_TRUE(p.spawn(sh("read a; echo \"got $a\"; read b; echo \"got $b\""), ""));
  EXPECT_TRUE(p.running());
  EXPECT_GT(p.pid(), 0);
  std::string line;
  ASSERT_TRUE(p.send("one"));
  ASSERT_EQ(p.read_line(kPatience, line, wake), Read::line);
  EXPECT_EQ(line, "got one");
  ASSERT_TRUE(p.send("two"));
  ASSERT_EQ(p.read_line(kPatience, line, wake), Read::line);
  EXPECT_EQ(line, "got two");
  EXPECT_EQ(p.read_line(kPatience, line, wake), Read::eof);
  EXPECT_EQ(p.reap(false, kPatience), "exited with status 0");
  EXPECT_FALSE(p.running());
  EXPECT_EQ(p.reap(false, kPatience), "not running");
}

TEST(WorkerProcess, SeveralLinesInOneReadComeOneByOne) {
  WorkerProcess p;
  WakePipe wake;
  ASSERT_TRUE(p.spawn(sh("printf 'a\\nb\\nc\\n'"), ""));
  std::string line;
  for (const char* want : {"a", "b", "c"}) {
    ASSERT_EQ(p.read_line(kPatience, line, wake), Read::line);
    EXPECT_EQ(line, want);
  }
  EXPECT_EQ(p.read_line(kPatience, line, wake), Read::eof);
  p.reap(false, kPatience);
}

TEST(WorkerProcess, TellsHowTheChildEnded) {
  WakePipe wake;
  {
    WorkerProcess p;
    ASSERT_TRUE(p.spawn(sh("exit 3"), ""));
    read_to_eof(p, wake);
    EXPECT_EQ(p.reap(false, kPatience), "exited with status 3");
  }
  {
    WorkerProcess p;
    ASSERT_TRUE(p.spawn({"/nonexistent/talus-engine", "worker"}, ""));
    read_to_eof(p, wake);
    EXPECT_EQ(p.reap(false, kPatience), "exited with status 127");  // exec failed
  }
  {
    WorkerProcess p;
    ASSERT_TRUE(p.spawn(sh("exec sleep 600"), ""));
    EXPECT_NE(p.reap(true, kPatience).find("killed by signal 9"), std::string::npos);
  }
}

TEST(WorkerProcess, ReadTimesOutAndAPokeEndsTheWait) {
  WorkerProcess p;
  WakePipe wake;
  ASSERT_TRUE(p.spawn(sh("exec sleep 600"), ""));
  std::string line;
  EXPECT_EQ(p.read_line(0.05, line, wake), Read::timeout);
  std::thread poker([&] { wake.poke(); });
  EXPECT_EQ(p.read_line(kPatience, line, wake), Read::woken);  // long before kPatience
  poker.join();
  wake.poke();
  wake.poke();
  wake.drain();  // forgotten: the next read waits again
  EXPECT_EQ(p.read_line(0.05, line, wake), Read::timeout);
  p.reap(true, kPatience);
}

TEST(WorkerProcess, StderrGoesToTheLogFile) {
  const fs::path log = fs::path(::testing::TempDir()) / ("talus-wp-" + std::to_string(::getpid()) + ".log");
  fs::remove(log);
  WorkerProcess p;
  WakePipe wake;
  ASSERT_TRUE(p.spawn(sh("echo 'to the log' >&2; echo 'to the daemon'"), log.string()));
  std::string line;
  ASSERT_EQ(p.read_line(kPatience, line, wake), Read::line);
  EXPECT_EQ(line, "to the daemon");
  read_to_eof(p, wake);
  p.reap(false, kPatience);
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "to the log\n");
  fs::remove(log);
}

TEST(WorkerProcess, AChildThatEndedWhileIdleIsSeenAndReaped) {
  WorkerProcess alive, gone;
  WakePipe wake;
  ASSERT_TRUE(alive.spawn(sh("exec sleep 600"), ""));
  ASSERT_TRUE(gone.spawn(sh("exit 5"), ""));
  std::string line;
  EXPECT_EQ(gone.read_line(kPatience, line, wake), Read::eof);  // its stdout closed: it is ending
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kPatience);
  while (!gone.exited() && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
  EXPECT_FALSE(gone.running());
  EXPECT_EQ(gone.reap(false, kPatience), "exited with status 5");
  EXPECT_FALSE(alive.exited());
  EXPECT_TRUE(alive.running());
  EXPECT_NE(alive.reap(true, kPatience).find("signal 9"), std::string::npos);
}
