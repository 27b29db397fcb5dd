// Tests of the head camera (robot/sim/camera.h: MuJoCo offscreen rendering through
// OSMesa) and of SimPr2's recognised object box (noise, latency).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "robot/ik.h"
#include "robot/sim/camera.h"
#include "robot/sim/sim_pr2.h"

namespace assistopt::robot::sim {
namespace {

SimOptions Quiet(const std::string& object = "round_plate") {
  SimOptions o;
  o.object = object;
  o.person.enabled = false;
  o.effort_noise = 0.0;
  // The dish at the nominal grasp: these tests check the rendering at known poses, not the
  // scene's random hold (which can put the gripper over checked surface cells).
  o.grasp_jitter = 0.0;
  o.grasp_yaw_jitter = 0.0;
  return o;
}

SimOptions Noiseless(const std::string& object = "round_plate") {
  SimOptions o = Quiet(object);
  o.scene.camera.noise_std = 0.0;
  return o;
}

Eigen::Vector3i PixelAt(const RgbImage& img, const Eigen::Vector2d& uv) {
  const int c = static_cast<int>(std::floor(uv.x())), r = static_cast<int>(std::floor(uv.y()));
  const size_t i = (static_cast<size_t>(r) * img.width + c) * 3;
  return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

// Mean of the 3 x 3 pixels around uv (damps the sensor noise for colour checks).
Eigen::Vector3i Patch(const RgbImage& img, const Eigen::Vector2d& uv) {
  Eigen::Vector3i sum = Eigen::Vector3i::Zero();
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) sum += PixelAt(img, uv + Eigen::Vector2d(dc, dr));
  }
  return sum / 9;
}

bool InImage(const RgbImage& img, const Eigen::Vector2d& uv, double margin = 0) {
  return uv.x() >= margin && uv.y() >= margin && uv.x() < img.width - margin &&
         uv.y() < img.height - margin;
}

// Dirt (0.45, 0.28, 0.10) mixed into the dish colour: red > green > blue (the red faucet
// handle has green ~ blue, the floor's channels are within ~15 levels).
bool Brownish(const Eigen::Vector3i& p) {
  return p.x() > p.z() + 40 && p.x() > p.y() + 10 && p.y() > p.z() + 10;
}
// The dish's (0.92, 0.92, 0.90) lit by white lights: bright and not bluish (the steel
// sink, (0.55, 0.57, 0.60), has blue above red by ~10 levels even where it is bright).
bool DishWhite(const Eigen::Vector3i& p) {
  return p.minCoeff() > 150 && p.x() - p.z() > -5 && p.x() - p.z() < 30;
}

// Centroid (continuous pixel coordinates) of the pixels within `tol` of `rgb`.
bool ColourCentroid(const RgbImage& img, const Eigen::Vector3i& rgb, int tol,
                    Eigen::Vector2d* centroid, int* count) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (int r = 0; r < img.height; ++r) {
    for (int c = 0; c < img.width; ++c) {
      const size_t i = (static_cast<size_t>(r) * img.width + c) * 3;
      const Eigen::Vector3i p(img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]);
      if ((p - rgb).cwiseAbs().maxCoeff() > tol) continue;
      sum += Eigen::Vector2d(c + 0.5, r + 0.5);
      ++n;
    }
  }
  *count = n;
  if (n == 0) return false;
  *centroid = sum / n;
  return true;
}

// With ASSISTOPT_CAMERA_TEST_DUMP=<dir>, tests write their images there as PPM (to look at).
void MaybeDump(const RgbImage& img, const std::string& name) {
  const char* dir = std::getenv("ASSISTOPT_CAMERA_TEST_DUMP");
  if (!dir) return;
  FILE* f = std::fopen((std::string(dir) + "/" + name + ".ppm").c_str(), "wb");
  if (!f) return;
  std::fprintf(f, "P6 %d %d 255\n", img.width, img.height);
  std::fwrite(img.rgb.data(), 1, img.rgb.size(), f);
  std::fclose(f);
}

