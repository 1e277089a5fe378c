// `talus-engine study` end to end on the small 2D example study.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_helpers.h"

namespace fs = std::filesystem;

TEST(StudyCli, SmallExampleWritesOneRowPerVariant) {
  const fs::path dir = talus::test::fresh_dir("talus-study", "small");
  const std::string study = std::string(TALUS_SCHEMA_DIR) + "/examples/studies/study-2d-small.json";
  ASSERT_EQ(talus::test::run_engine({"study", study, "--out", (dir / "out").string(), "--cache", (dir / "cache").string()},
                                    (dir / "log").string()),
            0)
      << talus::test::read_text(dir / "log");
  std::ifstream csv(dir / "out" / "variants.csv");
  std::string line;
  int rows = -1;  // the header
  while (std::getline(csv, line)) ++rows;
  // 1 reference + 5 time_step_factor + 2 early_stop + 3 domain values.
  EXPECT_EQ(rows, 11);
  std::ifstream j(dir / "out" / "variants.json");
  const nlohmann::json report = nlohmann::json::parse(j);
  EXPECT_EQ(report["variants"].size(), 11u);
  EXPECT_TRUE(report["boundaries"]["time_step_factor"]["smallest_failing"].is_number());
  fs::remove_all(dir);
}
