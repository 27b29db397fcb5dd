#include "robot/sim/dish_surface.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "core/message.h"

namespace assistopt::robot::sim {

bool SurfaceOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (grid < 8 || grid > 512)
    return fail("grid = " + std::to_string(grid) + " is outside [8, 512]");
  if (!(wet_radius > 0))
    return fail("wet_radius = " + core::NumberText(wet_radius) + " must be > 0");
  if (dirt_patches < 0)
    return fail("dirt_patches = " + std::to_string(dirt_patches) + " must be >= 0");
  if (!(dirt_radius_min > 0 && dirt_radius_max >= dirt_radius_min))
    return fail("dirt radii must satisfy 0 < min <= max");
  if (!(force_low >= 0 && force_high > force_low)) {
    return fail("force band [" + core::NumberText(force_low) + ", " + core::NumberText(force_high) +
                "] N is empty");
  }
  if (!(clean_rate > 0 && slide_speed > 0 && sponge_radius > 0))
    return fail("clean_rate, slide_speed, sponge_radius must be > 0");
  return true;
}

DishSurface::DishSurface(const DishSpec& dish, const SurfaceOptions& options, uint64_t seed)
    : dish_(dish), options_(options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("SurfaceOptions: " + error);
  const int n = options_.grid;
  mask_.assign(n * n, 0);
  wet_.assign(n * n, 0);
  dirt_.assign(n * n, 0.0);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d c = CellCenter(i, j);
      if (dish_.Inside(c.x(), c.y())) {
        mask_[Index(i, j)] = 1;
        ++mask_count_;
      }
    }
  }
  core::Rng rng(seed);
  for (int k = 0; k < options_.dirt_patches; ++k) {
    // Patch centre: rejection-sample a cell inside the outline.
    Eigen::Vector2d c;
    for (int tries = 0; tries < 200; ++tries) {
      c << rng.Uniform(-dish_.depth / 2, dish_.depth / 2),
          rng.Uniform(-dish_.width / 2, dish_.width / 2);
      if (dish_.Inside(c.x(), c.y())) break;
    }
    const double r = rng.Uniform(options_.dirt_radius_min, options_.dirt_radius_max);
    const double level = rng.Uniform(0.6, 1.0);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (!mask_[Index(i, j)]) continue;
        const double d2 = (CellCenter(i, j) - c).squaredNorm();
        const double v = level * std::exp(-d2 / (2 * r * r));
        if (v > 0.05) dirt_[Index(i, j)] = std::min(1.0, dirt_[Index(i, j)] + v);
      }
    }
  }
  dirt_initial_ = DirtTotal();
}

Eigen::Vector2d DishSurface::CellCenter(int i, int j) const {
  const int n = options_.grid;
  return {(i + 0.5) / n * dish_.depth - dish_.depth / 2,
          (j + 0.5) / n * dish_.width - dish_.width / 2};
}

void DishSurface::Disc(const Eigen::Vector2d& p, double r, std::vector<int>* cells) const {
  cells->clear();
  const int n = options_.grid;
  const double cx = dish_.depth / n, cy = dish_.width / n;
  const int i0 = std::max(0, static_cast<int>(std::floor((p.x() - r + dish_.depth / 2) / cx)));
  const int i1 = std::min(n - 1, static_cast<int>(std::floor((p.x() + r + dish_.depth / 2) / cx)));
  const int j0 = std::max(0, static_cast<int>(std::floor((p.y() - r + dish_.width / 2) / cy)));
  const int j1 = std::min(n - 1, static_cast<int>(std::floor((p.y() + r + dish_.width / 2) / cy)));
  for (int i = i0; i <= i1; ++i) {
    for (int j = j0; j <= j1; ++j) {
      if (mask_[Index(i, j)] && (CellCenter(i, j) - p).squaredNorm() <= r * r)
        cells->push_back(Index(i, j));
    }
  }
}

void DishSurface::Wet(const Eigen::Vector2d& p, const Eigen::Vector2d& downhill) {
  const double len = options_.flow_length * std::min(1.0, downhill.norm());
  const Eigen::Vector2d dir =
      downhill.norm() > 1e-9 ? Eigen::Vector2d(downhill.normalized()) : Eigen::Vector2d::Zero();
  const int steps = 1 + static_cast<int>(len / (0.5 * options_.wet_radius));
  for (int s = 0; s < steps; ++s) {
    const Eigen::Vector2d q = p + dir * (len * s / std::max(1, steps - 1));
    Disc(q, s == 0 ? options_.wet_radius : 0.6 * options_.wet_radius, &scratch_);
    for (int c : scratch_) wet_[c] = 1;
  }
}

void DishSurface::CountRay(bool hit_dish, bool splashed) {
  ++rays_total_;
  if (hit_dish) ++rays_hit_;
  if (splashed) ++rays_splashed_;
}

bool DishSurface::Scrub(const Eigen::Vector2d& p, double force, double tilt, double speed,
                        double dt) {
  if (force < options_.force_low || force > options_.force_high || tilt > options_.max_tilt)
    return false;
  const double amount = options_.clean_rate * dt * std::min(1.0, speed / options_.slide_speed);
  Disc(p, options_.sponge_radius, &scratch_);
  for (int c : scratch_) dirt_[c] = std::max(0.0, dirt_[c] - amount);
  return true;
}

double DishSurface::Coverage() const {
  int wet = 0;
  for (size_t c = 0; c < mask_.size(); ++c) wet += mask_[c] && wet_[c];
  return mask_count_ ? static_cast<double>(wet) / mask_count_ : 0.0;
}

double DishSurface::DirtTotal() const {
  double s = 0;
  for (double d : dirt_) s += d;
  return s;
}

double DishSurface::DirtLeft() const {
  return dirt_initial_ > 0 ? DirtTotal() / dirt_initial_ : 0.0;
}

std::array<double, 4> DishSurface::QuadrantCoverage() const {
  std::array<int, 4> wet{}, all{};
  const int n = options_.grid;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (!mask_[Index(i, j)]) continue;
      const int q = (i >= n / 2 ? 1 : 0) + (j >= n / 2 ? 2 : 0);
      ++all[q];
      wet[q] += wet_[Index(i, j)];
    }
  }
  std::array<double, 4> out{};
  for (int q = 0; q < 4; ++q) out[q] = all[q] ? static_cast<double>(wet[q]) / all[q] : 1.0;
  return out;
}

bool DishSurface::DirtCentroid(Eigen::Vector2d* centroid) const {
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  double w = 0;
  const int n = options_.grid;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double d = dirt_[Index(i, j)];
      if (d > 0.3) {
        s += d * CellCenter(i, j);
        w += d;
      }
    }
  }
  if (w <= 0) return false;
  *centroid = s / w;
  return true;
}

}  // namespace assistopt::robot::sim
