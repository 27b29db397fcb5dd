#include "toy2d/plot.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "toy2d/control.h"

namespace assistopt::toy2d {
namespace {

namespace fs = std::filesystem;

std::string Header(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string header(8, '\0');
  in.read(header.data(), 8);
  return header;
}

bool OnlyFile(const fs::path& dir, const std::string& name) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++count;
    if (entry.path().filename() != name) return false;
  }
  return count == 1;
}

class PlotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("toy2d_plot_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

const std::string kPng("\x89PNG\r\n\x1a\n", 8);

TEST_F(PlotTest, WritesTrajectoryAndAssistanceFiguresAsPng) {
  GameConfig config;
  InitialTrajectory straight(config);
  ScriptedHuman human(config);
  std::vector<TrajectoryPanel> panels = {{"straight", RunEpisode(config, straight, 4)},
                                         {"human", RunEpisode(config, straight, 4, &human)}};
  panels[1].episode.extras["p_pred"] = std::vector<double>(panels[1].episode.steps, 0.2);
  const fs::path trajectories = dir_ / "trajectories.png", p = dir_ / "p.png";
  WriteTrajectoryFigure(trajectories.string(), config, panels);
  EXPECT_EQ(Header(trajectories), kPng);
  EXPECT_GT(fs::file_size(trajectories), 2000u);
  WriteAssistanceFigure(p.string(), panels);
  EXPECT_EQ(Header(p), kPng);
}

TEST_F(PlotTest, WritesALearningCurveAndLeavesNoTemporaryFile) {
  const fs::path path = dir_ / "curve.png";
  WriteLearningCurve(path.string(), {1.0, 0.5, 0.25}, {1.2, 0.7, 0.6});
  WriteLearningCurve(path.string(), {1.0, 0.5, 0.25, 0.2}, {});  // overwrite
  EXPECT_EQ(Header(path), kPng);
  EXPECT_TRUE(OnlyFile(dir_, "curve.png"));
}

}  // namespace
}  // namespace assistopt::toy2d