// Base_footprint point of the dish's upper surface at dish-frame (x, y).
Eigen::Vector3d SurfacePoint(const SimPr2& sim, const Eigen::Vector2d& xy) {
  return sim.DishPose() * Eigen::Vector3d(xy.x(), xy.y(), sim.dish().surface_z());
}

struct DirtCheck {
  int dirty = 0, dirty_brown = 0, clean = 0, clean_white = 0;
};

// Projects cells of the visible half of the dish (away from the gripper at -x) and checks
// their colour: dirty cells brownish, clean cells far from dirt dish-white.
DirtCheck CheckDirt(const SimPr2& sim, const RgbImage& img) {
  const DishSurface& s = sim.surface();
  DirtCheck out;
  const int n = s.grid();
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (!s.InOutline(i, j)) continue;
      const Eigen::Vector2d c = s.CellCenter(i, j);
      if (c.x() < -0.1 * sim.dish().depth) continue;  // the hand holds the -x edge
      // Cells off the rim by less than 1.5 cells blend with it in the image.
      if (!sim.dish().Inside(c.x() * 1.08, c.y() * 1.08)) continue;
      bool near_dirt = false;
      for (int a = std::max(0, i - 3); a < std::min(n, i + 4); ++a) {
        for (int b = std::max(0, j - 3); b < std::min(n, j + 4); ++b) {
          near_dirt |= s.InOutline(a, b) && s.Dirt(a, b) > 0.02;
        }
      }
      Eigen::Vector2d uv;
      if (!img.camera.Project(SurfacePoint(sim, c), &uv) || !InImage(img, uv, 1)) continue;
      const Eigen::Vector3i p = Patch(img, uv);
      if (s.Dirt(i, j) > 0.6) {
        ++out.dirty;
        out.dirty_brown += Brownish(p);
      } else if (!near_dirt) {
        ++out.clean;
        out.clean_white += DishWhite(p);
      }
    }
  }
  return out;
}

double MeanAbsDiff(const RgbImage& a, const RgbImage& b) {
  double sum = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum += std::abs(a.rgb[i] - b.rgb[i]);
  return sum / a.rgb.size();
}

TEST(SimCamera, HeadCameraSitsOnTheHeadAndLooksAtTheHeldDish) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  RgbImage img;
  std::string error;
  ASSERT_TRUE(sim.GetCameraImage(&img, &error)) << error;
  EXPECT_EQ(img.width, 320);
  EXPECT_EQ(img.height, 240);
  ASSERT_EQ(img.rgb.size(), 320u * 240u * 3u);
  EXPECT_DOUBLE_EQ(img.stamp, sim.Now());
  ASSERT_TRUE(img.camera.IsValid(&error)) << error;
  // The camera MuJoCo rendered from (read back from mjData) is the one the options asked for.
  const CameraModel expected = sim.HeadCameraModel();
  EXPECT_EQ(img.camera.intrinsics.width, img.width);
  EXPECT_EQ(img.camera.intrinsics.height, img.height);
  EXPECT_NEAR(img.camera.intrinsics.fy, 0.5 * 240 / std::tan(0.5 * 0.785398), 1e-3);
  EXPECT_NEAR(img.camera.intrinsics.fx, expected.intrinsics.fx, 1e-3);
  EXPECT_NEAR(img.camera.intrinsics.cx, 160, 1e-12);
  EXPECT_NEAR(img.camera.intrinsics.cy, 120, 1e-12);
  EXPECT_LT((img.camera.pose.matrix() - expected.pose.matrix()).cwiseAbs().maxCoeff(), 1e-6);
  // PR2 head: ~1.4 m up for torso 0.2 m, a little ahead of the base centre, looking down.
  const Eigen::Vector3d eye = img.camera.origin();
  EXPECT_GT(eye.z(), 1.2);
  EXPECT_LT(eye.z(), 1.5);
  EXPECT_GT(eye.x(), 0.05);
  EXPECT_LT(eye.x(), 0.15);
  EXPECT_LT(img.camera.pose.linear().col(2).z(), -0.5);  // optical axis points down
  // The held dish is near the image centre.
  Eigen::Vector2d uv;
  ASSERT_TRUE(img.camera.Project(sim.DishPose().translation(), &uv));
  EXPECT_LT((uv - Eigen::Vector2d(160, 120)).norm(), 60) << uv.transpose();
}

