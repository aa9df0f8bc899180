// The evaluation report as a function of its episode records: the order records arrive in and
// how they are split into parts do not change it; its counts match a hand count.

#include "vbc/app/loop/evaluation_report.hpp"

#include <cstdio>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vbc/app/loop/stage_profile.hpp"

namespace vbc::app {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;

EpisodeResult episode(std::uint64_t seed, bool success, double sim_time, long cnn) {
  EpisodeResult r;
  r.seed = seed;
  r.success = success;
  r.duration_s = sim_time - 0.5;
  r.sim_time_s = sim_time;
  r.wall_time_s = 100.0 + double(seed);  // must not reach the records
  r.integrator_steps = 1000 + long(seed);
  r.placed.push_back({"box_1", "box", success ? "bin_a" : "", success, 0.01});
  r.policy_stats = {{"learned", {{"phase_transitions", {{"cnn", cnn}, {"fallback", 1}}}}}};
  return r;
}

ReportMeta meta() {
  ReportMeta m;
  m.scenario = "sort3";
  m.policy = "learned:model";
  m.uses = {"scene camera"};
  m.policy_config = {{"learned", {{"scene_every_ticks", 3}}}};
  return m;
}

TEST(EvaluationReport, CountsAndSumsFromTheRecords) {
  std::vector<json> records = {episode_record(episode(3, true, 40.0, 7)), episode_record(episode(1, false, 60.0, 2)),
                               episode_record(episode(2, true, 41.5, 5))};
  const json r = build_report(meta(), records, json::object());
  EXPECT_EQ(r["episodes"], 3);
  EXPECT_EQ(r["successes"], 2);
  EXPECT_DOUBLE_EQ(r["success_rate"].get<double>(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r["sim_time_s"].get<double>(), 60.0 + 41.5 + 40.0);
  EXPECT_EQ(r["learned"]["phase_transitions"]["cnn"], 14);
  EXPECT_EQ(r["learned"]["phase_transitions"]["fallback"], 3);
  EXPECT_EQ(r["learned"]["scene_every_ticks"], 3);
  ASSERT_EQ(r["episodes_detail"].size(), 3u);
  EXPECT_EQ(r["episodes_detail"][0]["seed"], 1);  // sorted by seed
  EXPECT_EQ(r["episodes_detail"][2]["seed"], 3);
  EXPECT_FALSE(r["episodes_detail"][0].contains("wall_time_s"));
}

TEST(EvaluationReport, MemoryAndOpenFilesGoToTheTimingNotTheRecord) {
  EpisodeResult r = episode(4, true, 40.0, 1);
  r.resident_mib = 175.5;
  r.open_files = 9;
  EXPECT_FALSE(episode_record(r).contains("resident_mib"));
  EXPECT_FALSE(episode_record(r).contains("open_files"));
  const json t = episode_timing(r);
  EXPECT_DOUBLE_EQ(t["resident_mib"].get<double>(), 175.5);
  EXPECT_EQ(t["open_files"], 9);
}

TEST(ProcessUsage, ReadsThisProcess) {
  // A test binary holds a few MiB; the standard streams are open, and a new file adds one.
  EXPECT_GT(process_resident_mib(), 1.0);
  const int before = process_open_files();
  EXPECT_GE(before, 3);
  FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(process_open_files(), before + 1);
  std::fclose(f);
  EXPECT_EQ(process_open_files(), before);
}

TEST(EvaluationReport, PartsMergeToTheWholeInAnyOrder) {
  std::vector<json> all;
  for (std::uint64_t s = 0; s < 6; ++s) all.push_back(episode_record(episode(s, s % 3 != 0, 40.0 + 0.1 * double(s), long(s))));
  const json whole = build_report(meta(), all, json::object());
  // Shards 0/2 and 1/2, through JSON text as they come from files, merged in reverse order.
  std::vector<json> even, odd;
  for (std::size_t k = 0; k < all.size(); ++k) (k % 2 == 0 ? even : odd).push_back(all[k]);
  const json a = json::parse(build_report(meta(), even, {{"wall_time_s", 5.0}}).dump());
  const json b = json::parse(build_report(meta(), odd, {{"wall_time_s", 7.0}}).dump());
  const json merged = merge_reports({b, a}, {"b.json", "a.json"});
  EXPECT_EQ(without_timing(merged).dump(), without_timing(whole).dump());
  EXPECT_DOUBLE_EQ(merged["timing"]["wall_time_s"].get<double>(), 7.0);
}

TEST(EvaluationReport, RefusesDuplicateSeedsAndForeignParts) {
  const json a = build_report(meta(), {episode_record(episode(1, true, 40, 1))}, json::object());
  try {
    merge_reports({a, a}, {"a.json", "again.json"});
    FAIL() << "a seed in two parts was merged";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("episode seed 1 is in two reports ('again.json'"));
  }
  ReportMeta other = meta();
  other.scenario = "sort3_variant";
  const json b = build_report(other, {episode_record(episode(2, true, 40, 1))}, json::object());
  try {
    merge_reports({a, b}, {"a.json", "b.json"});
    FAIL() << "parts of two scenarios were merged";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'b.json' evaluates scenario 'sort3_variant'"));
  }
  try {
    merge_reports({json{{"foo", 1}}}, {"foo.json"});
    FAIL() << "a foreign file was merged";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("'foo.json' is not a vbc sim report"));
  }
}

TEST(EvaluationReport, AddStatsAddsNumbersAndConcatenatesArrays) {
  json a = {{"n", 2}, {"x", 0.5}, {"list", {1}}, {"inner", {{"k", 1}}}};
  add_stats(a, {{"n", 3}, {"x", 0.25}, {"list", {2, 3}}, {"inner", {{"k", 4}, {"new", 1}}}});
  EXPECT_EQ(a["n"], 5);
  EXPECT_DOUBLE_EQ(a["x"].get<double>(), 0.75);
  EXPECT_EQ(a["list"], json({1, 2, 3}));
  EXPECT_EQ(a["inner"]["k"], 5);
  EXPECT_EQ(a["inner"]["new"], 1);
}

}  // namespace
}  // namespace vbc::app
