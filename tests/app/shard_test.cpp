// Shard resolution: --shard i/N, and the environments of Slurm arrays, Kubernetes Indexed Jobs,
// Open MPI and srun, against the variables' documented meaning (notes: sbatch, Kubernetes
// "Indexed Job", mpirun(1)).

#include "vbc/app/loop/shard.hpp"

#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../support/env_lookup.hpp"

namespace vbc::app {
namespace {

using ::testing::HasSubstr;

using test::env_of;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Shard, ParsesIndexOfCount) {
  const Shard s = parse_shard("2/5");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 5);
  EXPECT_EQ(s.str(), "2/5");
  EXPECT_FALSE(s.whole());
}

TEST(Shard, RejectsMalformedText) {
  EXPECT_THAT(error_of([] { parse_shard("3"); }), HasSubstr("the form i/N"));
  EXPECT_THAT(error_of([] { parse_shard("2/2"); }), HasSubstr("0 <= index < count"));
  EXPECT_THAT(error_of([] { parse_shard("-1/2"); }), HasSubstr("a non-negative integer"));
  EXPECT_THAT(error_of([] { parse_shard("0/0"); }), HasSubstr("0 <= index < count"));
  EXPECT_THAT(error_of([] { parse_shard("a/2"); }), HasSubstr("a non-negative integer"));
}

TEST(Shard, EveryEpisodeBelongsToExactlyOneShard) {
  for (int count = 1; count <= 4; ++count) {
    for (std::size_t k = 0; k < 20; ++k) {
      int owners = 0;
      for (int i = 0; i < count; ++i) owners += Shard{i, count}.owns(k) ? 1 : 0;
      EXPECT_EQ(owners, 1) << "episode " << k << " of " << count << " shards";
    }
  }
}

TEST(Shard, DefaultIsTheWholeRun) {
  const Shard s = shard_from_environment(env_of({}));
  EXPECT_TRUE(s.whole());
  EXPECT_EQ(s.index, 0);
}

TEST(Shard, SlurmArrayWithMinimumAndStep) {
  // sbatch --array=10-16:3 runs task ids 10, 13, 16: the second is shard 1 of 3.
  const Shard s = shard_from_environment(env_of({{"SLURM_ARRAY_TASK_ID", "13"},
                                                 {"SLURM_ARRAY_TASK_COUNT", "3"},
                                                 {"SLURM_ARRAY_TASK_MIN", "10"},
                                                 {"SLURM_ARRAY_TASK_STEP", "3"}}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_EQ(s.source, "slurm-array");
  EXPECT_THAT(error_of([] {
                shard_from_environment(env_of({{"SLURM_ARRAY_TASK_ID", "11"},
                                               {"SLURM_ARRAY_TASK_COUNT", "3"},
                                               {"SLURM_ARRAY_TASK_MIN", "10"},
                                               {"SLURM_ARRAY_TASK_STEP", "3"}}));
              }),
              HasSubstr("give --shard i/N"));
}

TEST(Shard, KubernetesIndexedJobNeedsTheCount) {
  const Shard s = shard_from_environment(env_of({{"JOB_COMPLETION_INDEX", "4"}, {"VBC_SHARD_COUNT", "8"}}));
  EXPECT_EQ(s.index, 4);
  EXPECT_EQ(s.count, 8);
  EXPECT_EQ(s.source, "kubernetes");
  EXPECT_THAT(error_of([] { shard_from_environment(env_of({{"JOB_COMPLETION_INDEX", "4"}})); }),
              HasSubstr("VBC_SHARD_COUNT"));
}

TEST(Shard, OpenMpiRankAndSize) {
  const Shard s = shard_from_environment(env_of({{"OMPI_COMM_WORLD_RANK", "1"}, {"OMPI_COMM_WORLD_SIZE", "2"}}));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 2);
  EXPECT_EQ(s.source, "mpi");
}

TEST(Shard, SlurmArrayWinsOverMpiAndSrun) {
  const Shard s = shard_from_environment(env_of({{"SLURM_ARRAY_TASK_ID", "0"},
                                                 {"SLURM_ARRAY_TASK_COUNT", "2"},
                                                 {"OMPI_COMM_WORLD_RANK", "1"},
                                                 {"OMPI_COMM_WORLD_SIZE", "4"},
                                                 {"SLURM_PROCID", "3"},
                                                 {"SLURM_NTASKS", "4"}}));
  EXPECT_EQ(s.str(), "0/2");
  const Shard t = shard_from_environment(env_of({{"SLURM_PROCID", "3"}, {"SLURM_NTASKS", "4"}}));
  EXPECT_EQ(t.str(), "3/4");
  EXPECT_EQ(t.source, "slurm-tasks");
}

TEST(Shard, InconsistentEnvironmentIsAnError) {
  EXPECT_THAT(error_of([] {
                shard_from_environment(env_of({{"OMPI_COMM_WORLD_RANK", "2"}, {"OMPI_COMM_WORLD_SIZE", "2"}}));
              }),
              HasSubstr("0 <= index < count"));
  EXPECT_THAT(error_of([] { shard_from_environment(env_of({{"OMPI_COMM_WORLD_RANK", "0"}})); }),
              HasSubstr("OMPI_COMM_WORLD_SIZE"));
}

}  // namespace
}  // namespace vbc::app