TEST(SimCamera, MarkersAppearAtThePixelsTheCameraModelPredicts) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Noiseless());
  const CameraModel cam = sim.HeadCameraModel();
  // Points 0.35 m along the rays of pixels spread over the frame, and one on the dish.
  const std::vector<Eigen::Vector2d> pixels = {
      {40.5, 30.5}, {280.5, 30.5}, {40.5, 210.5}, {280.5, 210.5}, {160, 120}};
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector2d& px : pixels) points.push_back(cam.origin() + 0.35 * cam.Ray(px));
  points.push_back(SurfacePoint(sim, {0.05, 0.03}));
  const std::vector<Eigen::Vector3i> colours = {{255, 0, 0},   {0, 255, 0},   {0, 0, 255},
                                                {255, 0, 255}, {0, 255, 255}, {255, 255, 0}};
  std::vector<CameraMarker> markers;
  for (size_t k = 0; k < points.size(); ++k) {
    markers.push_back({points[k], 0.004, colours[k].cast<double>() / 255.0});
  }
  sim.SetCameraMarkers(markers);
  RgbImage img;
  std::string error;
  ASSERT_TRUE(sim.GetCameraImage(&img, &error)) << error;
  MaybeDump(img, "markers");
  double worst = 0;
  for (size_t k = 0; k < points.size(); ++k) {
    Eigen::Vector2d predicted, seen;
    ASSERT_TRUE(img.camera.Project(points[k], &predicted));
    int count = 0;
    ASSERT_TRUE(ColourCentroid(img, colours[k], 40, &seen, &count)) << "marker " << k;
    EXPECT_GT(count, 4) << "marker " << k;
    EXPECT_LT((seen - predicted).norm(), 1.0)
        << "marker " << k << " seen " << seen.transpose() << " predicted " << predicted.transpose();
    EXPECT_EQ(PixelAt(img, predicted), colours[k]) << "marker " << k;
    worst = std::max(worst, (seen - predicted).norm());
  }
  RecordProperty("worst_marker_error_px", std::to_string(worst));
  std::printf("worst marker projection error: %.3f px\n", worst);
}

TEST(SimCamera, DishCentreProjectsWhereTheDishAppears) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();  // default sensor noise on
  o.surface.dirt_patches = 0;
  SimPr2 sim(model, o);
  RgbImage img;
  ASSERT_TRUE(sim.GetCameraImage(&img));
  Eigen::Vector2d uv;
  ASSERT_TRUE(img.camera.Project(SurfacePoint(sim, {0, 0}), &uv));
  EXPECT_TRUE(DishWhite(Patch(img, uv))) << Patch(img, uv).transpose();
  // Just beyond the rim (on the far side from the hand) the basin shows, not the dish.
  const double a = sim.dish().depth / 2, b = sim.dish().width / 2;
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(1.25 * a, 0), Eigen::Vector2d(0, 1.25 * b),
                                    Eigen::Vector2d(0, -1.25 * b)}) {
    ASSERT_TRUE(img.camera.Project(SurfacePoint(sim, xy), &uv));
    ASSERT_TRUE(InImage(img, uv));
    EXPECT_FALSE(DishWhite(Patch(img, uv))) << xy.transpose() << ": " << Patch(img, uv).transpose();
  }
  // And the far rim, inside by 1 cm, is dish (the near wall hides the floor behind it).
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(a - 0.01, 0), Eigen::Vector2d(0, -b + 0.01)}) {
    ASSERT_TRUE(img.camera.Project(SurfacePoint(sim, xy), &uv));
    EXPECT_TRUE(DishWhite(Patch(img, uv))) << xy.transpose() << ": " << Patch(img, uv).transpose();
  }
}

