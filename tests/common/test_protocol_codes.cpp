// The error codes of the worker protocol: names are stable (they are in stored attempts and in
// API answers), every code round-trips, retry and exit status follow what each code means.
#include <gtest/gtest.h>

#include "common/protocol.h"

using namespace talus::protocol;

TEST(Protocol, CodeNamesAreStableAndRoundTrip) {
  const std::pair<ErrorCode, const char*> names[] = {
      {ErrorCode::invalid_scene, "invalid_scene"}, {ErrorCode::unstable, "unstable"},
      {ErrorCode::outside_validity, "outside_validity"},
      {ErrorCode::invalid_message, "invalid_message"}, {ErrorCode::cancelled, "cancelled"},
      {ErrorCode::internal, "internal"}, {ErrorCode::worker_crashed, "worker_crashed"},
      {ErrorCode::timeout, "timeout"}};
  for (const auto& [code, text] : names) {
    EXPECT_STREQ(name(code), text);
    EXPECT_EQ(parse_error_code(text), code);
  }
  EXPECT_FALSE(parse_error_code("Unstable").has_value());
  EXPECT_FALSE(parse_error_code("").has_value());
}

TEST(Protocol, OnlyTransientFailuresAreRetried) {
  // Rerunning the same scene on the same engine gives the same refusal or the same instability.
  EXPECT_FALSE(retryable(ErrorCode::invalid_scene));
  EXPECT_FALSE(retryable(ErrorCode::unstable));
  EXPECT_FALSE(retryable(ErrorCode::outside_validity));  // the model's limit, not a fluke
  EXPECT_FALSE(retryable(ErrorCode::invalid_message));
  EXPECT_FALSE(retryable(ErrorCode::cancelled));
  // A crash, a hang or an unexpected engine error may not come back.
  EXPECT_TRUE(retryable(ErrorCode::internal));
  EXPECT_TRUE(retryable(ErrorCode::worker_crashed));
  EXPECT_TRUE(retryable(ErrorCode::timeout));
}

TEST(Protocol, ExitStatusesOfTalusEngineRun) {
  EXPECT_EQ(exit_status(ErrorCode::invalid_scene), 2);
  EXPECT_EQ(exit_status(ErrorCode::unstable), 3);
  EXPECT_EQ(exit_status(ErrorCode::outside_validity), 4);
  EXPECT_EQ(exit_status(ErrorCode::cancelled), 130);  // 128 + SIGINT, as a shell reports it
  EXPECT_EQ(exit_status(ErrorCode::internal), 1);
}
