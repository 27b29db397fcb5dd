// The project's generated control_msgs must match the robot's byte for byte: their MD5
// sums are the ones in docs/pr2_interface.md sec. 1.3 (cross-checked there).
#include <control_msgs/FollowJointTrajectoryAction.h>
#include <control_msgs/JointTolerance.h>
#include <gtest/gtest.h>

#include <string>

namespace {

template <class M>
std::string Md5() {
  return ros::message_traits::MD5Sum<M>::value();
}

TEST(ControlMsgs, Md5SumsMatchTheRobots) {
  EXPECT_EQ(Md5<control_msgs::FollowJointTrajectoryGoal>(), "69636787b6ecbde4d61d711979bc7ecb");
  EXPECT_EQ(Md5<control_msgs::FollowJointTrajectoryActionGoal>(),
            "cff5c1d533bf2f82dd0138d57f4304bb");
  EXPECT_EQ(Md5<control_msgs::FollowJointTrajectoryResult>(), "493383b18409bfb604b4e26c676401d2");
  EXPECT_EQ(Md5<control_msgs::FollowJointTrajectoryFeedback>(), "10817c60c2486ef6b33e97dcd87f4474");
  EXPECT_EQ(Md5<control_msgs::FollowJointTrajectoryAction>(), "bc4f9b743838566551c0390c65f1a248");
  EXPECT_EQ(Md5<control_msgs::JointTolerance>(), "f544fe9c16cf04547e135dd6063ff5be");
  EXPECT_EQ(
      std::string(
          ros::message_traits::DataType<control_msgs::FollowJointTrajectoryActionGoal>::value()),
      "control_msgs/FollowJointTrajectoryActionGoal");
}

TEST(ControlMsgs, ResultCodesAreTheControllers) {
  using R = control_msgs::FollowJointTrajectoryResult;
  EXPECT_EQ(R::SUCCESSFUL, 0);
  EXPECT_EQ(R::INVALID_JOINTS, -2);
  EXPECT_EQ(R::GOAL_TOLERANCE_VIOLATED, -5);
}

}  // namespace
