#include "experiments/robot_demo.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "core/dataset_io.h"
#include "experiments/plot_script.h"

namespace assistopt::experiments {
namespace {

TEST(RunDemo, WritesALoadableEpisodeMetricsAndFigures) {
  DemoOptions o;
  o.phase = robot::WashPhase::kScrub;
  o.object = "rice_bowl";
  o.steps = 12;
  o.seed = 4;
  const DemoResult r = RunDemo(o);
  const std::string dir = ::testing::TempDir() + "/robot_demo_test";
  std::filesystem::remove_all(dir);
  WriteDemo(r, dir, "{\"seed\": 4}");
  const core::Dataset ds = core::LoadDataset(dir + "/dataset");
  ASSERT_EQ(ds.episodes.size(), 1u);
  EXPECT_EQ(ds.episodes[0].length(), 12);
  EXPECT_EQ(ds.episodes[0].task, "scrub");
  EXPECT_EQ(ds.episodes[0].object, "rice_bowl");
  EXPECT_EQ(ds.layout, core::Layout::Washing());
  for (const char* f : {"metrics.json", "assistance.csv", "frames.png"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  // plots/demo_efforts.py draws it from dataset/ and metrics.json (python3-matplotlib).
  if (PlotScriptsCanRun()) EXPECT_TRUE(std::filesystem::exists(dir + "/efforts.png"));
  // A prepared phase folder is refused, and its dataset kept (hostile input, 2026-12-24).
  std::filesystem::create_directories(dir + "/models");
  EXPECT_THROW(WriteDemo(r, dir, "{}"), std::invalid_argument);
  EXPECT_EQ(core::LoadDataset(dir + "/dataset").episodes.size(), 1u);
  o.object = "teapot";
  try {
    RunDemo(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'teapot'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace assistopt::experiments