TEST(SimCamera, DirtPixelsAppearWhereTheSurfaceIsDirty) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  RgbImage img;
  ASSERT_TRUE(sim.GetCameraImage(&img));
  const DirtCheck c = CheckDirt(sim, img);
  ASSERT_GT(c.dirty, 15);
  ASSERT_GT(c.clean, 100);
  EXPECT_GT(c.dirty_brown, 0.9 * c.dirty) << c.dirty_brown << " of " << c.dirty;
  // Without dirt on the surface the same pixels are dish-coloured, so the brown is the dirt.
  SimOptions o = Quiet();
  o.scene.camera.show_dirt = false;
  SimPr2 hidden(model, o);
  RgbImage img2;
  ASSERT_TRUE(hidden.GetCameraImage(&img2));
  const DirtCheck c2 = CheckDirt(hidden, img2);
  EXPECT_EQ(c2.dirty, c.dirty);
  EXPECT_LT(c2.dirty_brown, 0.05 * c2.dirty + 1);
  // Away from the dirt the overlay draws nothing: the clean cells look the same with and
  // without it (same scene, same noise stream). Most of them are plain dish white; the rest
  // lie in the arm's shadow or behind the gripper, in both images alike.
  EXPECT_GT(c.clean_white, 0.85 * c.clean) << c.clean_white << " of " << c.clean;
  EXPECT_EQ(c2.clean, c.clean);
  EXPECT_EQ(c2.clean_white, c.clean_white);
}

TEST(SimCamera, TiltingTheDishChangesTheImageAndTheDirtMovesWithIt) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Noiseless());
  RgbImage flat;
  ASSERT_TRUE(sim.GetCameraImage(&flat));
  Eigen::Vector2d uv_flat;
  ASSERT_TRUE(flat.camera.Project(SurfacePoint(sim, {0, 0.06}), &uv_flat));
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  ArmVector q = s.arm_position(Arm::kRight);
  q[6] += 0.5;  // roll the dish 0.5 rad about the gripper axis (its own x axis)
  sim.CommandArm(Arm::kRight, q, 1.0);
  sim.Wait(1.5);
  ASSERT_TRUE(sim.holding());
  RgbImage tilted;
  ASSERT_TRUE(sim.GetCameraImage(&tilted));
  MaybeDump(flat, "flat");
  MaybeDump(tilted, "tilted");
  // Same camera, different picture.
  EXPECT_LT((tilted.camera.pose.matrix() - flat.camera.pose.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(MeanAbsDiff(flat, tilted), 3.0);
  Eigen::Vector2d uv_tilted;
  ASSERT_TRUE(tilted.camera.Project(SurfacePoint(sim, {0, 0.06}), &uv_tilted));
  EXPECT_GT((uv_tilted - uv_flat).norm(), 3.0);
  // The dirt is drawn on the tilted surface: its cells still project onto brown pixels.
  const DirtCheck c = CheckDirt(sim, tilted);
  ASSERT_GT(c.dirty, 10);
  EXPECT_GT(c.dirty_brown, 0.85 * c.dirty) << c.dirty_brown << " of " << c.dirty;
}

TEST(SimCamera, WettedCellsLookBluerThanDryOnes) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Noiseless();
  o.surface.dirt_patches = 0;
  SimPr2 sim(model, o);
  // The left hand turns the faucet on, then the stream runs on the plate for 2 s.
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = sim.sink().handle;
  const IkResult r = SolveIk(model, Arm::kLeft, t, s.arm_position(Arm::kLeft));
  ASSERT_TRUE(r.ok()) << r.message;
  sim.CommandArm(Arm::kLeft, r.q, 2.0);
  sim.Wait(2.5);
  ASSERT_TRUE(sim.SetFaucet(true));
  sim.Wait(2.0);
  const DishSurface& surf = sim.surface();
  ASSERT_GT(surf.Coverage(), 0.01);  // the stream wets a ~2 cm radius disc in 2 s
  RgbImage img;
  ASSERT_TRUE(sim.GetCameraImage(&img));
  MaybeDump(img, "wet");
  // Blue minus red, averaged over visible wet and dry cells away from the rim.
  double wet = 0, dry = 0;
  int n_wet = 0, n_dry = 0;
  for (int i = 0; i < surf.grid(); ++i) {
    for (int j = 0; j < surf.grid(); ++j) {
      const Eigen::Vector2d c = surf.CellCenter(i, j);
      if (!surf.InOutline(i, j) || !sim.dish().Inside(1.15 * c.x(), 1.15 * c.y())) continue;
      Eigen::Vector2d uv;
      if (!img.camera.Project(SurfacePoint(sim, c), &uv) || !InImage(img, uv, 1)) continue;
      const Eigen::Vector3i p = PixelAt(img, uv);
      if (p.minCoeff() < 120) continue;  // under the arm or in its shadow
      (surf.Wet(i, j) ? wet : dry) += p.z() - p.x();
      ++(surf.Wet(i, j) ? n_wet : n_dry);
    }
  }
  ASSERT_GT(n_wet, 10);
  ASSERT_GT(n_dry, 10);
  EXPECT_GT(wet / n_wet, dry / n_dry + 10) << "wet " << wet / n_wet << " dry " << dry / n_dry;
}

