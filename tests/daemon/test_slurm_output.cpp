// What squeue and sacct print, as slurm.h parses it: the formats talusd asks for (squeue
// "%i|%T|%N|%r" with --array; sacct --parsable2 JobID,State,NodeList,ExitCode), with the
// spellings Slurm uses for no node, no reason, a job step and a cancel by a user.
#include <gtest/gtest.h>

#include "slurm.h"

using namespace talus::orch;

TEST(SlurmOutput, SqueueLinesGiveEachTasksStateNodeAndReason) {
  const auto t = parse_squeue(
      "812_0|RUNNING|n1|None\n"
      "812_3|PENDING||Resources\n"
      "812_4|COMPLETING|(null)|None\n"
      "813_2|NODE_FAIL|n7|NodeDown|flaky\n"
      "garbage\n");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.at("812_0").state, "RUNNING");
  EXPECT_EQ(t.at("812_0").node, "n1");
  EXPECT_EQ(t.at("812_0").reason, "");
  EXPECT_EQ(t.at("812_3").reason, "Resources");
  EXPECT_EQ(t.at("812_4").node, "");
  EXPECT_EQ(t.at("813_2").reason, "NodeDown|flaky");  // the last field keeps what follows
}

TEST(SlurmOutput, SacctLinesGiveTheAllocationsFinalStateNotTheirSteps) {
  const auto t = parse_sacct(
      "900_1|COMPLETED|n2|0:0\n"
      "900_1.batch|FAILED|n2|1:0\n"
      "900_2|CANCELLED by 1000|n3|0:15\n"
      "900_3|PENDING|None assigned|0:0\n"
      "900_4|OUT_OF_MEMORY|n4|0:125\n");
  ASSERT_EQ(t.size(), 4u);
  EXPECT_EQ(t.at("900_1").state, "COMPLETED");
  EXPECT_EQ(t.at("900_1").reason, "exit code 0:0");
  EXPECT_EQ(t.at("900_2").state, "CANCELLED");
  EXPECT_EQ(t.at("900_2").node, "n3");
  EXPECT_EQ(t.at("900_3").node, "");
  EXPECT_FALSE(slurm_final(t.at("900_3").state));
  EXPECT_TRUE(slurm_final(t.at("900_4").state));
}
