#include "robot/camera_model.h"

#include <gtest/gtest.h>

namespace assistopt::robot {
namespace {

CameraModel HeadCamera() {
  CameraModel cam;
  cam.intrinsics = CameraIntrinsics::FromFovy(320, 240, 0.8);
  cam.pose = LookAt({0.1, 0.0, 1.5}, {0.6, -0.05, 0.9});
  return cam;
}

TEST(CameraModel, ProjectsTheLookAtTargetToThePrincipalPoint) {
  const CameraModel cam = HeadCamera();
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.Project({0.6, -0.05, 0.9}, &px));
  EXPECT_NEAR(px.x(), 160.0, 1e-9);
  EXPECT_NEAR(px.y(), 120.0, 1e-9);
}

TEST(CameraModel, ImageUpIsWorldUpAndRightIsRight) {
  const CameraModel cam = HeadCamera();
  Eigen::Vector2d centre, higher, right;
  ASSERT_TRUE(cam.Project({0.6, -0.05, 0.9}, &centre));
  ASSERT_TRUE(cam.Project({0.6, -0.05, 1.0}, &higher));
  ASSERT_TRUE(cam.Project({0.6, -0.15, 0.9}, &right));  // -y is the camera's right
  EXPECT_LT(higher.y(), centre.y());
  EXPECT_GT(right.x(), centre.x());
}

TEST(CameraModel, RayThroughAProjectedPointHitsItsPlaneAtThePoint) {
  const CameraModel cam = HeadCamera();
  const Eigen::Vector3d p(0.65, 0.03, 0.95);
  Eigen::Vector2d px;
  ASSERT_TRUE(cam.Project(p, &px));
  Eigen::Vector3d hit;
  ASSERT_TRUE(cam.IntersectPlane(px, p, Eigen::Vector3d(0.1, 0.2, 1).normalized(), &hit));
  EXPECT_LT((hit - p).norm(), 1e-9);
}

TEST(CameraModel, PointsBehindTheCameraDoNotProject) {
  const CameraModel cam = HeadCamera();
  Eigen::Vector2d px;
  EXPECT_FALSE(cam.Project({-0.5, 0.0, 2.0}, &px));
}

TEST(CameraModel, BadIntrinsicsAreErrorsNamingThem) {
  CameraModel cam = HeadCamera();
  cam.intrinsics.fx = 0;
  std::string error;
  EXPECT_FALSE(cam.IsValid(&error));
  EXPECT_NE(error.find("fx = 0"), std::string::npos) << error;
}

}  // namespace
}  // namespace assistopt::robot
