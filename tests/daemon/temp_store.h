// Scratch directories of the daemon tests, one per name and process, under gtest's TempDir():
// each is emptied when made and, once the test program has passed, removed at its exit (a
// failed run keeps them, to be looked into).
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

namespace talus::test {

class ScratchDirs {
 public:
  static ScratchDirs& instance() {
    static ScratchDirs dirs;
    return dirs;
  }
  void add(const std::filesystem::path& d) {
    const std::lock_guard lock(mutex_);
    dirs_.push_back(d);
  }
  ~ScratchDirs() {
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    std::error_code ignored;
    for (const auto& d : dirs_) std::filesystem::remove_all(d, ignored);
  }

 private:
  std::mutex mutex_;
  std::vector<std::filesystem::path> dirs_;
};

// TempDir()/<prefix>-<pid>, empty; not created when `create` is false (a daemon makes its own).
inline std::filesystem::path scratch_dir(const std::string& prefix, bool create = true) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / (prefix + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  if (create) fs::create_directories(dir);
  ScratchDirs::instance().add(dir);
  return dir;
}

// The path of a store file in an empty directory of its own (the unit tests that open a Store
// directly).
inline std::string fresh_db(const std::string& name) { return (scratch_dir("talus-" + name) / "talus.db").string(); }

}  // namespace talus::test
