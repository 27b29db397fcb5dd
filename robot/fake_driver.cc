#include "robot/fake_driver.h"

namespace assistopt::robot {

FakeDriver::FakeDriver(const Pr2Model& model, const DriverOptions& options)
    : Pr2Driver(model, options) {}

JointState FakeDriver::LatestJointState() {
  if (live_state_) state_.stamp = now_;
  return state_;
}

bool FakeDriver::ReadObjectBox(ObjectBox* box, std::string* error) {
  if (box_.stamp < 0) {
    *error = "no object box set";
    return false;
  }
  if (live_box_) box_.stamp = now_;
  *box = box_;
  return true;
}

bool FakeDriver::ReadCameraImage(RgbImage* image, std::string*) {
  if (have_image_) {
    *image = image_;
    return true;
  }
  image->width = 4;
  image->height = 4;
  image->rgb.assign(4 * 4 * 3, 128);
  image->stamp = now_;
  return true;
}

bool FakeDriver::WriteFaucet(bool on, std::string* error) {
  if (!faucet_works_) {
    *error = "the fake faucet is broken";
    return false;
  }
  faucet_on_ = on;
  return true;
}

bool FakeDriver::WriteGripper(Arm arm, bool open, std::string* error) {
  if (!gripper_works_) {
    *error = "the fake gripper is broken";
    return false;
  }
  gripper_open_[static_cast<int>(arm)] = open;
  return true;
}

bool FakeDriver::SendArmCommand(Arm arm, const ArmVector& target, double duration,
                                std::string* error) {
  if (!refuse_commands_.empty()) {
    *error = refuse_commands_;
    return false;
  }
  commands_.push_back({arm, target, duration, now_});
  if (track_commands_) {
    // Kept as sent: continuous joints accumulate, as on the robot.
    state_.position.segment<kArmDof>(7 * static_cast<int>(arm)) = target;
    state_.stamp = now_;
  }
  return true;
}

}  // namespace assistopt::robot
