// A pinhole camera (the PR2's head camera, or the simulator's): intrinsics from a
// camera_info message and the optical frame's pose in base_footprint from tf.
// Optical frame as ROS's REP 103 "_optical" frames: x right, y down, z forward.
//   pixel (u, v) = (fx X/Z + cx, fy Y/Z + cy),  (X, Y, Z) = pose^-1 * p_base
// (u, v) are continuous pixel coordinates: the centre of the top-left pixel is (0.5, 0.5).
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace assistopt::robot {

struct CameraIntrinsics {
  int width = 0, height = 0;  // pixels
  double fx = 0, fy = 0;      // pixels (focal length / pixel size)
  double cx = 0, cy = 0;      // pixels, principal point
  // A camera with vertical field of view `fovy` (rad) and square pixels, centred.
  static CameraIntrinsics FromFovy(int width, int height, double fovy);
  bool IsValid(std::string* error) const;
};

struct CameraModel {
  CameraIntrinsics intrinsics;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // optical frame in base_footprint

  bool IsValid(std::string* error) const;
  // Pixel of a base_footprint point; false when the point is not in front of the camera.
  bool Project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const;
  // Unit direction (base_footprint) of the ray through a pixel, from origin().
  Eigen::Vector3d Ray(const Eigen::Vector2d& pixel) const;
  Eigen::Vector3d origin() const { return pose.translation(); }
  // Where the ray through `pixel` meets the plane {x : n.(x - point) = 0}; false when it
  // is parallel to the plane or the plane is behind the camera.
  bool IntersectPlane(const Eigen::Vector2d& pixel, const Eigen::Vector3d& plane_point,
                      const Eigen::Vector3d& plane_normal, Eigen::Vector3d* hit) const;
};

// An optical-frame pose at `eye` looking at `target`, image "up" as close to `up` as the
// view allows (the camera's -y axis).
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace assistopt::robot
