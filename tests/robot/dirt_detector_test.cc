#include "robot/washing/dirt_detector.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace assistopt::robot::washing {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A dish for the synthetic renderer: its top outline in the dish frame (x depth, y width),
// as in robot/sim/dishes.h.
enum class Shape { kEllipse, kRectangle, kOctagon, kStar, kSpoon };

struct Dish {
  Shape shape = Shape::kEllipse;
  double depth = 0.245, width = 0.245, height = 0.022;  // m
  Eigen::Vector3d rgb{0.92, 0.92, 0.9};
  double rim = 0.008;  // m, the rim ring drawn at the top (walls: shaded darker)
};

Dish RoundPlate() { return {}; }
Dish BlackBowl() { return {Shape::kEllipse, 0.15, 0.15, 0.052, {0.12, 0.12, 0.13}, 0.008}; }
Dish EllipseDish() { return {Shape::kEllipse, 0.215, 0.14, 0.045, {0.92, 0.92, 0.9}, 0.008}; }
Dish RectangleDish() { return {Shape::kRectangle, 0.21, 0.11, 0.03, {0.92, 0.92, 0.9}, 0.006}; }
Dish OctagonBowl() { return {Shape::kOctagon, 0.175, 0.175, 0.055, {0.92, 0.92, 0.9}, 0.008}; }
Dish StarDish() { return {Shape::kStar, 0.15, 0.145, 0.042, {0.85, 0.9, 0.95}, 0.006}; }
Dish RiceBowl() { return {Shape::kEllipse, 0.125, 0.125, 0.065, {0.95, 0.93, 0.85}, 0.007}; }
Dish Spoon() { return {Shape::kSpoon, 0.17, 0.05, 0.02, {0.75, 0.76, 0.78}, 0.0}; }
std::vector<Dish> AllDishes() {
  return {RoundPlate(),  BlackBowl(), EllipseDish(), RectangleDish(),
          OctagonBowl(), StarDish(),  RiceBowl(),    Spoon()};
}

// Whether (x, y) (dish frame) is inside the outline shrunk by `inset` metres.
bool Inside(const Dish& d, double x, double y, double inset = 0) {
  const double a = d.depth / 2 - inset, b = d.width / 2 - inset;
  if (a <= 0 || b <= 0) return false;
  const double u = x / a, v = y / b;
  switch (d.shape) {
    case Shape::kEllipse:
      return u * u + v * v <= 1;
    case Shape::kRectangle:
      return std::abs(u) <= 1 && std::abs(v) <= 1;
    case Shape::kOctagon:
      for (int k = 0; k < 8; ++k) {
        const double t = kPi / 8 + k * kPi / 4;
        if (u * std::cos(t) + v * std::sin(t) > std::cos(kPi / 8)) return false;
      }
      return true;
    case Shape::kStar: {
      const double sector = 2 * kPi / 5;
      double f = std::fmod(std::atan2(v, u) + 10 * kPi, sector) / sector;
      f = std::abs(f - std::round(f));
      return std::hypot(u, v) <= 1.0 - f;
    }
    case Shape::kSpoon: {  // robot/sim/dishes.cc: an elliptic bowl and a narrow handle
      const double bowl_c = a - 0.4 * a, bowl_a = 0.4 * a - inset;
      const double handle = std::max(0.2 * d.width, 0.008) / 2 - inset;
      if (x < -a || x > a) return false;
      const double p = (x - bowl_c) / bowl_a, q = y / b;
      return (bowl_a > 0 && p * p + q * q <= 1) || (x < bowl_c && std::abs(y) <= handle);
    }
  }
  return false;
}

struct Blob {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // dish frame, m
  double a = 0.02, b = 0.015, angle = 0;             // semi-axes (gaussian: sigmas), rad
  double level = 1.0;
  bool gaussian = false;  // the simulator's soft patches instead of a stain with a sharp edge
};

struct Lighting {
  double gradient = 0;   // brightness change across the dish depth (shading)
  double highlight = 0;  // specular spot strength (0..1 of white)
  Eigen::Vector2d highlight_at = Eigen::Vector2d::Zero();
  double wet_share = 0;  // share of 48 x 48 grid cells tinted blue by water
  double noise = 3;      // 8-bit levels, Gaussian
  double exposure = 1;   // scales the whole image (light level)
};

struct Scene {
  CameraModel camera;
  ObjectBox box;
  Dish dish;
  std::vector<Blob> blobs;
  Lighting light;
  uint64_t seed = 1;
};

