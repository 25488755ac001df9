// The file-level runs of train/runs.h and train/experiments.h that need no trained agent: the
// config a run starts from, the ASA config taken from a base, the results file, and the
// snapshot markers of a simulator state.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "justask/core/error.h"
#include "justask/core/file_util.h"
#include "justask/core/json_util.h"
#include "justask/train/question_snapshots.h"
#include "justask/train/runs.h"
#include "navgraph/sim_fixtures.h"
#include "test_util.h"

namespace justask::train {
namespace {

namespace fs = std::filesystem;

TEST(Runs, StartConfigReadsTheFileAndAResumedRunsIterations) {
  const std::string dir = justask::testing::freshDir("runs_start_config");
  std::ofstream(dir + "/c.json") << R"({"iterations": 300, "batch_size": 8})";
  TrainConfig c = startConfig(dir + "/c.json", dir + "/run", false);
  EXPECT_EQ(c.iterations, 300);
  EXPECT_EQ(c.batchSize, 8);
  EXPECT_EQ(startConfig("", dir + "/run", true).iterations, TrainConfig{}.iterations) << "no stored config yet";
  fs::create_directories(dir + "/run");
  std::ofstream(dir + "/run/config.json") << R"({"iterations": 1234, "batch_size": 16})";
  c = startConfig(dir + "/c.json", dir + "/run", true);
  EXPECT_EQ(c.iterations, 1234) << "a resumed run ends where the original was going to";
  EXPECT_EQ(c.batchSize, 8) << "only the iteration count comes from the stored run";
  EXPECT_EQ(startConfig(dir + "/c.json", dir + "/run", false).iterations, 300);
}

TEST(Runs, AsaConfigFromABaseTakesTheAsaTrainingDefaults) {
  const TrainConfig defaults;
  // A base trained before the ask imitation became the default, and one with another gap.
  for (const nlohmann::json& base :
       {nlohmann::json{{"policy", "base"}, {"ask_imitation", false}, {"batch_size", 12}, {"ask_reward", 0.2}},
        nlohmann::json{{"ask_imitation", true}, {"ask_imitation_gap", 0.3}, {"batch_size", 12}, {"ask_reward", 0.2}}}) {
    const TrainConfig c = asaConfigFromBase(base);
    EXPECT_EQ(c.policy, Policy::ASA) << base;
    EXPECT_EQ(c.askImitation, defaults.askImitation) << base;
    EXPECT_EQ(c.askImitationGap, defaults.askImitationGap) << base;
    EXPECT_EQ(c.batchSize, 12) << base;
    EXPECT_EQ(c.askReward, 0.2) << base;
  }
  EXPECT_THROW(asaConfigFromBase({{"no_such_key", 1}}), InvalidArgument);
}

TEST(Runs, ExperimentResultsCarryTheirSplitAgentsAndCommand) {
  const std::string dir = justask::testing::freshDir("runs_results");
  const std::string out = dir + "/deep/er/results.json";
  writeExperimentResults({{"experiment", "mc_sweep"}, {"rows", nlohmann::json::array()}}, out, "val.json", "a.pt,b.pt",
                         "justask experiment mc");
  const auto j = parseJson(readFile(out), out);
  EXPECT_EQ(j["experiment"], "mc_sweep");
  EXPECT_EQ(j["split"], "val.json");
  EXPECT_EQ(j["agent"], "a.pt,b.pt");
  EXPECT_EQ(j["command"], "justask experiment mc");
}

TEST(QuestionSnapshots, CandidatesAreTheNavigableLocationsAfterTheCurrentOne) {
  const auto g = navgraph::fixtures::line();
  std::vector<navgraph::NavigableLocation> nav(3);
  for (int i = 0; i < 3; ++i) nav[size_t(i)].viewpoint = &g->viewpoint(i);
  const auto c = snapshotCandidates(nav);
  ASSERT_EQ(c.size(), 2u);
  for (int k = 1; k <= 2; ++k) {
    const navgraph::Viewpoint& v = g->viewpoint(k);
    EXPECT_EQ(c[size_t(k - 1)].label, k);
    EXPECT_EQ(c[size_t(k - 1)].viewpointId, v.id);
    EXPECT_DOUBLE_EQ(c[size_t(k - 1)].position.x(), v.position.x());
    EXPECT_DOUBLE_EQ(c[size_t(k - 1)].position.y(), v.position.y());
    EXPECT_DOUBLE_EQ(c[size_t(k - 1)].position.z(), v.floorHeight());
  }
  EXPECT_TRUE(snapshotCandidates({nav[0]}).empty()) << "index 0 is where the agent stands";
}

}  // namespace
}  // namespace justask::train
