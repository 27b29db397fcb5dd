#include "core/layout.h"

#include <gtest/gtest.h>

#include "core/episode.h"

namespace assistopt::core {
namespace {

TEST(Layout, ToyHasSevenDimsInOrder) {
  const Layout layout = Layout::Toy2d();
  EXPECT_EQ(layout.dim(), 7);
  EXPECT_EQ(layout.s_dim(), 4);
  EXPECT_EQ(layout.u().begin, 4);
  EXPECT_EQ(layout.u_dim(), 2);
  EXPECT_EQ(layout.p_index(), 6);
  EXPECT_EQ(layout.IndexOf("obstacle_y"), 3);
}

TEST(Layout, WashingHasThirtyNineDimsAsInThePaper) {
  const Layout layout = Layout::Washing();
  EXPECT_EQ(layout.dim(), 39);
  EXPECT_EQ(layout.s_robot().size, 14);
  EXPECT_EQ(layout.s_obj().size, 10);
  EXPECT_EQ(layout.u_dim(), 14);
}

TEST(Layout, RejectsRepeatedAndEmptyNames) {
  EXPECT_THROW(Layout({"a"}, {"a"}, {"u"}), std::invalid_argument);
  EXPECT_THROW(Layout({""}, {}, {"u"}), std::invalid_argument);
  EXPECT_THROW(Layout({"a"}, {}, {}), std::invalid_argument);
}

TEST(Dataset, ValidateNamesTheBadValue) {
  Dataset d{Layout::Toy2d(), {}};
  Episode e;
  e.x = StepMatrix::Zero(3, 7);
  e.x(2, 6) = 1.5;
  d.episodes.push_back(e);
  try {
    d.Validate();
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("step 2 column 'p'"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace assistopt::core