CameraModel HeadCamera(int width = 640, int height = 480) {
  CameraModel cam;
  cam.intrinsics = CameraIntrinsics::FromFovy(width, height, 0.8);
  cam.pose = LookAt({0.1, 0.0, 1.45}, {0.6, -0.1, 0.9});
  return cam;
}

ObjectBox BoxAt(const Dish& d, double roll = 0, double pitch = 0, double yaw = 0,
                const Eigen::Vector3d& at = {0.6, -0.1, 0.9}) {
  ObjectBox box;
  box.position = at;
  box.orientation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  box.size = {d.depth, d.width, d.height};
  return box;
}

double SurfaceZ(const Dish& d) { return -d.height / 2 + 0.004; }

Eigen::Vector3d ToBase(const ObjectBox& box, const Eigen::Vector2d& xy, double z) {
  return box.position + box.orientation * Eigen::Vector3d(xy.x(), xy.y(), z);
}

double BlobWeight(const Blob& b, double x, double y) {
  const double c = std::cos(b.angle), s = std::sin(b.angle);
  const double dx = x - b.centre.x(), dy = y - b.centre.y();
  const double p = (c * dx + s * dy) / b.a, q = (-s * dx + c * dy) / b.b;
  const double r2 = p * p + q * q;
  if (b.gaussian) {
    const double v = b.level * std::exp(-r2 / 2);
    return v > 0.05 ? v : 0.0;  // the simulator's cut-off
  }
  // 1.5 mm soft edge (anti-aliasing of a printed stain).
  return b.level * std::clamp((1 - std::sqrt(r2)) * std::min(b.a, b.b) / 0.0015, 0.0, 1.0);
}

double DirtWeight(const std::vector<Blob>& blobs, double x, double y) {
  double w = 0;
  for (const Blob& b : blobs) w += BlobWeight(b, x, y);
  return std::min(w, 1.0);
}

