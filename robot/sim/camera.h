// The simulated PR2 head camera: MuJoCo's own offscreen renderer, headless through OSMesa
// (Mesa's software GL), from a camera fixed in the scene's MJCF (scene.h writes it from
// CameraOptions). The image is a real perspective view: occlusion by the arms, sponge
// and basin, the headlight and a light above the sink with shadows. The dish's dirt and
// wetness, which live on the DishSurface grid, are added as visual-only flat rectangles on
// the dish's upper surface at its current pose, so they tilt, foreshorten and hide with it.
//
// Conventions (robot/camera_model.h): MuJoCo cameras look along their -z with +y up, so
// the optical frame (x right, y down, z forward) is  optical = mujoco_camera * diag(1, -1, -1).
// Intrinsics follow from fovy and the image size (CameraIntrinsics::FromFovy).
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "core/random.h"
#include "robot/pr2_driver.h"
#include "robot/pr2_model.h"
#include "robot/sim/dish_surface.h"

struct mjModel_;
struct mjData_;

namespace assistopt::robot::sim {

struct CameraOptions {
  int width = 320;  // pixels
  int height = 240;
  // Vertical field of view, rad. 45 deg: about the PR2 Kinect's RGB camera (43-45 deg);
  // at ~0.7 m the 40 x 44 cm basin fills most of the frame.
  double fovy = 0.785398;
  // Optical centre in torso_lift_link (so it rides with the torso): head_pan joint at
  // (-0.01707, 0, 0.38145), head_tilt 0.068 ahead of it (pr2_description), the camera
  // ~6 cm ahead and ~3 cm above the tilt axis with the head tilted down. For torso 0.2 m
  // this is (0.08, 0, 1.40) in base_footprint.
  Eigen::Vector3d eye_in_torso{0.13, 0.0, 0.41};
  // Point the head looks at, base_footprint (pan/tilt fixed): the held dish's nominal
  // position over the basin.
  Eigen::Vector3d target{0.58, -0.09, 0.86};
  double noise_std = 2.0;        // per-pixel Gaussian sensor noise, std in 8-bit levels (0: none)
  bool show_dirt = true;         // brown rectangles on dirty cells
  bool show_water = true;        // blue tint on wetted cells
  int shadow_size = 1024;        // shadow map texture size (MJCF quality/shadowsize), pixels
  int multisamples = 0;          // anti-aliasing samples (quality/offsamples); 4 costs ~1.7x
  int max_overlay_geoms = 3000;  // bound on the dirt/water rectangles (row runs of cells)
  bool IsValid(std::string* error) const;
};

// The optical-frame pose in base_footprint the MJCF camera gets for this model's torso.
Eigen::Isometry3d HeadCameraPose(const Pr2Model& model, const CameraOptions& options);

// A visual-only sphere drawn into the image (tests, debugging), unlit colour.
struct CameraMarker {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // base_footprint, m
  double radius = 0.005;                               // m
  Eigen::Vector3d rgb{1, 0, 0};                        // in [0, 1]
};

// Owns one OSMesa context, the MuJoCo visual scene and the GPU-side (here: Mesa) context
// for one model. Not thread-safe; each Render makes its own context current.
class HeadCamera {
 public:
  // `camera_name`: the MJCF camera. Throws std::runtime_error when OSMesa or MuJoCo's
  // renderer cannot start (the message names the failing call) or the camera is missing.
  HeadCamera(const mjModel_* model, const CameraOptions& options,
             const std::string& camera_name = "head_camera");
  ~HeadCamera();
  HeadCamera(const HeadCamera&) = delete;
  HeadCamera& operator=(const HeadCamera&) = delete;

  // Renders the scene in `data` (kinematics must be current), with the surface's dirt and
  // water on the dish at `dish_pose` (base_footprint) and the markers. Fills rgb, width,
  // height and camera (from MuJoCo's camera pose and fovy); stamp is left to the caller.
  void Render(mjData_* data, const DishSurface& surface, const Eigen::Isometry3d& dish_pose,
              const std::vector<CameraMarker>& markers, RgbImage* image);
  // Overlay rectangles added in the last Render (dirt/water runs), and whether the bound
  // cut any.
  int overlay_geoms() const;
  bool overlay_truncated() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Adds N(0, std^2) to every channel of every pixel (rounded, clamped to 0..255).
void AddSensorNoise(double std, core::Rng* rng, RgbImage* image);

}  // namespace assistopt::robot::sim
