#include "toy2d/figure_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace assistopt::toy2d {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Two steps: the human steers the first, the bodies touch after the second.
EpisodeResult TinyEpisode() {
  EpisodeResult e;
  e.seed = 7;
  e.reached = true;
  e.touched = true;
  e.steps = 2;
  e.agent = {{0.0, 0.0}, {2.5, 3.0}, {5.0, 6.0}};
  e.obstacle = {{64.0, 64.0}, {63.5, 64.0}, {63.0, 64.25}};
  e.u = {{25.0, 30.0}, {25.0, 30.0}};
  e.p = {1.0, 0.0};
  e.touching = {false, true};
  e.extras["p_pred"] = {0.75, NAN};
  return e;
}

TEST(FigureEpisodesCsv, WritesOneRowPerPositionWithTheStepsValues) {
  EpisodeResult plain = TinyEpisode();
  plain.extras.clear();
  const auto lines =
      Lines(FigureEpisodesCsv({{"bp_up", "BP u and p", TinyEpisode()}, {"no_bp", "No BP", plain}}));
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[0],
            "condition,label,seed,outcome,t,agent_x,agent_y,obstacle_x,obstacle_y,touching,u_x,u_y,"
            "p,p_pred");
  EXPECT_EQ(lines[1], "bp_up,BP u and p,7,reached_touched,0,0,0,64,64,0,25,30,1,0.75");
  EXPECT_EQ(lines[2], "bp_up,BP u and p,7,reached_touched,1,2.5,3,63.5,64,0,25,30,0,");
  // The last position: touching after step 1, no step of its own.
  EXPECT_EQ(lines[3], "bp_up,BP u and p,7,reached_touched,2,5,6,63,64.25,1,,,,");
  // No p_pred reported: the column stays empty.
  EXPECT_EQ(lines[4], "no_bp,No BP,7,reached_touched,0,0,0,64,64,0,25,30,1,");
}

TEST(FigureEpisodesCsv, WritesTheShortestExactNumber) {
  EpisodeResult e = TinyEpisode();
  e.agent[1] = {0.1, 1.0 / 3.0};
  const auto lines = Lines(FigureEpisodesCsv({{"bp_u", "BP u", e}}));
  EXPECT_NE(lines[2].find(",1,0.1,0.3333333333333333,"), std::string::npos) << lines[2];
}

TEST(FigureEpisodesCsv, RefusesALabelWithAComma) {
  try {
    FigureEpisodesCsv({{"bp_u", "BP u, literal", TinyEpisode()}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'BP u, literal'"), std::string::npos) << e.what();
  }
}

TEST(LearningCurvesCsv, WritesOneRowPerModelAndEpoch) {
  LearningCurve a{.collection_first_seed = 1, .training_seed = 2};
  a.history.resize(2);
  a.history[0].epoch = 1;
  a.history[0].train.total = 0.5;
  a.history[0].validation.total = 0.625;
  a.history[1].epoch = 2;
  a.history[1].train.total = 0.25;
  a.history[1].validation.total = 0.5;
  LearningCurve b{.collection_first_seed = 10001, .training_seed = 1, .has_validation = false};
  b.history = {a.history[0]};
  const auto lines = Lines(LearningCurvesCsv({a, b}));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "collection_first_seed,training_seed,epoch,train_loss,validation_loss");
  EXPECT_EQ(lines[1], "1,2,1,0.5,0.625");
  EXPECT_EQ(lines[2], "1,2,2,0.25,0.5");
  EXPECT_EQ(lines[3], "10001,1,1,0.5,");
}

}  // namespace
}  // namespace assistopt::toy2d
