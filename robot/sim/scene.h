// The washing scene as MJCF, generated from the PR2 numbers (pr2_model.h) and a dish
// spec: fixed base and torso, two 7-DOF arms with primitive geoms (capsules, boxes;
// link masses and centres of mass from pr2_description, approximate inertias), the
// grippers, a sink basin with a faucet (spout + handle), a sponge in the left hand
// and the dish as a free body. Only dish, sponge, basin and faucet collide.
#pragma once

#include <Eigen/Core>
#include <string>

#include "robot/pr2_model.h"
#include "robot/sim/camera.h"
#include "robot/sim/dishes.h"

namespace assistopt::robot::sim {

// Fixed geometry of the sink, in base_footprint (m).
struct SinkLayout {
  Eigen::Vector2d basin_center{0.62, -0.06};  // inner centre, xy
  Eigen::Vector2d basin_half{0.20, 0.22};     // inner half extents, xy (a 40 x 44 cm basin)
  double rim_z = 0.74;                        // top of the basin walls
  double floor_z = 0.52;                      // basin floor
  Eigen::Vector3d spout{0.62, -0.08, 1.06};   // where the water leaves the faucet
  Eigen::Vector3d handle{0.70, 0.10, 1.08};   // faucet handle; the left hand toggles it here
  double handle_reach = 0.06;                 // left tool frame within this of the handle
};

// Sponge held by the left gripper: a box, pressing face at tool + x * kSpongeFace.
struct SpongeGeometry {
  double half_thickness = 0.02;  // along the left tool x, m
  double half_length = 0.045;    // along tool y
  double half_width = 0.03;      // along tool z
  double center_x = 0.02;        // centre at tool + (center_x, 0, 0)
  double mass = 0.03;            // kg
  double face() const { return center_x + half_thickness; }
};

struct SceneOptions {
  double timestep = 0.002;           // s, physics step
  std::string dish = "round_plate";  // DishTable() name
  SinkLayout sink;
  SpongeGeometry sponge;
  // Reflected motor/gear inertia per joint (kg m^2): not published; chosen so the PR2 PD
  // gains are stable at the time step.
  ArmVector armature = (ArmVector() << 0.1, 0.1, 0.05, 0.05, 0.03, 0.02, 0.02).finished();
  CameraOptions camera;  // the head camera "head_camera" and the offscreen buffer size
  bool IsValid(std::string* error) const;
};

// MJCF text of the scene. Body names: {r,l}_<link>; joints: the PR2 joint names;
// the dish body "dish" (free joint "dish_free", geoms "dish_*", group 1), the sponge
// geom "sponge" on l_wrist_roll_link, sites "{r,l}_gripper_tool_frame", the fixed camera
// "head_camera" (HeadCameraPose), a floor, the light "sink_light" above the basin and a
// headlight (visual only: none of them collides or is hit by the water rays).
std::string BuildSceneXml(const Pr2Model& model, const SceneOptions& options);

}  // namespace assistopt::robot::sim
