// The retry policy: which failures get another attempt (the protocol's retryable codes), how long
// after (1 s before the 2nd attempt, doubling, capped), and when the attempts are used up.
#include <gtest/gtest.h>

#include "retry_policy.h"

using namespace talus::orch;
using talus::protocol::ErrorCode;

TEST(RetryPolicy, TransientFailuresAreRetriedWithADoublingBackoff) {
  const RetryPolicy p{3, 1.0, 60.0};
  const auto first = p.after_failure(ErrorCode::worker_crashed, 1, "killed by signal 9");
  ASSERT_TRUE(first.delay);
  EXPECT_DOUBLE_EQ(*first.delay, 1.0);
  EXPECT_EQ(first.message, "killed by signal 9");
  const auto second = p.after_failure(ErrorCode::timeout, 2, "no progress");
  ASSERT_TRUE(second.delay);
  EXPECT_DOUBLE_EQ(*second.delay, 2.0);
  EXPECT_TRUE(p.after_failure(ErrorCode::internal, 1, "x").delay);
}

TEST(RetryPolicy, TheLastAttemptFailsForGoodAndSaysSo) {
  const RetryPolicy p{3, 1.0, 60.0};
  const auto last = p.after_failure(ErrorCode::internal, 3, "boom");
  EXPECT_FALSE(last.delay);
  EXPECT_EQ(last.message, "boom (gave up after 3 attempts)");
  EXPECT_FALSE(RetryPolicy({1, 1.0, 60.0}).after_failure(ErrorCode::timeout, 1, "t").delay);
}

TEST(RetryPolicy, RefusedScenesAndUnstableRunsFailAtOnce) {
  const RetryPolicy p{5, 1.0, 60.0};
  for (ErrorCode c : {ErrorCode::invalid_scene, ErrorCode::unstable, ErrorCode::outside_validity,
                      ErrorCode::invalid_message}) {
    const auto d = p.after_failure(c, 1, "energy grew");
    EXPECT_FALSE(d.delay) << talus::protocol::name(c);
    EXPECT_EQ(d.message, "energy grew");  // no "gave up": there was nothing to retry
  }
}

TEST(RetryPolicy, BackoffIsCapped) {
  const RetryPolicy p{10, 20.0, 60.0};
  EXPECT_DOUBLE_EQ(*p.after_failure(ErrorCode::internal, 2, "").delay, 40.0);
  EXPECT_DOUBLE_EQ(*p.after_failure(ErrorCode::internal, 3, "").delay, 60.0);  // not 80
  EXPECT_DOUBLE_EQ(*p.after_failure(ErrorCode::internal, 9, "").delay, 60.0);
}

TEST(RetryPolicy, RespawnDelayDoublesFromHalfASecondUpTo30) {
  EXPECT_DOUBLE_EQ(respawn_delay(1), 1.0);
  EXPECT_DOUBLE_EQ(respawn_delay(2), 2.0);
  EXPECT_DOUBLE_EQ(respawn_delay(5), 16.0);
  EXPECT_DOUBLE_EQ(respawn_delay(6), 30.0);
  EXPECT_DOUBLE_EQ(respawn_delay(100), 30.0);
}
