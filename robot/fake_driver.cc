#include "robot/fake_driver.h"

namespace assistopt::robot {

FakeDriver::FakeDriver(const Pr2Model& model, const DriverOptions& options)
    : Pr2Driver(model, options) {}

bool FakeDriver::GetObjectBox(ObjectBox* box, std::string* error) {
  if (box_.stamp < 0) {
    if (error) *error = "no object box set";
    return false;
  }
  *box = box_;
  return true;
}

bool FakeDriver::GetCameraImage(RgbImage* image, std::string*) {
  image->width = 4;
  image->height = 4;
  image->rgb.assign(4 * 4 * 3, 128);
  return true;
}

bool FakeDriver::SetFaucet(bool on) {
  faucet_on_ = on;
  return true;
}

bool FakeDriver::SetGripper(Arm arm, bool open) {
  gripper_open_[static_cast<int>(arm)] = open;
  return true;
}

void FakeDriver::SendArmCommand(Arm arm, const ArmVector& target, double duration) {
  commands_.push_back({arm, target, duration, now_});
  if (track_commands_) {
    state_.position.segment<kArmDof>(7 * static_cast<int>(arm)) = target;
    state_.stamp = now_;
  }
}

}  // namespace assistopt::robot
