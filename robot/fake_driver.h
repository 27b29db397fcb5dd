// A scripted Pr2Driver for tests: the state is whatever the test sets, commands are
// recorded (after the base class checked and clamped them), the clock moves only on
// Wait(), and each backend hook can be told to fail.
#pragma once

#include <string>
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
  // The image GetCameraImage returns; by default a 4 x 4 grey one stamped now.
  void SetCameraImage(const RgbImage& image) {
    image_ = image;
    have_image_ = true;
  }
  // If true, commanded targets become the joint state at once (stamped now).
  void set_track_commands(bool track) { track_commands_ = track; }
  // If true, the state / the box is stamped now at every read, as from a robot that
  // keeps publishing it unchanged (otherwise it goes stale as the clock moves).
  void set_live_state(bool live) { live_state_ = live; }
  void set_live_box(bool live) { live_box_ = live; }
  // Non-empty: the backend refuses every command with this reason (like the ROS safe stop).
  void set_refuse_commands(const std::string& reason) { refuse_commands_ = reason; }
  // False: SetFaucet / SetGripper report that nothing happened.
  void set_faucet_works(bool works) { faucet_works_ = works; }
  void set_gripper_works(bool works) { gripper_works_ = works; }
  const std::vector<Command>& commands() const { return commands_; }
  // Commands the driver's own checks refused, as told to the backend.
  const std::vector<std::string>& refusals() const { return refusals_; }
  bool faucet_on() const { return faucet_on_; }
  bool gripper_open(Arm arm) const { return gripper_open_[static_cast<int>(arm)]; }

  double Now() const override { return now_; }
  void Wait(double seconds) override { now_ += seconds; }

 protected:
  JointState LatestJointState() override;
  bool SendArmCommand(Arm arm, const ArmVector& target, double duration,
                      std::string* error) override;
  void OnCommandRefused(Arm, const std::string& reason) override { refusals_.push_back(reason); }
  bool ReadObjectBox(ObjectBox* box, std::string* error) override;
  bool ReadCameraImage(RgbImage* image, std::string* error) override;
  bool WriteFaucet(bool on, std::string* error) override;
  bool WriteGripper(Arm arm, bool open, std::string* error) override;

 private:
  JointState state_;
  ObjectBox box_;
  RgbImage image_;
  bool have_image_ = false;
  std::vector<Command> commands_;
  std::vector<std::string> refusals_;
  std::string refuse_commands_;
  bool track_commands_ = false;
  bool live_state_ = false;
  bool live_box_ = false;
  bool faucet_works_ = true;
  bool gripper_works_ = true;
  bool faucet_on_ = false;
  bool gripper_open_[2] = {false, false};
  double now_ = 0.0;
};

}  // namespace assistopt::robot
