// Rank resolution of data-parallel vbc train from the launchers' environments, against the
// variables' documented meaning (torchrun's run.py and static rendezvous, mpirun(1), srun(1)).
#include "vbc/app/loop/train_ranks.hpp"

#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../support/env_lookup.hpp"

namespace vbc::app {
namespace {

using ::testing::HasSubstr;

using test::env_of;

TEST(TrainRanks, NothingSetIsOneProcess) {
  const auto p = train_ranks_from_environment(env_of({}));
  EXPECT_EQ(p.rank, 0);
  EXPECT_EQ(p.world_size, 1);
  EXPECT_EQ(p.master_addr, "127.0.0.1");
  EXPECT_EQ(p.master_port, 29500);
  EXPECT_FALSE(p.agent_store);
}

TEST(TrainRanks, Torchrun) {
  const auto p = train_ranks_from_environment(env_of({{"RANK", "3"}, {"WORLD_SIZE", "4"}, {"LOCAL_WORLD_SIZE", "2"},
                                                      {"MASTER_ADDR", "node7"}, {"MASTER_PORT", "29400"}}));
  EXPECT_EQ(p.rank, 3);
  EXPECT_EQ(p.world_size, 4);
  EXPECT_EQ(p.local_world_size, 2);
  EXPECT_EQ(p.master_addr, "node7");
  EXPECT_EQ(p.master_port, 29400);
  EXPECT_FALSE(p.agent_store);
  EXPECT_EQ(p.store_prefix, "vbc");
}

// torchrun's default static rendezvous: the agent hosts the store under a per-attempt prefix.
TEST(TrainRanks, TorchrunAgentStore) {
  const auto p = train_ranks_from_environment(env_of({{"RANK", "0"}, {"WORLD_SIZE", "2"},
                                                      {"TORCHELASTIC_USE_AGENT_STORE", "True"},
                                                      {"TORCHELASTIC_RESTART_COUNT", "1"}}));
  EXPECT_TRUE(p.agent_store);
  EXPECT_EQ(p.store_prefix, "/worker/attempt_1");
}

TEST(TrainRanks, OpenMpiAndSrun) {
  auto p = train_ranks_from_environment(env_of({{"OMPI_COMM_WORLD_RANK", "1"}, {"OMPI_COMM_WORLD_SIZE", "2"},
                                                {"OMPI_COMM_WORLD_LOCAL_SIZE", "2"}}));
  EXPECT_EQ(p.rank, 1);
  EXPECT_EQ(p.world_size, 2);
  EXPECT_EQ(p.local_world_size, 2);
  p = train_ranks_from_environment(env_of({{"SLURM_PROCID", "5"}, {"SLURM_NTASKS", "8"}, {"MASTER_ADDR", "n01"}}));
  EXPECT_EQ(p.rank, 5);
  EXPECT_EQ(p.world_size, 8);
  EXPECT_EQ(p.master_addr, "n01");
}

// A Slurm array task is a job of its own, not a rank of one training.
TEST(TrainRanks, JobArraysAreNotRanks) {
  const auto p = train_ranks_from_environment(env_of({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
  EXPECT_EQ(p.world_size, 1);
}

TEST(TrainRanks, BadVariablesAreNamed) {
  auto error_of = [](std::map<std::string, std::string> vars) {
    try {
      train_ranks_from_environment(env_of(std::move(vars)));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_THAT(error_of({{"RANK", "0"}}), HasSubstr("RANK and WORLD_SIZE"));
  EXPECT_THAT(error_of({{"RANK", "2"}, {"WORLD_SIZE", "2"}}), HasSubstr("0 <= rank < world size"));
  EXPECT_THAT(error_of({{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_PORT", "x"}}), HasSubstr("MASTER_PORT = 'x'"));
}

}  // namespace
}  // namespace vbc::app
