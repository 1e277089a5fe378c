// The path of a store file in an empty directory of its own, per name and process (the unit
// tests that open a Store directly).
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

namespace talus::test {

inline std::string fresh_db(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(::testing::TempDir()) / ("talus-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return (dir / "talus.db").string();
}

}  // namespace talus::test