// Ray-casts each pixel against the dish: a flat rim ring on the box's top plane, vertical
// inner walls (the outline shrunk by the rim) down to the floor, the floor with its dirt,
// the outer wall down to the box bottom; else the sink. Wall and rim are shaded darker.
// visible (optional): per blob, the share of its core (> half its level) that the walls
// and rim leave in view.
RgbImage Render(const Scene& sc, std::vector<double>* visible = nullptr) {
  if (sc.blobs.size() > 8) throw std::invalid_argument("Render: at most 8 blobs");
  const CameraModel& cam = sc.camera;
  const int w = cam.intrinsics.width, h = cam.intrinsics.height;
  RgbImage img;
  img.width = w;
  img.height = h;
  img.camera = cam;
  img.rgb.resize(static_cast<size_t>(w) * h * 3);
  const Eigen::Matrix3d rot = sc.box.orientation.toRotationMatrix();
  const Eigen::Vector3d n = rot.col(2);
  const Dish& d = sc.dish;
  const Eigen::Vector3d top = sc.box.position + n * (d.height / 2);
  const Eigen::Vector3d floor = sc.box.position + n * SurfaceZ(d);
  const Eigen::Vector3d bottom = sc.box.position - n * (d.height / 2);
  std::mt19937_64 rng(sc.seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<uint8_t> wet(48 * 48);
  for (uint8_t& c : wet) c = unit(rng) < sc.light.wet_share;
  const Eigen::Vector3d brown(0.45, 0.28, 0.1), water(0.35, 0.55, 0.95);
  auto local = [&](const Eigen::Vector3d& p) -> Eigen::Vector2d {
    return (rot.transpose() * (p - sc.box.position)).head<2>();
  };
  auto floor_colour = [&](const Eigen::Vector2d& q) -> Eigen::Vector3d {
    Eigen::Vector3d c = d.rgb * (1 + sc.light.gradient * q.x() / d.depth);
    const int i = std::clamp(static_cast<int>((q.x() / d.depth + 0.5) * 48), 0, 47);
    const int j = std::clamp(static_cast<int>((q.y() / d.width + 0.5) * 48), 0, 47);
    if (wet[i * 48 + j]) c = 0.8 * c + 0.2 * water;
    const double dirt = DirtWeight(sc.blobs, q.x(), q.y());
    c = (1 - 0.9 * dirt) * c + 0.9 * dirt * brown;
    const double r2 = (q - sc.light.highlight_at).squaredNorm();
    return c + Eigen::Vector3d::Ones() * sc.light.highlight * std::exp(-r2 / (2 * 0.015 * 0.015));
  };
  // Only pixels near the projected box can see the dish.
  double u0 = w, u1 = 0, v0 = h, v1 = 0;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d corner((i & 1 ? 0.5 : -0.5) * d.depth, (i & 2 ? 0.5 : -0.5) * d.width,
                                 (i & 4 ? 0.5 : -0.5) * d.height);
    Eigen::Vector2d p;
    if (!cam.Project(sc.box.position + rot * corner, &p)) continue;
    u0 = std::min(u0, p.x() - 2), u1 = std::max(u1, p.x() + 2);
    v0 = std::min(v0, p.y() - 2), v1 = std::max(v1, p.y() + 2);
  }
  std::vector<int> core(sc.blobs.size(), 0), seen(sc.blobs.size(), 0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector2d px(u + 0.5, v + 0.5);
      // Sink: brushed steel, darker towards the bottom of the image.
      Eigen::Vector3d c = Eigen::Vector3d(60, 64, 70) / 255 * (1.1 - 0.3 * v / h);
      Eigen::Vector3d a, b, f;
      std::array<bool, 8> in_core{};
      if (u >= u0 && u <= u1 && v >= v0 && v <= v1 && cam.IntersectPlane(px, floor, n, &f)) {
        for (size_t k = 0; k < sc.blobs.size(); ++k) {
          const Eigen::Vector2d q = local(f);
          in_core[k] = BlobWeight(sc.blobs[k], q.x(), q.y()) > 0.5 * sc.blobs[k].level;
          core[k] += in_core[k];
        }
      }
      bool floor_seen = false;
      if (u >= u0 && u <= u1 && v >= v0 && v <= v1 && cam.IntersectPlane(px, top, n, &a) &&
          cam.IntersectPlane(px, bottom, n, &b) && cam.IntersectPlane(px, floor, n, &f)) {
        const Eigen::Vector2d qa = local(a);
        if (Inside(d, qa.x(), qa.y())) {
          if (!Inside(d, qa.x(), qa.y(), d.rim)) {
            c = d.rgb * 0.85;  // rim
          } else {
            c = floor_colour(local(f));
            floor_seen = true;
            for (int k = 1; k <= 24; ++k) {  // the inner wall, between the top and the floor
              const Eigen::Vector2d q = local(a + (f - a) * (k / 24.0));
              if (!Inside(d, q.x(), q.y(), d.rim)) {
                c = d.rgb * 0.75;
                floor_seen = false;
                break;
              }
            }
          }
        } else {
          for (int k = 1; k <= 24; ++k) {  // the outer wall, between the top and the bottom
            const Eigen::Vector2d q = local(a + (b - a) * (k / 24.0));
            if (Inside(d, q.x(), q.y())) {
              c = d.rgb * 0.6;
              break;
            }
          }
        }
      }
      for (size_t k = 0; k < sc.blobs.size(); ++k) seen[k] += in_core[k] && floor_seen;
      c *= sc.light.exposure;
      for (int k = 0; k < 3; ++k) {
        img.rgb[3 * (static_cast<size_t>(v) * w + u) + k] =
            static_cast<uint8_t>(std::clamp(255 * c[k], 0.0, 255.0));
      }
    }
  }
  // Optics: a little blur, then sensor noise.
  cv::Mat m(h, w, CV_8UC3, img.rgb.data());
  cv::GaussianBlur(m, m, cv::Size(3, 3), 0.7);
  std::normal_distribution<double> noise(0, sc.light.noise);
  for (uint8_t& p : img.rgb) p = static_cast<uint8_t>(std::clamp(p + noise(rng), 0.0, 255.0));
  if (visible) {
    visible->clear();
    for (size_t k = 0; k < core.size(); ++k) {
      visible->push_back(core[k] ? static_cast<double>(seen[k]) / core[k] : 0.0);
    }
  }
  return img;
}

