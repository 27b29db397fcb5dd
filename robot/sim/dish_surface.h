// The dish's upper surface as a grid in the dish frame (cells of the top outline),
// carrying wetness (water coverage) and dirt, plus the splash counter.
//
// Water: the faucet stream is cast as rays (mj_ray in the simulator); a ray that hits
// the dish at p with surface normal n wets the cells within wet_radius of p, and a
// streak downhill along g_t = g - (g.n) n of length flow_length * |g_t| / |g|.
// Splash: each hit is turned into a droplet with velocity v_dish(p) + 0.8 v_t - 0.3 v_n + spray
// (v = stream velocity relative to the dish; t, n tangential and normal parts; spray ~
// N(0, (0.25 |v_t|)^2) per axis); it flies
// ballistically to the rim height; landing outside the basin counts as splashed.
// Coverage = wetted cells / outline cells. splash = splashed rays / rays that hit the dish.
//
// Dirt: Gaussian patches of level in [0, 1]. The sponge cleans where it presses: each
// contact step with normal force F in [force_low, force_high], sponge tilt against the
// surface normal below max_tilt and sliding speed s removes
// clean_rate * dt * min(1, s / slide_speed) of dirt in a disc of sponge_radius.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/random.h"
#include "robot/sim/dishes.h"

namespace assistopt::robot::sim {

struct SurfaceOptions {
  int grid = 48;              // cells per side over the bounding rectangle
  double wet_radius = 0.012;  // m
  double flow_length = 0.25;  // m, streak length on a vertical surface (water runs off the edge)
  int dirt_patches = 4;       // Gaussian patches per dish
  double dirt_radius_min = 0.01, dirt_radius_max = 0.025;  // m
  double force_low = 2.0;       // N, lower end of the cleaning force band
  double force_high = 15.0;     // N, upper end
  double max_tilt = 0.45;       // rad, sponge face vs surface
  double clean_rate = 1.5;      // 1/s at full sliding speed
  double slide_speed = 0.03;    // m/s
  double sponge_radius = 0.03;  // m
  bool IsValid(std::string* error) const;
};

class DishSurface {
 public:
  DishSurface(const DishSpec& dish, const SurfaceOptions& options, uint64_t seed);

  const DishSpec& dish() const { return dish_; }
  const SurfaceOptions& options() const { return options_; }
  int grid() const { return options_.grid; }
  bool InOutline(int i, int j) const { return mask_[Index(i, j)] != 0; }
  double Dirt(int i, int j) const { return dirt_[Index(i, j)]; }
  bool Wet(int i, int j) const { return wet_[Index(i, j)] != 0; }
  // Cell centre in the dish frame (x along depth, y along width).
  Eigen::Vector2d CellCenter(int i, int j) const;

  // Water hit at p (dish frame, xy) with the downhill direction in the dish plane
  // (dish-frame xy, |downhill| = |g_t| / |g| in [0, 1]).
  void Wet(const Eigen::Vector2d& p, const Eigen::Vector2d& downhill);
  void CountRay(bool hit_dish, bool splashed);
  // Sponge contact at p with normal force F, tilt (rad) and sliding speed (m/s), for dt.
  // Returns whether it cleaned (force inside the band and tilt below max_tilt).
  bool Scrub(const Eigen::Vector2d& p, double force, double tilt, double speed, double dt);

  double Coverage() const;   // in [0, 1]
  double DirtLeft() const;   // sum of dirt / initial sum, in [0, 1]
  double DirtTotal() const;  // sum of dirt levels (cells)
  // Coverage of the four quadrants (x<0/y<0, x>=0/y<0, x<0/y>=0, x>=0/y>=0).
  std::array<double, 4> QuadrantCoverage() const;
  long long rays_hit() const { return rays_hit_; }
  long long rays_splashed() const { return rays_splashed_; }
  long long rays_total() const { return rays_total_; }
  double SplashShare() const {
    return rays_hit_ ? static_cast<double>(rays_splashed_) / rays_hit_ : 0.0;
  }
  // Centroid (dish frame) of the dirtiest region (cells with dirt > 0.3); false if none.
  bool DirtCentroid(Eigen::Vector2d* centroid) const;

 private:
  int Index(int i, int j) const { return i * options_.grid + j; }
  void Disc(const Eigen::Vector2d& p, double r, std::vector<int>* cells) const;

  DishSpec dish_;
  SurfaceOptions options_;
  std::vector<uint8_t> mask_, wet_;
  std::vector<double> dirt_;
  int mask_count_ = 0;
  double dirt_initial_ = 0;
  long long rays_hit_ = 0, rays_splashed_ = 0, rays_total_ = 0;
  std::vector<int> scratch_;
};

}  // namespace assistopt::robot::sim