int CountBrown(const RgbImage& img) {
  int n = 0;
  for (size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    n += Brownish({img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]});
  }
  return n;
}

TEST(SimCamera, TheDishHidesWhatIsBelowItAndItsDirtWhenTurnedOver) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Noiseless());
  // Markers 2 cm above and 2 cm below the plate's centre, on the same camera ray side.
  const Eigen::Isometry3d dish = sim.DishPose();
  const Eigen::Vector3d up = dish.linear().col(2);
  sim.SetCameraMarkers(
      {{dish.translation() + 0.02 * up + 0.03 * dish.linear().col(0), 0.004, {1, 0, 0}},
       {dish.translation() - 0.02 * up + 0.03 * dish.linear().col(0), 0.004, {0, 0, 1}}});
  RgbImage img;
  ASSERT_TRUE(sim.GetCameraImage(&img));
  Eigen::Vector2d c;
  int above = 0, below = 0;
  ColourCentroid(img, {255, 0, 0}, 40, &c, &above);
  ColourCentroid(img, {0, 0, 255}, 40, &c, &below);
  EXPECT_GT(above, 4);
  EXPECT_EQ(below, 0);
  sim.SetCameraMarkers({});
  // Rolled upside down (slowly, about the dish's own x axis) the dirty side faces the basin.
  ASSERT_TRUE(sim.GetCameraImage(&img));
  const int brown_up = CountBrown(img);
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  ArmVector q = s.arm_position(Arm::kRight);
  q[6] += M_PI;
  sim.CommandArm(Arm::kRight, q, 3.0);
  sim.Wait(3.5);
  ASSERT_TRUE(sim.holding());
  ASSERT_LT(sim.DishPose().linear().col(2).z(), -0.5);
  ASSERT_TRUE(sim.GetCameraImage(&img));
  MaybeDump(img, "flipped");
  const int brown_down = CountBrown(img);
  EXPECT_GT(brown_up, 200);
  EXPECT_LT(brown_down, 0.05 * brown_up) << brown_down << " vs " << brown_up;
}

TEST(SimCamera, TheSameSeedGivesTheSameImage) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();
  SimPr2 a(model, o), b(model, o);
  o.seed = 2;
  SimPr2 c(model, o);
  RgbImage ia, ib, ic, ia2;
  ASSERT_TRUE(a.GetCameraImage(&ia));
  ASSERT_TRUE(b.GetCameraImage(&ib));
  ASSERT_TRUE(c.GetCameraImage(&ic));
  EXPECT_EQ(ia.rgb, ib.rgb);
  EXPECT_NE(ia.rgb, ic.rgb);
  // A second frame of the same scene gets fresh noise.
  ASSERT_TRUE(a.GetCameraImage(&ia2));
  EXPECT_NE(ia.rgb, ia2.rgb);
}