// A random scene: dish, tilt (up to the rinse sway's amplitude), yaw, position jitter,
// lighting with shading, a highlight and water tint. harsh: also light level 0.6..1.2,
// noise 2..6 levels, water on up to 90% of the dish, the simulator's soft patches up to
// sigma 2.5 cm at level 0.6..1, and stains anywhere up to the rim.
Scene RandomScene(uint64_t seed, int blobs, bool harsh = false) {
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> unit(0, 1);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  const std::vector<Dish> dishes = AllDishes();
  Scene sc;
  sc.seed = seed;
  sc.camera = HeadCamera();
  sc.dish = dishes[seed % dishes.size()];
  sc.box = BoxAt(sc.dish, uni(-0.35, 0.35), uni(-0.35, 0.35), uni(-kPi, kPi),
                 {uni(0.55, 0.65), uni(-0.15, -0.05), uni(0.85, 0.95)});
  sc.light.gradient = uni(-0.2, 0.2);
  sc.light.highlight = unit(rng) < 0.5 ? uni(0.2, 0.6) : 0.0;
  sc.light.highlight_at = {uni(-0.3, 0.3) * sc.dish.depth, uni(-0.3, 0.3) * sc.dish.width};
  sc.light.wet_share = unit(rng) < 0.5 ? uni(0.1, harsh ? 0.9 : 0.5) : 0.0;
  if (harsh) {
    sc.light.exposure = uni(0.6, 1.2);
    sc.light.noise = uni(2, 6);
  }
  for (int k = 0; k < blobs; ++k) {
    Blob b;
    b.gaussian = unit(rng) < (harsh ? 0.6 : 0.4);
    b.a = b.gaussian ? uni(0.008, harsh ? 0.025 : 0.014) : uni(0.012, 0.025);
    b.a = std::min(b.a, 0.25 * std::min(sc.dish.depth, sc.dish.width));  // fits a spoon
    b.b = b.a * uni(0.6, 1.0);
    b.angle = uni(0, kPi);
    b.level = uni(harsh ? 0.6 : 0.7, 1.0);
    double margin = sc.dish.rim + (harsh ? 0.0 : b.a + 0.005);
    for (int tries = 0;; ++tries) {
      b.centre = {uni(-0.5, 0.5) * sc.dish.depth, uni(-0.5, 0.5) * sc.dish.width};
      if (Inside(sc.dish, b.centre.x(), b.centre.y(), margin)) break;
      if (tries % 100 == 99) margin *= 0.8;  // a narrow dish: let the stain nearer the rim
    }
    sc.blobs.push_back(b);
  }
  return sc;
}

// With ASSISTOPT_DIRT_FIGURES=<dir>, the many-scene tests write each scene's figure there.
// box_noise: the detector gets a box off by N(0, box_noise) m per axis and N(0, 3 box_noise)
// rad per axis of rotation, as from a perception estimate.
DirtDetection DetectAndMaybeDraw(const Scene& sc, const std::string& name,
                                 std::vector<double>* visible = nullptr, double box_noise = 0) {
  const RgbImage img = Render(sc, visible);
  DirtDebug debug;
  ObjectBox box = sc.box;
  if (box_noise > 0) {
    std::mt19937_64 rng(sc.seed + 99);
    std::normal_distribution<double> g(0, box_noise);
    box.position += Eigen::Vector3d(g(rng), g(rng), g(rng));
    box.orientation = box.orientation * Eigen::AngleAxisd(3 * g(rng), Eigen::Vector3d::UnitX()) *
                      Eigen::AngleAxisd(3 * g(rng), Eigen::Vector3d::UnitY());
  }
  DirtDetectorOptions options;
  if (const char* c = std::getenv("ASSISTOPT_DIRT_CANNY")) {  // "low,high", for sweeps
    options.canny_low = std::atof(c);
    options.canny_high = std::atof(std::strchr(c, ',') + 1);
  }
  const DirtDetection det = DetectDirt(img, box, options, &debug);
  if (const char* dir = std::getenv("ASSISTOPT_DIRT_FIGURES")) {
    WriteDirtFigure(img, det, debug, std::string(dir) + "/" + name + ".png");
  }
  return det;
}

Eigen::Vector3d BlobPoint(const Scene& sc, int k) {
  return ToBase(sc.box, sc.blobs[k].centre, SurfaceZ(sc.dish));
}

TEST(DetectDirt, FindsAStainOnAFlatRoundPlateWithinOneCentimetre) {
  Scene sc;
  sc.camera = HeadCamera();
  sc.dish = RoundPlate();
  sc.box = BoxAt(sc.dish);
  sc.blobs = {{{0.03, -0.02}, 0.02, 0.015, 0.4}};
  const DirtDetection det = DetectDirt(Render(sc), sc.box);
  ASSERT_TRUE(det.found) << det.reason;
  const double err = (det.point - BlobPoint(sc, 0)).norm();
  std::cout << "flat plate: error " << 1000 * err << " mm, " << det.cluster_points
            << " edge points in the cluster, " << det.clusters << " clusters\n";
  EXPECT_LT(err, 0.01);
  // On the upper surface: in the plane, inside the box.
  const Eigen::Vector3d l = sc.box.orientation.inverse() * (det.point - sc.box.position);
  EXPECT_NEAR(l.z(), SurfaceZ(sc.dish), 1e-6);
  EXPECT_TRUE(det.reason.empty());
}

