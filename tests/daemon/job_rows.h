// A job row of campaign c1 as the store reads it (aggregation tests need no store).
#pragma once
#include <string>
#include <utility>

#include "records.h"

namespace talus::orch::test {

inline JobRow job(int case_index, int location, JobState state, nlohmann::json m = nullptr) {
  JobRow j;
  j.id = "c1-" + std::to_string(case_index) + "-" + std::to_string(location);
  j.campaign = "c1";
  j.case_index = case_index;
  j.location = location;
  j.state = state;
  j.metrics = std::move(m);
  return j;
}

}  // namespace talus::orch::test
