// A scripted Pr2Driver for tests: the state is whatever the test sets, commands are
// recorded (after the base class clamped them), the clock moves only on Wait().
#pragma once

#include <vector>

#include "robot/pr2_driver.h"

namespace assistopt::robot {

class FakeDriver final : public Pr2Driver {
 public:
  struct Command {
    Arm arm;
    ArmVector target;
    double duration;
    double time;
  };

  explicit FakeDriver(const Pr2Model& model, const DriverOptions& options = {});

  void SetJointState(const JointState& state) { state_ = state; }
  void SetObjectBox(const ObjectBox& box) { box_ = box; }
  // If true, commanded targets become the joint state at once (stamped now).
  void set_track_commands(bool track) { track_commands_ = track; }
  const std::vector<Command>& commands() const { return commands_; }
  bool faucet_on() const { return faucet_on_; }
  bool gripper_open(Arm arm) const { return gripper_open_[static_cast<int>(arm)]; }

  bool GetObjectBox(ObjectBox* box, std::string* error) override;
  bool GetCameraImage(RgbImage* image, std::string* error) override;
  bool SetFaucet(bool on) override;
  bool SetGripper(Arm arm, bool open) override;
  double Now() const override { return now_; }
  void Wait(double seconds) override { now_ += seconds; }

 protected:
  JointState LatestJointState() override { return state_; }
  void SendArmCommand(Arm arm, const ArmVector& target, double duration) override;

 private:
  JointState state_;
  ObjectBox box_;
  std::vector<Command> commands_;
  bool track_commands_ = false;
  bool faucet_on_ = false;
  bool gripper_open_[2] = {false, false};
  double now_ = 0.0;
};

}  // namespace assistopt::robot