TEST(DetectDirt, FindsTheLargestBlobOnATiltedPlate) {
  Scene sc;
  sc.camera = HeadCamera();
  sc.dish = RoundPlate();
  sc.box = BoxAt(sc.dish, 0.3, -0.25, 0.5);
  sc.blobs = {{{-0.05, 0.04}, 0.012, 0.01, 0.0}, {{0.04, -0.03}, 0.025, 0.02, 1.0}};
  const DirtDetection det = DetectDirt(Render(sc), sc.box);
  ASSERT_TRUE(det.found) << det.reason;
  EXPECT_EQ(det.clusters, 2);
  const double err = (det.point - BlobPoint(sc, 1)).norm();
  std::cout << "tilted plate, two blobs: error to the larger " << 1000 * err << " mm\n";
  EXPECT_LT(err, 0.01);
}

TEST(DetectDirt, FindsABlobNearTheRim) {
  Scene sc;
  sc.camera = HeadCamera();
  sc.dish = RoundPlate();
  sc.box = BoxAt(sc.dish, 0.1, 0.15, -0.7);
  // Centre 2.2 cm inside the outline, radius 1.2 cm: the stain reaches 2 mm from the rim.
  const double r = sc.dish.depth / 2 - 0.022;
  sc.blobs = {{{r * std::cos(2.0), r * std::sin(2.0)}, 0.012, 0.012, 0.0}};
  const DirtDetection det = DetectDirt(Render(sc), sc.box);
  ASSERT_TRUE(det.found) << det.reason;
  const double err = (det.point - BlobPoint(sc, 0)).norm();
  std::cout << "blob near the rim: error " << 1000 * err << " mm\n";
  EXPECT_LT(err, 0.01);
}

TEST(DetectDirt, FindsDirtOnTheBlackBowlOverTheDarkSink) {
  Scene sc;
  sc.camera = HeadCamera();
  sc.dish = BlackBowl();
  sc.box = BoxAt(sc.dish, -0.2, 0.1, 0.3);
  sc.blobs = {{{0.01, 0.015}, 0.018, 0.014, 0.3}};
  const DirtDetection det = DetectDirt(Render(sc), sc.box);
  ASSERT_TRUE(det.found) << det.reason;
  EXPECT_LT((det.point - BlobPoint(sc, 0)).norm(), 0.01);
}

TEST(DetectDirt, WorksAtOtherResolutions) {
  for (const auto& [w, h] : {std::pair{320, 240}, std::pair{1280, 960}}) {
    Scene sc;
    sc.camera = HeadCamera(w, h);
    sc.dish = EllipseDish();
    sc.box = BoxAt(sc.dish, 0.2, 0, 1.0);
    sc.blobs = {{{-0.03, 0.01}, 0.018, 0.012, 0.0}};
    const DirtDetection det = DetectDirt(Render(sc), sc.box);
    ASSERT_TRUE(det.found) << w << " x " << h << ": " << det.reason;
    EXPECT_LT((det.point - BlobPoint(sc, 0)).norm(), 0.01) << w << " x " << h;
  }
}

TEST(DetectDirt, FindsDirtOnADishTheColourOfTheSinkAndNothingWhenClean) {
  Scene sc;
  sc.camera = HeadCamera();
  sc.dish = RoundPlate();
  sc.dish.rgb = Eigen::Vector3d(60, 64, 70) / 255;  // no dish mask: the box hull stands in
  sc.box = BoxAt(sc.dish, 0.15, 0.1, 0.2);
  sc.blobs = {{{-0.02, 0.03}, 0.02, 0.016, 0.7}};
  const DirtDetection det = DetectAndMaybeDraw(sc, "sink_coloured");
  ASSERT_TRUE(det.found) << det.reason;
  EXPECT_LT((det.point - BlobPoint(sc, 0)).norm(), 0.01);
  sc.blobs.clear();
  EXPECT_FALSE(DetectDirt(Render(sc), sc.box).found);
}