TEST(SimCamera, SensorNoiseHasTheConfiguredStd) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Noiseless();
  SimPr2 clean(model, o);
  o.scene.camera.noise_std = 6.0;
  SimPr2 noisy(model, o);
  RgbImage ic, in;
  ASSERT_TRUE(clean.GetCameraImage(&ic));
  ASSERT_TRUE(noisy.GetCameraImage(&in));
  double sum = 0, sum2 = 0;
  long n = 0;
  for (size_t i = 0; i < ic.rgb.size(); ++i) {
    if (ic.rgb[i] < 30 || ic.rgb[i] > 225) continue;  // clipping would shrink the spread
    const double e = static_cast<double>(in.rgb[i]) - ic.rgb[i];
    sum += e;
    sum2 += e * e;
    ++n;
  }
  ASSERT_GT(n, 100000);
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(std, std::sqrt(36.0 + 1.0 / 12), 0.1);  // + rounding to 8 bits
}

TEST(SimCamera, OneFrameRendersInTensOfMilliseconds) {
  Pr2Model model({.torso_lift = 0.2});
  SimPr2 sim(model, Quiet());
  RgbImage img;
  ASSERT_TRUE(sim.GetCameraImage(&img));  // the first frame also makes the GL context
  double sum = 0, cpu = 0;
  const int n = 5;
  for (int k = 0; k < n; ++k) {
    sim.Wait(0.1);
    const std::clock_t c0 = std::clock();  // process CPU time: llvmpipe renders in threads
    ASSERT_TRUE(sim.GetCameraImage(&img));
    cpu += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    sum += sim.camera_render_seconds();
  }
  const double ms = 1e3 * sum / n;
  RecordProperty("ms_per_frame", std::to_string(ms));
  std::printf("head camera: %.1f ms wall, %.1f ms CPU per 320x240 frame (render + read + noise)\n",
              ms, 1e3 * cpu / n);
  EXPECT_LT(ms, 500.0);  // loose: a shared 2-core VM; ~25 ms measured
}

TEST(SimCamera, BowlDirtIsDrawnOnTheInnerFloor) {
  Pr2Model model({.torso_lift = 0.2});
  const DishSpec& bowl = FindDish("polygonal_bowl");  // 55 mm deep, walls
  ASSERT_TRUE(bowl.walls);
  SimOptions o = Quiet(bowl.name);
  o.surface.dirt_patches = 8;
  SimPr2 sim(model, o);
  RgbImage img;
  ASSERT_TRUE(sim.GetCameraImage(&img));
  MaybeDump(img, "bowl");
  const DirtCheck c = CheckDirt(sim, img);
  ASSERT_GT(c.dirty, 5) << bowl.name;
  // The near wall hides part of the floor from the head camera.
  EXPECT_GT(c.dirty_brown, 0.5 * c.dirty)
      << bowl.name << ": " << c.dirty_brown << " of " << c.dirty;
}

TEST(SimCamera, BadCameraOptionsAreErrorsNamingTheValue) {
  CameraOptions c;
  std::string error;
  EXPECT_TRUE(c.IsValid(&error)) << error;
  c.fovy = 4.0;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("camera.fovy = 4"), std::string::npos) << error;
  c = CameraOptions();
  c.width = 5;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("5 x 240"), std::string::npos) << error;
  c = CameraOptions();
  c.noise_std = -1;
  EXPECT_FALSE(c.IsValid(&error));
  EXPECT_NE(error.find("noise_std = -1"), std::string::npos) << error;
  Pr2Model model;
  SimOptions o = Quiet();
  o.scene.camera.noise_std = -1;
  EXPECT_THROW(SimPr2(model, o), std::invalid_argument);
  o = Quiet();
  o.box_latency = -0.5;
  try {
    SimPr2 sim(model, o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("box_latency = -0.5"), std::string::npos) << e.what();
  }
}

