#include "robot/sim/dishes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace assistopt::robot::sim {
namespace {
constexpr double kPi = 3.14159265358979323846;

DishSpec Make(std::string name, std::string label, bool training, DishShape shape, double d_mm,
              double w_mm, double h_mm) {
  DishSpec s;
  s.name = std::move(name);
  s.label = std::move(label);
  s.training = training;
  s.shape = shape;
  s.depth = d_mm / 1000;
  s.width = w_mm / 1000;
  s.height = h_mm / 1000;
  const bool cutlery = shape == DishShape::kFork || shape == DishShape::kSpoon;
  s.density = cutlery ? 7800 : 2400;
  // The star dish has no walls: walls along its outline come in to 0.5 of its radius
  // between the tips (37 mm on the paper's 150 mm dish), closer than the rigid sponge's
  // half-diagonal (54 mm), so the sponge rested on the wall tops at every scrub point
  // (10 of 10 scrubs "too hard", with or without the person). A real star dish's flared,
  // rounded rim and a compliant sponge do not have that problem; a star-shaped tray of
  // the table's height is the nearest rigid stand-in.
  s.walls = !cutlery && s.height > 0.02 && shape != DishShape::kStar;
  if (cutlery) s.color = {0.75, 0.76, 0.78};
  return s;
}

// Star: 5 points, inner radius 0.5 of the outer one.
double StarRadius(double theta) {
  const double sector = 2 * kPi / 5;
  double a = std::fmod(theta + 10 * kPi, sector) / sector;  // 0 at a tip, 0.5 between tips
  a = std::abs(a - std::round(a));                          // 0 at a tip .. 0.5
  return 1.0 - (1.0 - 0.5) * (a / 0.5);
}
}  // namespace

double DishSpec::thickness() const {
  if (shape == DishShape::kFork) return std::min(height, 0.005);
  if (shape == DishShape::kSpoon) return std::min(height, 0.004);
  return std::min(0.004, height);
}

bool DishSpec::Inside(double x, double y) const {
  const double a = depth / 2, b = width / 2;
  switch (shape) {
    case DishShape::kRound:
    case DishShape::kEllipse:
      return (x / a) * (x / a) + (y / b) * (y / b) <= 1.0;
    case DishShape::kPolygon: {  // octagon, inradius a*cos(pi/8) .. circumradius a
      const double r = a * std::cos(kPi / 8);
      for (int k = 0; k < 8; ++k) {
        const double t = kPi / 8 + k * kPi / 4;
        if (x * std::cos(t) + y * std::sin(t) * a / b > r) return false;
      }
      return true;
    }
    case DishShape::kStar: {
      const double u = x / a, v = y / b;
      return std::hypot(u, v) <= StarRadius(std::atan2(v, u));
    }
    case DishShape::kRectangle:
      return std::abs(x) <= a && std::abs(y) <= b;
    case DishShape::kFork: {
      const double handle_w = std::max(0.3 * width, 0.008) / 2;
      const double head0 = a - 0.35 * depth, tine0 = a - 0.18 * depth;
      if (x < -a || x > a) return false;
      if (x < head0) return std::abs(y) <= handle_w;
      if (x < tine0) return std::abs(y) <= b;
      if (std::abs(y) > b) return false;
      const double tine = std::fmod((y + b) / (2 * b) * 4, 1.0);  // 4 tines, 60% metal
      return tine < 0.6;
    }
    case DishShape::kSpoon: {
      const double handle_w = std::max(0.2 * width, 0.008) / 2;
      const double bowl_c = a - 0.2 * depth, bowl_a = 0.2 * depth;
      if (x < -a || x > a) return false;
      const double u = (x - bowl_c) / bowl_a, v = y / b;
      if (u * u + v * v <= 1.0) return true;
      return x < bowl_c && std::abs(y) <= handle_w;
    }
  }
  return false;
}

std::vector<Eigen::Vector2d> DishSpec::Outline(int n) const {
  // March each ray from the centre outwards until it leaves the shape (fine for
  // star-shaped outlines; cutlery gets its bounding rectangle of the handle+head).
  std::vector<Eigen::Vector2d> pts;
  const double a = depth / 2, b = width / 2;
  if (shape == DishShape::kFork || shape == DishShape::kSpoon || shape == DishShape::kRectangle) {
    pts = {{-a, -b}, {a, -b}, {a, b}, {-a, b}};
    return pts;
  }
  for (int i = 0; i < n; ++i) {
    const double t = 2 * kPi * i / n;
    const double c = std::cos(t), s = std::sin(t);
    double lo = 0, hi = std::max(a, b) * 1.01;
    for (int it = 0; it < 30; ++it) {
      const double mid = (lo + hi) / 2;
      (Inside(mid * c * 0.999, mid * s * 0.999) ? lo : hi) = mid;
    }
    pts.emplace_back(std::clamp(lo * c, -a, a), std::clamp(lo * s, -b, b));
  }
  return pts;
}

const std::vector<DishSpec>& DishTable() {
  static const std::vector<DishSpec> table = [] {
    using S = DishShape;
    std::vector<DishSpec> t = {
        Make("round_plate", "Round plate", true, S::kRound, 245, 245, 22),
        Make("polygonal_plate", "Polygonal plate", true, S::kPolygon, 205, 205, 25),
        Make("polygonal_bowl", "Polygonal bowl", true, S::kPolygon, 175, 175, 55),
        Make("black_bowl", "Black bowl", true, S::kRound, 150, 150, 52),
        Make("star_dish", "Star dish", true, S::kStar, 150, 145, 42),
        Make("ellipse_dish", "Ellipse dish", true, S::kEllipse, 215, 140, 45),
        Make("rectangle_dish", "Retangle dish", true, S::kRectangle, 210, 110, 30),
        Make("fork", "Fork", true, S::kFork, 225, 20, 5),
        Make("spoon", "Spoon", true, S::kSpoon, 170, 50, 20),
        Make("test_round_plate", "Round plate", false, S::kRound, 250, 250, 25),
        Make("flat_bowl", "Flat bowl", false, S::kRound, 200, 200, 70),
        Make("rice_bowl", "Rice bowl", false, S::kRound, 125, 125, 65),
        Make("square_plate", "Square plate", false, S::kRectangle, 115, 115, 25),
        Make("rectangle_plate", "Retangle plate", false, S::kRectangle, 115, 237, 25),
        Make("test_ellipse_dish", "Ellipse dish", false, S::kEllipse, 155, 255, 50),
        Make("test_fork", "Fork", false, S::kFork, 200, 27, 22),
    };
    t[3].color = {0.12, 0.12, 0.13};   // black bowl
    t[4].color = {0.85, 0.9, 0.95};    // star dish, pale blue
    t[11].color = {0.95, 0.93, 0.85};  // rice bowl
    return t;
  }();
  return table;
}

const DishSpec& FindDish(const std::string& name) {
  for (const DishSpec& d : DishTable()) {
    if (d.name == name) return d;
  }
  std::string known;
  for (const DishSpec& d : DishTable()) known += (known.empty() ? "" : ", ") + d.name;
  throw std::invalid_argument("unknown object '" + name + "' (known: " + known + ")");
}

std::vector<std::string> DishNames(bool training, bool test) {
  std::vector<std::string> out;
  for (const DishSpec& d : DishTable()) {
    if ((d.training && training) || (!d.training && test)) out.push_back(d.name);
  }
  return out;
}

}  // namespace assistopt::robot::sim