TEST(DetectDirt, SaturatedHighlightsOnAPaleBlueDishAreNotDirt) {
  // A highlight bleaches the pale blue star dish to white: its b* rises towards 0, the way a
  // yellowish stain's would, but it is brighter than the dish and neutral.
  for (int k = 0; k < 6; ++k) {
    Scene sc;
    sc.seed = 300 + k;
    sc.camera = HeadCamera();
    sc.dish = StarDish();
    sc.dish.rgb = {0.75, 0.85, 0.98};  // bluer than the table's, a harder case
    sc.box = BoxAt(sc.dish, 0.1 * k - 0.25, 0.2, 0.5 * k);
    sc.light.highlight = 1.5;
    sc.light.highlight_at = {0.01 * (k - 3), 0.005 * k};
    const DirtDetection det = DetectAndMaybeDraw(sc, "highlight_" + std::to_string(k));
    EXPECT_FALSE(det.found) << "pose " << k << ": " << det.cluster_points << " points";
  }
}

TEST(DetectDirt, FindsTheBlobOverManyDishesPosesAndLights) {
  const int n = 48;  // 6 of each of the 8 dishes
  int hits = 0, found = 0, tried = 0;
  double worst = 0, sum = 0;
  for (int seed = 1; seed <= n; ++seed) {
    const Scene sc = RandomScene(seed, 1);
    std::vector<double> visible;
    const DirtDetection det = DetectAndMaybeDraw(sc, "blob_" + std::to_string(seed), &visible);
    if (visible[0] < 0.6) continue;  // a bowl's wall hides the stain from this pose
    ++tried;
    if (!det.found) {
      ADD_FAILURE() << "seed " << seed << ": " << det.reason;
      continue;
    }
    ++found;
    const double err = (det.point - BlobPoint(sc, 0)).norm();
    hits += err < 0.01;
    worst = std::max(worst, err);
    sum += err;
    EXPECT_LT(err, 0.015) << "seed " << seed;
  }
  std::cout << "one blob: " << tried << " of " << n << " in view, found " << found
            << ", within 1 cm " << hits << ", mean error " << 1000 * sum / std::max(found, 1)
            << " mm, worst " << 1000 * worst << " mm\n";
  EXPECT_GE(tried, 30);
  EXPECT_GE(hits, tried * 95 / 100);
}

TEST(DetectDirt, NeverInventsDirtOnCleanDishes) {
  const int n = 64;  // 8 of each dish, with shading, highlights and water tint
  int invented = 0;
  for (int seed = 1000; seed < 1000 + n; ++seed) {
    const Scene sc = RandomScene(seed, 0);
    const DirtDetection det = DetectAndMaybeDraw(sc, "clean_" + std::to_string(seed));
    if (det.found) {
      ++invented;
      ADD_FAILURE() << "seed " << seed << " invented a point with " << det.cluster_points
                    << " edge points";
    } else {
      EXPECT_FALSE(det.reason.empty());
    }
  }
  std::cout << "clean dishes: " << invented << " invented points in " << n << " images\n";
}

TEST(DetectDirt, SaysWhyWhenTheBoxIsNotInView) {
  Scene sc;
  sc.camera = HeadCamera();
  sc.dish = RoundPlate();
  sc.box = BoxAt(sc.dish);
  const RgbImage img = Render(sc);
  ObjectBox behind = sc.box;
  behind.position = {-0.5, 0, 1.5};
  DirtDetection det = DetectDirt(img, behind);
  EXPECT_FALSE(det.found);
  EXPECT_NE(det.reason.find("not in front"), std::string::npos) << det.reason;
  ObjectBox aside = sc.box;
  aside.position = {0.6, 1.5, 0.9};
  det = DetectDirt(img, aside);
  EXPECT_FALSE(det.found);
  EXPECT_NE(det.reason.find("outside the image"), std::string::npos) << det.reason;
  // A dish that fell out of the scene, straight below the camera's view of the sink and far
  // away (the simulator's dropped dish keeps falling): refused, not a huge work image (a
  // 776 m fall once asked for gigabytes and never returned).
  for (double fall : {5.0, 50.0, 776.0}) {
    ObjectBox fallen = sc.box;
    fallen.position.z() -= fall;
    const auto t0 = std::chrono::steady_clock::now();
    det = DetectDirt(img, fallen);
    EXPECT_FALSE(det.found) << fall;
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0)
        << fall;
  }
}