TEST(SimBox, TheBoxIsThePoseOneLatencyAgoStampedWithItsCaptureTime) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();
  o.box_noise_position = o.box_noise_angle = o.box_noise_size = 0;
  o.box_latency = 0.1;
  SimPr2 sim(model, o);
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  ArmVector q = s.arm_position(Arm::kRight);
  q[0] += 0.3;  // swing the dish sideways
  sim.CommandArm(Arm::kRight, q, 0.6);
  std::vector<std::pair<double, Eigen::Vector3d>> truth;
  for (int k = 0; k < 150; ++k) {  // 0.3 s
    sim.Step();
    truth.emplace_back(sim.Now(), sim.DishPose().translation());
  }
  ObjectBox box;
  ASSERT_TRUE(sim.GetObjectBox(&box));
  EXPECT_NEAR(box.stamp, sim.Now() - 0.1, 1e-9);
  // The step whose time is the stamp.
  const auto it = std::min_element(truth.begin(), truth.end(), [&](const auto& a, const auto& b) {
    return std::abs(a.first - box.stamp) < std::abs(b.first - box.stamp);
  });
  ASSERT_LT(std::abs(it->first - box.stamp), 1e-6);
  EXPECT_LT((box.position - it->second).norm(), 5e-4)
      << "moved " << (sim.DishPose().translation() - it->second).norm();
  // The dish really moved in the last 0.1 s, so the lag is visible.
  EXPECT_GT((sim.DishPose().translation() - it->second).norm(), 0.01);
  EXPECT_GT((box.position - sim.DishPose().translation()).norm(), 0.01);
  // Exact size when size noise is off.
  EXPECT_NEAR(box.size.x(), sim.dish().depth, 1e-12);
  // Without latency the box is the live pose.
  SimOptions o0 = o;
  o0.box_latency = 0;
  SimPr2 live(model, o0);
  ASSERT_TRUE(live.GetObjectBox(&box));
  EXPECT_DOUBLE_EQ(box.stamp, live.Now());
  EXPECT_LT((box.position - live.DishPose().translation()).norm(), 1e-12);
}

TEST(SimBox, RecognisedSizeScattersAroundTheTrueSize) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();
  o.box_noise_size = 0.003;
  SimPr2 sim(model, o);
  const Eigen::Vector3d truth(sim.dish().depth, sim.dish().width, sim.dish().height);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    ObjectBox box;
    ASSERT_TRUE(sim.GetObjectBox(&box));
    const Eigen::Vector3d e = box.size - truth;
    sum += e;
    sum2 += e.cwiseProduct(e);
  }
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Vector3d std = (sum2 / n - mean.cwiseProduct(mean)).cwiseSqrt();
  // depth and width are large; the plate's height (~2 cm) is also far from the 1 mm floor.
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(mean[a], 0.0, 3e-4) << a;
    EXPECT_NEAR(std[a], 0.003, 3e-4) << a;
  }
}

TEST(SimBox, TakingImagesAndBoxesLeavesThePhysicsUnchanged) {
  Pr2Model model({.torso_lift = 0.2});
  SimOptions o = Quiet();
  o.effort_noise = 0.1;  // the scene's stream is in use
  SimPr2 a(model, o), b(model, o);
  for (int k = 0; k < 4; ++k) {
    RgbImage img;
    ObjectBox box;
    ASSERT_TRUE(a.GetCameraImage(&img));
    ASSERT_TRUE(a.GetObjectBox(&box));
    a.Wait(0.05);
    b.Wait(0.05);
  }
  JointState sa, sb;
  ASSERT_TRUE(a.ReadJointState(&sa));
  ASSERT_TRUE(b.ReadJointState(&sb));
  EXPECT_EQ(sa.effort, sb.effort);
  EXPECT_EQ(a.DishPose().matrix(), b.DishPose().matrix());
}

}  // namespace
}  // namespace assistopt::robot::sim
