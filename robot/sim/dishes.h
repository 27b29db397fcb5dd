// The paper's object table (section 4, "Size [mm] of objects for training and
// optimization"): 9 training and 7 test objects, each built from primitives.
// Dish frame: origin at the bounding-box centre, x along the depth (the right gripper
// holds the -x edge), y along the width, z up through the upper surface.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace assistopt::robot::sim {

enum class DishShape { kRound, kPolygon, kStar, kEllipse, kRectangle, kFork, kSpoon };

struct DishSpec {
  std::string name;      // e.g. "round_plate", "test_round_plate"
  std::string label;     // the paper's name, e.g. "Round plate"
  bool training = true;  // training (9) or test (7) set
  DishShape shape = DishShape::kRound;
  double depth = 0, width = 0, height = 0;  // m (the table's mm / 1000)
  double density = 2400;                    // kg/m^3: ceramic 2400, stainless cutlery 7800
  bool walls = false;                       // bowls and deep dishes get a ring of wall boxes
  Eigen::Vector3d color{0.92, 0.92, 0.9};   // RGB in [0, 1] for the camera
  // Slab (floor) thickness, m: the scrubbed surface is z = -height/2 + thickness().
  double thickness() const;
  double surface_z() const { return -height / 2 + thickness(); }
  // Whether (x, y) in the dish frame lies on the top outline.
  bool Inside(double x, double y) const;
  // Closed outline, n points (for drawing and the walls).
  std::vector<Eigen::Vector2d> Outline(int n = 64) const;
};

const std::vector<DishSpec>& DishTable();
// Throws std::invalid_argument listing the known names when `name` is unknown.
const DishSpec& FindDish(const std::string& name);
std::vector<std::string> DishNames(bool training, bool test);

}  // namespace assistopt::robot::sim
