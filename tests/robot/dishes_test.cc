#include "robot/sim/dishes.h"

#include <gtest/gtest.h>

#include "robot/sim/sim_pr2.h"

namespace assistopt::robot::sim {
namespace {

TEST(DishTable, HasThePapersNineTrainingAndSevenTestObjects) {
  EXPECT_EQ(DishNames(true, false).size(), 9u);
  EXPECT_EQ(DishNames(false, true).size(), 7u);
  const DishSpec& plate = FindDish("round_plate");
  EXPECT_DOUBLE_EQ(plate.depth, 0.245);
  EXPECT_DOUBLE_EQ(plate.height, 0.022);
  const DishSpec& rect = FindDish("rectangle_plate");
  EXPECT_DOUBLE_EQ(rect.depth, 0.115);
  EXPECT_DOUBLE_EQ(rect.width, 0.237);
  EXPECT_FALSE(rect.training);
  EXPECT_DOUBLE_EQ(FindDish("star_dish").width, 0.145);
  EXPECT_DOUBLE_EQ(FindDish("test_fork").height, 0.022);
}

TEST(DishTable, UnknownNameIsAnErrorNamingItAndTheChoices) {
  try {
    FindDish("teapot");
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'teapot'"), std::string::npos) << m;
    EXPECT_NE(m.find("round_plate"), std::string::npos) << m;
  }
}

TEST(DishTable, OutlinesStayInsideTheBoundingBox) {
  for (const DishSpec& d : DishTable()) {
    EXPECT_TRUE(d.Inside(0.3 * d.depth, 0.0) || d.shape == DishShape::kFork ||
                d.shape == DishShape::kSpoon)
        << d.name;
    EXPECT_FALSE(d.Inside(0.51 * d.depth, 0.0)) << d.name;
    EXPECT_FALSE(d.Inside(0.0, 0.51 * d.width)) << d.name;
    for (const Eigen::Vector2d& p : d.Outline(32)) {
      EXPECT_LE(std::abs(p.x()), d.depth / 2 + 1e-9) << d.name;
      EXPECT_LE(std::abs(p.y()), d.width / 2 + 1e-9) << d.name;
    }
  }
}

TEST(DishTable, EveryObjectLoadsInTheSceneAndIsHeld) {
  Pr2Model model({.torso_lift = 0.2});
  for (const DishSpec& d : DishTable()) {
    SimOptions o;
    o.object = d.name;
    o.person.enabled = false;
    o.settle_time = 0.5;
    o.box_noise_size = 0;  // the recognised size is exact only without recognition noise
    SimPr2 sim(model, o);
    EXPECT_TRUE(sim.holding()) << d.name;
    EXPECT_GT(sim.dish_mass(), 0.02) << d.name;
    EXPECT_LT(sim.dish_mass(), 1.2) << d.name;
    ObjectBox box;
    ASSERT_TRUE(sim.GetObjectBox(&box));
    EXPECT_DOUBLE_EQ(box.size.x(), d.depth);
  }
}

}  // namespace
}  // namespace assistopt::robot::sim
