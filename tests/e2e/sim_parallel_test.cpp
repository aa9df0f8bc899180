// End-to-end test of repeatable, parallel and sharded evaluation (`vbc sim --jobs`, `--shard`,
// `vbc sim merge`): an episode's record is a function of (scenario, seed, policy) alone, so one
// process, two worker processes, and two shards merged must give the same report, and a seed
// run alone the same record as inside a batch. Short sort3 episodes of the scripted policy
// (physics only) and of the expert (rendering, tag detection, visual servo).

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "../support/run_command.hpp"
#include "../support/short_scenario.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using nlohmann::json;
using test::run_command;
using test::vbc;

class SimParallelCli : public ::testing::TestWithParam<const char*> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vbc_sim_parallel_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // sort3 cut to 3 simulated seconds: the expert is past approach, into pre_grasp.
    test::write_short_sort3(dir_ / "short.yaml", 3.0);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `vbc sim` with `extra` arguments into dir_/<name>.json and returns the report.
  json sim(const std::string& name, const std::string& extra, const std::string& env = "") const {
    const fs::path out = dir_ / (name + ".json");
    const auto r = run_command(env + " " + vbc() + " sim --scenario " + (dir_ / "short.yaml").string() +
                               " --policy " + GetParam() + " " + extra + " --json " + out.string());
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;  // 3: some episode failed
    return json::parse(std::ifstream(out));
  }

  fs::path dir_;
};

json without_timing(json report) {
  report.erase("timing");
  return report;
}

TEST_P(SimParallelCli, JobsShardsAndMergeGiveTheSingleProcessReport) {
  const json one = sim("one", "--seed 5 --episodes 3 --jobs 1");
  ASSERT_EQ(one["episodes"], 3);
  ASSERT_EQ(one["episodes_detail"].size(), 3u);
  EXPECT_GT(one["episodes_detail"][0]["integrator_steps"].get<long>(), 0);

  const json two = sim("two", "--seed 5 --episodes 3 --jobs 2");
  EXPECT_EQ(two["timing"]["jobs"], 2);
  EXPECT_EQ(without_timing(two).dump(), without_timing(one).dump());

  // Two shards, the second from the environment of a Slurm array, merged.
  const json s0 = sim("s0", "--seed 5 --episodes 3 --jobs 1 --shard 0/2");
  const json s1 = sim("s1", "--seed 5 --episodes 3 --jobs 1",
                      "SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=0");
  EXPECT_EQ(s0["episodes"], 2);  // ordinals 0 and 2
  EXPECT_EQ(s1["episodes"], 1);  // ordinal 1
  EXPECT_EQ(s1["episodes_detail"][0]["seed"], 6);
  const auto merged = run_command(vbc() + " sim merge " + (dir_ / "s1.json").string() + " " +
                                  (dir_ / "s0.json").string() + " --json " + (dir_ / "merged.json").string());
  ASSERT_TRUE(merged.exit_code == 0 || merged.exit_code == 3) << merged.output;
  EXPECT_EQ(without_timing(json::parse(std::ifstream(dir_ / "merged.json"))).dump(), without_timing(one).dump());

  // Seed 6 alone: the same record as the second episode of the batch.
  const json alone = sim("alone", "--seed 6 --episodes 1 --jobs 1");
  EXPECT_EQ(alone["episodes_detail"][0].dump(), one["episodes_detail"][1].dump());
}

TEST_P(SimParallelCli, MergeRefusesASeedTwice) {
  sim("a", "--seed 5 --episodes 1 --jobs 1");
  const auto r = run_command(vbc() + " sim merge " + (dir_ / "a.json").string() + " " + (dir_ / "a.json").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("episode seed 5 is in two reports"));
}

// Under mpirun, each rank takes its shard from OMPI_COMM_WORLD_RANK/SIZE and rank 0 gathers
// the parts (MPI_Gatherv) and writes the merged report: the report of one process.
TEST_P(SimParallelCli, MpirunRankZeroWritesTheSingleProcessReport) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "mpirun is not installed";
  const json one = sim("one", "--seed 5 --episodes 3 --jobs 1");
  const fs::path out = dir_ / "mpi.json";
  const auto r = run_command("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -n 2 " +
                             vbc() + " sim --scenario " + (dir_ / "short.yaml").string() + " --policy " + GetParam() +
                             " --seed 5 --episodes 3 --json " + out.string());
  if (r.output.find("built without MPI") != std::string::npos) GTEST_SKIP() << "vbc was built without MPI";
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  const json merged = json::parse(std::ifstream(out));
  EXPECT_EQ(merged["timing"]["parts"], 2);
  EXPECT_EQ(without_timing(merged).dump(), without_timing(one).dump());
}

INSTANTIATE_TEST_SUITE_P(Policies, SimParallelCli, ::testing::Values("scripted", "expert"));

}  // namespace
}  // namespace vbc
