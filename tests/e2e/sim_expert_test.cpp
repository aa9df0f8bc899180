// End-to-end test of the expert's visual servo on a full sort3 episode: an approach that
// starts from the side of the object must end above it. With the IBVS interaction matrix at the
// current features alone, the approach to the blue can of seed 7502 stopped in a local minimum
// of the four corners' servo (features matched to 1e-5, the gripper 21 degrees off the
// vertical), timed out three times and the can and the pen were left on the table. The
// expectation is the ground truth of the episode: every object in the bin of its class.

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../support/run_command.hpp"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test::run_command;
using test::vbc;

TEST(SimExpertCli, AnApproachFromTheSideDoesNotStopInAnIbvsLocalMinimum) {
  const fs::path out = fs::temp_directory_path() / ("vbc_sim_expert_" + std::to_string(::getpid()) + ".json");
  const auto r = run_command(vbc() + " sim --policy expert --seed 7502 --episodes 1 --json " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const json report = json::parse(std::ifstream(out));
  fs::remove(out);
  const json& episode = report["episodes_detail"][0];
  EXPECT_FALSE(episode["timed_out"].get<bool>());
  for (const json& p : episode["placed"]) EXPECT_TRUE(p["correct"].get<bool>()) << p.dump();
}

}  // namespace
}  // namespace vbc