std::string ErrorOf(const RgbImage& img, const ObjectBox& box, const DirtDetectorOptions& o = {}) {
  try {
    DetectDirt(img, box, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DetectDirt, BadInputErrorsNameTheField) {
  Scene sc;
  sc.camera = HeadCamera(160, 120);
  sc.dish = RoundPlate();
  sc.box = BoxAt(sc.dish);
  const RgbImage good = Render(sc);
  RgbImage img = good;
  img.rgb.pop_back();
  EXPECT_NE(ErrorOf(img, sc.box).find("rgb.size() = 57599"), std::string::npos);
  img = good;
  img.camera.intrinsics.fx = 0;
  EXPECT_NE(ErrorOf(img, sc.box).find("fx = 0"), std::string::npos);
  img = good;
  img.camera.intrinsics.width = 320;
  EXPECT_NE(ErrorOf(img, sc.box).find("camera size 320 x 120"), std::string::npos);
  img = good;
  img.camera.pose.linear() *= 2;
  EXPECT_NE(ErrorOf(img, sc.box).find("camera pose"), std::string::npos);
  ObjectBox box = sc.box;
  box.size.z() = 0;
  EXPECT_NE(ErrorOf(good, box).find("box size"), std::string::npos);
  box = sc.box;
  box.position.x() = NAN;
  EXPECT_NE(ErrorOf(good, box).find("box pose"), std::string::npos);
  DirtDetectorOptions o;
  o.canny_high = 5;
  EXPECT_NE(ErrorOf(good, sc.box, o).find("canny_high = 5"), std::string::npos);
  o = {};
  o.min_cluster_points = 0;
  EXPECT_NE(ErrorOf(good, sc.box, o).find("min_cluster_points = 0"), std::string::npos);
  o = {};
  o.work_px_per_m = 10;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("work_px_per_m = 10"), std::string::npos);
  EXPECT_TRUE(DirtDetectorOptions{}.IsValid(&why));
}

TEST(DetectDirt, DebugImagesMatchTheDetection) {
  Scene sc;
  sc.camera = HeadCamera(320, 240);
  sc.dish = RectangleDish();
  sc.box = BoxAt(sc.dish, 0, 0.2, 0.3);
  sc.blobs = {{{0.04, 0.0}, 0.02, 0.015, 0.0}};
  const RgbImage img = Render(sc);
  DirtDebug debug;
  const DirtDetection det = DetectDirt(img, sc.box, {}, &debug);
  ASSERT_TRUE(det.found) << det.reason;
  ASSERT_EQ(debug.width, 320);
  ASSERT_EQ(debug.dish_mask.size(), 320u * 240);
  const int u = static_cast<int>(det.pixel.x()), v = static_cast<int>(det.pixel.y());
  EXPECT_EQ(debug.dish_mask[v * 320 + u], 1);  // the dirty pixel lies on the dish
  EXPECT_GT(debug.largest_label, 0);
  int chosen = 0, rejected = 0;
  for (size_t i = 0; i < debug.labels.size(); ++i) {
    chosen += debug.labels[i] == debug.largest_label;
    rejected += debug.edges[i] == 1;
  }
  EXPECT_GT(chosen, 10);
  EXPECT_GT(rejected, 0);  // the dish's outline, at least
}

TEST(WriteDirtFigure, WritesANonEmptyPng) {
  Scene sc;
  sc.camera = HeadCamera(320, 240);
  sc.dish = RoundPlate();
  sc.box = BoxAt(sc.dish, 0.2, -0.1, 0.4);
  sc.blobs = {{{0.03, 0.03}, 0.02, 0.014, 0.2}, {{-0.05, -0.02}, 0.01, 0.01, 0.0}};
  sc.light.wet_share = 0.3;
  const RgbImage img = Render(sc);
  DirtDebug debug;
  const DirtDetection det = DetectDirt(img, sc.box, {}, &debug);
  const std::string path =
      (std::filesystem::temp_directory_path() / "assistopt_dirt_test" / "dirt.png").string();
  std::filesystem::remove(path);
  WriteDirtFigure(img, det, debug, path);
  std::ifstream f(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_THROW(WriteDirtFigure(img, det, DirtDebug{}, path), std::invalid_argument);
}

TEST(DetectDirt, TakesAFewMillisecondsPerImage) {
  const Scene sc = RandomScene(5, 1);
  const RgbImage img = Render(sc);
  const int reps = 20;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < reps; ++i) DetectDirt(img, sc.box);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() /
      reps;
  std::cout << "DetectDirt on 640 x 480: " << ms << " ms per image\n";
  EXPECT_LT(ms, 100);
}

// The sweeps' camera: 640 x 480, or ASSISTOPT_DIRT_WIDTH x 3/4 of it.
CameraModel SweepCamera() {
  const char* w = std::getenv("ASSISTOPT_DIRT_WIDTH");
  const int width = w ? std::atoi(w) : 640;
  return HeadCamera(width, width * 3 / 4);
}

// A longer sweep with harsh scenes (run with --gtest_also_run_disabled_tests); prints the
// hit rates within 1 and 3 cm and the points invented on clean dishes.
TEST(DetectDirt, DISABLED_SweepsHarshScenes) {
  const int n =
      std::getenv("ASSISTOPT_DIRT_SWEEP") ? std::atoi(std::getenv("ASSISTOPT_DIRT_SWEEP")) : 140;
  int tried = 0, found = 0, hit1 = 0, hit3 = 0, invented = 0;
  std::vector<double> errors;
  for (int seed = 1; seed <= n; ++seed) {
    Scene sc = RandomScene(50000 + seed, 1, true);
    sc.camera = SweepCamera();
    std::vector<double> visible;
    const DirtDetection det = DetectAndMaybeDraw(sc, "harsh_" + std::to_string(seed), &visible);
    if (visible[0] >= 0.6) {
      ++tried;
      if (det.found) {
        ++found;
        const double err = (det.point - BlobPoint(sc, 0)).norm();
        errors.push_back(err);
        hit1 += err < 0.01;
        hit3 += err < 0.03;
        if (err >= 0.01) std::cout << "seed " << seed << ": error " << 1000 * err << " mm\n";
      } else {
        std::cout << "seed " << seed << " missed: " << det.reason << "\n";
      }
    }
    Scene clean = RandomScene(90000 + seed, 0, true);
    clean.camera = SweepCamera();
    const DirtDetection none = DetectAndMaybeDraw(clean, "harsh_clean_" + std::to_string(seed));
    if (none.found) {
      ++invented;
      std::cout << "clean seed " << seed << " invented (" << none.cluster_points << " points)\n";
    }
  }
  std::sort(errors.begin(), errors.end());
  std::cout << "harsh: " << tried << " stains in view, found " << found << ", within 1 cm " << hit1
            << ", within 3 cm " << hit3 << ", median error "
            << (errors.empty() ? 0 : 1000 * errors[errors.size() / 2]) << " mm; clean: " << invented
            << " invented in " << n << "\n";
}

// The simulator's dirt (robot/sim/dish_surface.h): 4 soft patches, sigma 1..2.5 cm, level
// 0.6..1, overlapping freely, and a box estimate off by a few mm. Prints how far the point
// lands from the nearest patch centre (the largest cluster may be one patch or a merger).
TEST(DetectDirt, DISABLED_SweepsSimulatorLikeDirt) {
  const int n =
      std::getenv("ASSISTOPT_DIRT_SWEEP") ? std::atoi(std::getenv("ASSISTOPT_DIRT_SWEEP")) : 140;
  int found = 0, hit3 = 0;
  std::vector<double> errors;
  for (int seed = 1; seed <= n; ++seed) {
    Scene sc = RandomScene(70000 + seed, 4, true);
    sc.camera = SweepCamera();
    for (Blob& b : sc.blobs) {
      b.gaussian = true;
      b.a = b.b = std::min(0.25 * std::min(sc.dish.depth, sc.dish.width),
                           0.01 + 0.015 * std::fmod(b.angle, 1.0));
    }
    std::vector<double> visible;
    const DirtDetection det =
        DetectAndMaybeDraw(sc, "sim_" + std::to_string(seed), &visible, 0.003);
    if (!det.found) {
      std::cout << "seed " << seed << " missed: " << det.reason << "\n";
      continue;
    }
    ++found;
    double err = 1e9;
    for (size_t k = 0; k < sc.blobs.size(); ++k) {
      err = std::min(err, (det.point - BlobPoint(sc, k)).norm());
    }
    errors.push_back(err);
    hit3 += err < 0.03;
    if (err >= 0.03) std::cout << "seed " << seed << ": " << 1000 * err << " mm\n";
  }
  std::sort(errors.begin(), errors.end());
  std::cout << "simulator-like: found " << found << "/" << n << ", within 3 cm of a patch " << hit3
            << ", median " << (errors.empty() ? 0 : 1000 * errors[errors.size() / 2]) << " mm\n";
}

}  // namespace
}  // namespace assistopt::robot::washing
