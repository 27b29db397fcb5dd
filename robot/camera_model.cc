#include "robot/camera_model.h"

#include <cmath>
#include <sstream>

namespace assistopt::robot {

CameraIntrinsics CameraIntrinsics::FromFovy(int width, int height, double fovy) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fy = 0.5 * height / std::tan(0.5 * fovy);
  k.fx = k.fy;
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

bool CameraIntrinsics::IsValid(std::string* error) const {
  std::ostringstream m;
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
    m << "camera size " << width << " x " << height << " is outside 1..8192";
  } else if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0)) {
    m << "camera focal lengths fx = " << fx << ", fy = " << fy << " must be finite and > 0";
  } else if (!(std::isfinite(cx) && std::isfinite(cy))) {
    m << "camera principal point (" << cx << ", " << cy << ") must be finite";
  } else {
    return true;
  }
  if (error) *error = m.str();
  return false;
}

bool CameraModel::IsValid(std::string* error) const {
  if (!intrinsics.IsValid(error)) return false;
  const Eigen::Matrix3d r = pose.linear();
  if (!pose.matrix().allFinite() ||
      !(r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-6)) {
    if (error) *error = "camera pose is not a finite rigid transform";
    return false;
  }
  return true;
}

bool CameraModel::Project(const Eigen::Vector3d& point, Eigen::Vector2d* pixel) const {
  const Eigen::Vector3d c = pose.inverse() * point;
  if (!(c.z() > 1e-9)) return false;
  *pixel = Eigen::Vector2d(intrinsics.fx * c.x() / c.z() + intrinsics.cx,
                           intrinsics.fy * c.y() / c.z() + intrinsics.cy);
  return true;
}

Eigen::Vector3d CameraModel::Ray(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector3d c((pixel.x() - intrinsics.cx) / intrinsics.fx,
                          (pixel.y() - intrinsics.cy) / intrinsics.fy, 1.0);
  return (pose.linear() * c).normalized();
}

bool CameraModel::IntersectPlane(const Eigen::Vector2d& pixel, const Eigen::Vector3d& plane_point,
                                 const Eigen::Vector3d& plane_normal, Eigen::Vector3d* hit) const {
  const Eigen::Vector3d d = Ray(pixel);
  const double denom = plane_normal.dot(d);
  if (std::abs(denom) < 1e-9) return false;
  const double t = plane_normal.dot(plane_point - origin()) / denom;
  if (!(t > 0)) return false;
  *hit = origin() + t * d;
  return true;
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);  // right: forward x up, so image up (-y) follows `up`
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = x;
  pose.linear().col(1) = y;
  pose.linear().col(2) = z;
  pose.translation() = eye;
  return pose;
}

}  // namespace assistopt::robot
