// The ROS 1 backend against a real rosmaster on loopback and the simulator node.
// Every test case starts its own master (free port) and node; both are stopped by RAII.
#include "robot/ros/ros_driver.h"

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <ros/topic.h>
#include <sensor_msgs/JointState.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <algorithm>
#include <atomic>
#include <iostream>
#include <mutex>
#include <set>

#ifdef ASSISTOPT_ROS_ACTION
#include <actionlib/client/simple_action_client.h>
#include <control_msgs/FollowJointTrajectoryAction.h>
#endif

#include "robot/sim/sim_pr2.h"
#include "robot/washing/trajectories.h"
#include "tests/robot_ros/ros_test_driver.h"
#include "tests/robot_ros/ros_test_util.h"

namespace assistopt::robot::ros1 {
namespace {

using testing::Process;
using testing::RosTestEnv;
using testing::Seconds;

using testing::TestConfig;
const Pr2Model& Model() { return testing::NodeModel(); }

std::unique_ptr<RosPr2Driver> ConnectOrFail(Process& sim, const RosConfig& config) {
  std::string error;
  auto d = RosPr2Driver::Connect(Model(), config, &error);
  EXPECT_TRUE(d) << error << "\n--- sim log ---\n" << sim.Log();
  return d;
}

// Waits (bounded) until `done` holds.
template <class F>
bool WaitFor(F done, double timeout) {
  const double t0 = Seconds();
  while (!done()) {
    if (Seconds() - t0 > timeout) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Records what the node says it did with each command (<command>/echo).
class EchoListener {
 public:
  explicit EchoListener(const std::string& topic) {
    ros::NodeHandle nh;
    sub_ = nh.subscribe<trajectory_msgs::JointTrajectory>(
        topic, 64,
        [this](const trajectory_msgs::JointTrajectory::ConstPtr& m) {
          std::lock_guard<std::mutex> lock(mutex_);
          received_.push_back({Seconds(), *m});
        },
        ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
    spinner_.start();
  }
  ~EchoListener() { spinner_.stop(); }
  bool Connected(double timeout) {
    return WaitFor([&] { return sub_.getNumPublishers() > 0; }, timeout);
  }
  std::vector<std::pair<double, trajectory_msgs::JointTrajectory>> received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }
  size_t count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_.size();
  }

 private:
  ros::AsyncSpinner spinner_{1};
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::vector<std::pair<double, trajectory_msgs::JointTrajectory>> received_;
};

TEST(RosDriver, FollowsACommandedTrajectory) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  const double t_start = Seconds();
  Process& sim = env.StartSim({"--no-person"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  std::cout << "rosmaster ready after " << env.master_seconds() << " s; node started and driver "
            << "connected after " << Seconds() - t_start << " s\n";
  JointState s0;
  std::string error;
  ASSERT_TRUE(d->ReadJointState(&s0, &error)) << error;
  const ArmVector q0 = s0.arm_position(Arm::kRight);
  ArmVector target = q0;
  target[0] += 0.2;   // shoulder pan
  target[1] -= 0.15;  // shoulder lift (raise)
  target[3] += 0.2;   // elbow flex (unbend)
  target = Model().ClampPosition(Arm::kRight, target);
  const CommandReport r = d->CommandArm(Arm::kRight, target, 1.0);
  EXPECT_FALSE(r.position_clamped || r.velocity_clamped);
  const double before = d->Now();
  d->Wait(0.5);
  JointState mid;
  ASSERT_TRUE(d->ReadJointState(&mid, &error)) << error;
  // The stream between the two reads, as the sampled labeller's recorder takes it: every
  // /joint_states of the half second (the node publishes at its state_rate, 100 Hz), in order.
  std::vector<JointState> stream;
  ASSERT_TRUE(d->ReadJointStatesSince(before, &stream, &error)) << error;
  EXPECT_GE(stream.size(), 25u);
  for (size_t i = 1; i < stream.size(); ++i) EXPECT_GT(stream[i].stamp, stream[i - 1].stamp);
  ASSERT_FALSE(stream.empty());
  EXPECT_GT(stream.front().stamp, before);
  EXPECT_LE(stream.back().stamp, mid.stamp + 1e-9);
  // Moving along the command: the shoulder pan moves within the window.
  EXPECT_GT(std::abs(stream.back().position[0] - stream.front().position[0]), 0.01);
  // Half-way along the cubic: about half of the way there.
  for (int j : {0, 1, 3}) {
    const double frac = (mid.position[j] - q0[j]) / (target[j] - q0[j]);
    EXPECT_GT(frac, 0.2) << j;
    EXPECT_LT(frac, 0.8) << j;
  }
  d->Wait(1.5);
  JointState s;
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  const ArmVector err = s.arm_position(Arm::kRight) - target;
  EXPECT_LT(err.cwiseAbs().maxCoeff(), 0.02) << err.transpose();
  EXPECT_LT((s.arm_position(Arm::kLeft) - s0.arm_position(Arm::kLeft)).cwiseAbs().maxCoeff(), 0.02);
  EXPECT_GT(d->stats().states_received, 150);  // ~100 Hz over > 2 s
  EXPECT_FALSE(d->stopped()) << d->stop_reason();
}

TEST(RosDriver, MapsShuffledJointStatesByName) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person", "--shuffle-joints"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  // The raw messages list every PR2 joint, in a new order each time.
  const auto m1 =
      ros::topic::waitForMessage<sensor_msgs::JointState>("/joint_states", ros::Duration(2.0));
  const auto m2 =
      ros::topic::waitForMessage<sensor_msgs::JointState>("/joint_states", ros::Duration(2.0));
  ASSERT_TRUE(m1 && m2);
  EXPECT_GT(m1->name.size(), 30u);
  EXPECT_NE(m1->name, m2->name);
  // Distinct targets for all 14 joints; each must come back on its own index.
  JointState s0;
  std::string error;
  ASSERT_TRUE(d->ReadJointState(&s0, &error)) << error;
  ArmVector tr = s0.arm_position(Arm::kRight), tl = s0.arm_position(Arm::kLeft);
  for (int j = 0; j < kArmDof; ++j) {
    tr[j] += (j % 2 ? -1 : 1) * 0.03 * (j + 1);
    tl[j] += (j % 2 ? 1 : -1) * 0.025 * (j + 1);
  }
  tr = Model().ClampPosition(Arm::kRight, tr);
  tl = Model().ClampPosition(Arm::kLeft, tl);
  d->CommandArm(Arm::kRight, tr, 0.8);
  d->CommandArm(Arm::kLeft, tl, 0.8);
  d->Wait(2.0);
  JointState s;
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  EXPECT_LT((s.arm_position(Arm::kRight) - tr).cwiseAbs().maxCoeff(), 0.02)
      << (s.arm_position(Arm::kRight) - tr).transpose();
  const ArmVector left = Model().UnwrapNear(Arm::kLeft, s.arm_position(Arm::kLeft), tl);
  EXPECT_LT((left - tl).cwiseAbs().maxCoeff(), 0.02) << (left - tl).transpose();
  // And a raw message read by name agrees with the driver (the arms are at rest).
  const auto m3 =
      ros::topic::waitForMessage<sensor_msgs::JointState>("/joint_states", ros::Duration(2.0));
  ASSERT_TRUE(m3);
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  for (int i = 0; i < kNumArmJoints; ++i) {
    const auto it = std::find(m3->name.begin(), m3->name.end(), d->config().joint_names[i]);
    ASSERT_NE(it, m3->name.end());
    EXPECT_NEAR(m3->position[it - m3->name.begin()], s.position[i], 2e-3) << i;
  }
  EXPECT_EQ(d->stats().states_rejected, 0);
}

TEST(RosDriver, EpisodeOverRosMatchesTheInProcessOne) {
  // A 12-step rinse (6 s at 2 Hz), round plate, seed 3, no simulated person.
  washing::RinseOptions ro;
  ro.steps = 12;
  ro.seed = 3;
  ro.object = "round_plate";
  ro.frames = 0;
  // A gentle sway: every target inside the IK branch's reach, so the comparison measures
  // the transport, not which side of the reach edge a near-miss target fell on (the tracking
  // IK holds or approaches such a target: a 0.07 rad one-step difference under load).
  ro.roll_min = 0.1;
  ro.roll_max = 0.2;
  ro.pitch_min = 0.05;
  ro.pitch_max = 0.15;
  sim::SimOptions so;
  so.seed = 3;
  so.object = "round_plate";
  so.person.enabled = false;
  sim::SimPr2 local(Model(), so);
  washing::SinkGeometry sink;
  sink.spout = local.sink().spout;
  sink.handle = local.sink().handle;
  const washing::EpisodeRecord a = washing::RunRinse(local, sink, ro);

  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person", "--seed", "3", "--object", "round_plate"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  d->Wait(0.3);  // a box and a fresh state
  const double t0 = Seconds();
  const washing::EpisodeRecord b = washing::RunRinse(*d, sink, ro);
  const double wall = Seconds() - t0;

  const core::Layout layout = core::Layout::Washing();
  ASSERT_EQ(a.episode.x.rows(), b.episode.x.rows());
  const Eigen::MatrixXd du =
      a.episode.x.middleCols(layout.u().begin, 14) - b.episode.x.middleCols(layout.u().begin, 14);
  const Eigen::MatrixXd de = a.episode.x.middleCols(layout.s_robot().begin, 14) -
                             b.episode.x.middleCols(layout.s_robot().begin, 14);
  const Eigen::MatrixXd db = a.episode.x.middleCols(layout.s_obj().begin, 3) -
                             b.episode.x.middleCols(layout.s_obj().begin, 3);
  const double u_max = du.cwiseAbs().maxCoeff();
  for (int k = 0; k < du.rows() && u_max >= 0.08; ++k) {  // details on failure
    Eigen::Index j;
    const double m = du.row(k).cwiseAbs().maxCoeff(&j);
    std::cout << "step " << k << " t " << a.times[k] << " / " << b.times[k] - b.times[0]
              << " max |du| " << m << " joint " << j << " effort max "
              << de.row(k).cwiseAbs().maxCoeff() << "\n";
  }
  const double e_rms = std::sqrt(de.squaredNorm() / de.size());
  const double e_max = de.cwiseAbs().maxCoeff();
  const double b_max = db.cwiseAbs().maxCoeff();
  std::cout << "episode over ROS vs in-process: joint angles max |du| = " << u_max
            << " rad, effort rms = " << e_rms << " max = " << e_max
            << " N m, box centre max = " << b_max << " m; wall " << wall << " s; faucet failures "
            << a.faucet_failures << " / " << b.faucet_failures << "\n";
  RecordProperty("u_max_rad", std::to_string(u_max));
  RecordProperty("effort_rms_nm", std::to_string(e_rms));
  RecordProperty("box_max_m", std::to_string(b_max));
  // rad: the right wrist roll starts ~0.012 apart (the node held the dish for seconds
  // before the run); then state age (<= 10 ms), command delivery and scheduling jitter
  // (0.017 on an idle machine, 0.048 seen with two test processes on 2 shared cores; 0.067
  // once in the clean-clone CI, 2026-12-17: l_shoulder_pan at step 4, where the faucet hand
  // meets the handle and a few ms decide the contact, every other step <= 0.024).
  EXPECT_LT(u_max, 0.08);
  EXPECT_LT(e_rms, 1.5);    // N m: PID torques at slightly different phases
  EXPECT_LT(b_max, 0.015);  // m: 2 mm recognition noise plus the joint-angle difference
  // A target within a hair of the IK branch's reach (the faucet plan from the start angles,
  // 0.012 rad apart) can fail in one run and not the other (1 vs 0 seen): at most one.
  EXPECT_LE(std::abs(a.ik_failures - b.ik_failures), 1);
  EXPECT_EQ(a.faucet_failures, b.faucet_failures);
  EXPECT_FALSE(d->stopped()) << d->stop_reason();
}

TEST(RosDriver, ClampsACommandOutsideTheLimitsAndReportsIt) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  EchoListener echo("/r_arm_controller/command/echo");
  ASSERT_TRUE(echo.Connected(3.0));
  JointState s0;
  std::string error;
  ASSERT_TRUE(d->ReadJointState(&s0, &error)) << error;
  ArmVector target = s0.arm_position(Arm::kRight);
  target[3] = 0.8;  // elbow_flex above its upper limit 0
  target[1] = 2.5;  // shoulder_lift above 1.3963
  const CommandReport r = d->CommandArm(Arm::kRight, target, 1.5);
  EXPECT_TRUE(r.position_clamped);
  EXPECT_TRUE(Model().WithinLimits(Arm::kRight, r.sent));
  ASSERT_TRUE(WaitFor([&] { return echo.count() >= 1; }, 2.0));
  const auto e = echo.received().back().second;
  for (int j = 0; j < kArmDof; ++j) EXPECT_NEAR(e.points[0].positions[j], r.sent[j], 1e-9) << j;
  d->Wait(2.0);
  JointState s;
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  EXPECT_LE(s.position[3], 0.01);
  EXPECT_LE(s.position[1], 1.3963 + 0.01);
  EXPECT_FALSE(d->stopped()) << d->stop_reason();
}

TEST(RosDriver, StaleJointStatesEndInASafeReportedStop) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person", "--stop-states-after", "3.0"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  EchoListener echo("/r_arm_controller/command/echo");
  ASSERT_TRUE(echo.Connected(3.0));
  JointState s;
  std::string error;
  ASSERT_TRUE(WaitFor([&] { return !d->ReadJointState(&s, &error); }, 8.0));
  EXPECT_NE(error.find("old"), std::string::npos) << error;
  const size_t before = echo.count();
  const CommandReport r = d->CommandArm(Arm::kRight, s.arm_position(Arm::kRight), 0.5);
  EXPECT_FALSE(r.accepted);  // the caller hears of it
  EXPECT_NE(r.error.find("s old"), std::string::npos) << r.error;
  EXPECT_TRUE(d->stopped());
  EXPECT_NE(d->stop_reason().find("stale"), std::string::npos) << d->stop_reason();
  d->Wait(0.3);
  EXPECT_EQ(echo.count(), before);  // nothing reached the robot
  EXPECT_EQ(d->stats().commands_refused, 1);
  EXPECT_TRUE(sim.Running());
}

TEST(RosDriver, SimNodeKilledMidRunEndsInASafeReportedStop) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  JointState s;
  std::string error;
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  ArmVector target = s.arm_position(Arm::kRight);
  target[0] += 0.3;
  d->CommandArm(Arm::kRight, target, 2.0);
  d->Wait(0.5);
  sim.Kill();  // SIGKILL: no clean unregistering
  const double t_kill = Seconds();
  ASSERT_TRUE(WaitFor([&] { return !d->ReadJointState(&s, &error); }, 3.0));
  const double detect = Seconds() - t_kill;
  EXPECT_LT(detect, d->config().state_timeout + 0.2);
  EXPECT_FALSE(d->CommandArm(Arm::kRight, target, 0.5).accepted);
  EXPECT_TRUE(d->stopped());
  std::cout << "node killed: state refused after " << detect << " s; stop: " << d->stop_reason()
            << "\n";
  EXPECT_FALSE(d->stop_reason().empty());
  EXPECT_EQ(d->stats().commands_refused, 1);
  const double t0 = Seconds();
  d.reset();  // shutting down the driver does not hang
  EXPECT_LT(Seconds() - t0, 3.0);
}

TEST(RosDriver, ALostControllerIsASafeStopReportedToTheCaller) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  JointState s;
  std::string error;
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  const ArmVector hold = s.arm_position(Arm::kRight);
  ASSERT_TRUE(d->CommandArm(Arm::kRight, hold, 0.5).accepted);
  const double t_before_kill = Seconds();
  sim.Kill();
  const double t_kill = Seconds();
  // Kill() waits for the node to exit; on a loaded machine that took longer than the state
  // timeout (twice in CI: the first command after it found the state 0.54-0.57 s old), and
  // then the driver's age check, also a safe reported stop, answers first.
  const bool slow_kill = t_kill - t_before_kill > 0.5 * d->config().state_timeout;
  // The command topic loses its subscriber when the socket closes, well before the
  // state goes stale: the backend's safe stop refuses, not the driver's age check.
  CommandReport r;
  ASSERT_TRUE(WaitFor(
      [&] {
        r = d->CommandArm(Arm::kRight, hold, 0.5);
        return !r.accepted;
      },
      3.0));
  const double took = Seconds() - t_kill;
  std::cout << "controller lost: kill took " << t_kill - t_before_kill << " s, refused after "
            << took << " s: " << r.error << "\n";
  if (slow_kill) {
    EXPECT_TRUE(r.error.find("no subscriber on /r_arm_controller/command") != std::string::npos ||
                r.error.find("s old (timeout") != std::string::npos)
        << r.error;
  } else {
    EXPECT_NE(r.error.find("safe stop: no subscriber on /r_arm_controller/command"),
              std::string::npos)
        << r.error;
  }
  EXPECT_LT(took, d->config().state_timeout);
  EXPECT_TRUE(d->stopped());
  EXPECT_EQ(d->counts().commands_refused, 1);
  EXPECT_FALSE(d->CommandArm(Arm::kLeft, s.arm_position(Arm::kLeft), 0.5).accepted);  // latched
}

TEST(RosDriver, AFaucetToggleThatDidNotHappenIsReported) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  std::string error;
  // Connect waits only 0.5 s for the (optional) faucet topic: until it is connected the
  // request fails with "no subscriber", which is a report too, but not the one tested.
  bool done = true;
  ASSERT_TRUE(WaitFor(
      [&] {
        done = d->SetFaucet(true, &error);
        return done || error.find("no subscriber") == std::string::npos;
      },
      5.0))
      << error;
  // The left hand is at rest, not at the handle: the node's simulator refuses, and the
  // node answers with the unchanged state.
  EXPECT_FALSE(done);
  EXPECT_NE(error.find("the toggle did not happen"), std::string::npos) << error;
  EXPECT_GE(d->counts().faucet_failures, 1);
}

TEST(RosDriver, SimNodeKilledDuringAnEpisodeStopsTheEpisodeWithTheReason) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  d->Wait(0.3);
  std::atomic<bool> done{false};
  std::thread killer([&] {
    const double t0 = Seconds();
    while (!done && Seconds() - t0 < 2.0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    sim.Kill();
  });
  washing::RinseOptions ro;
  ro.steps = 20;  // 10 s: the node dies after 2 s
  ro.frames = 0;
  std::string what;
  const double t0 = Seconds();
  try {
    washing::RunRinse(*d, washing::SinkGeometry{}, ro);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  const double ran = Seconds() - t0;
  done = true;
  killer.join();
  std::cout << "episode stopped after " << ran << " s: " << what << "; driver: " << d->stop_reason()
            << "\n";
  EXPECT_NE(what.find("old"), std::string::npos) << what;  // the stale state ended it
  EXPECT_LT(ran, 2.0 + 0.5 + d->config().state_timeout + 0.5);
  EXPECT_TRUE(d->stopped());  // latched by the stale read or by a refused command
  EXPECT_FALSE(d->stop_reason().empty());
  // Whatever the episode does next is refused, and says so.
  const CommandReport r =
      d->CommandArm(Arm::kRight, d->model().ClampPosition(Arm::kRight, ArmVector::Zero()), 0.5);
  EXPECT_FALSE(r.accepted);
  EXPECT_FALSE(r.error.empty());
  EXPECT_GE(d->stats().commands_refused, 1);
}

#ifdef ASSISTOPT_ROS_ACTION
TEST(RosDriver, FollowsAGoalOnFollowJointTrajectory) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  RosConfig c = TestConfig(env);
  c.command_interface = "action";
  auto d = ConnectOrFail(sim, c);
  ASSERT_TRUE(d);
  JointState s0;
  std::string error;
  ASSERT_TRUE(d->ReadJointState(&s0, &error)) << error;
  ArmVector target = s0.arm_position(Arm::kLeft);
  target[0] -= 0.2;
  target[3] += 0.15;
  target = Model().ClampPosition(Arm::kLeft, target);
  const double t0 = Seconds();
  d->CommandArm(Arm::kLeft, target, 0.8);
  GoalOutcome o;
  ASSERT_TRUE(d->WaitForGoal(Arm::kLeft, 3.0, &o)) << o.state;
  const double took = Seconds() - t0;
  EXPECT_EQ(o.state, "SUCCEEDED") << o.error_string;
  EXPECT_EQ(o.error_code, 0);
  EXPECT_GE(took, 0.8);
  EXPECT_LT(took, 0.8 + 0.6 + 0.3);  // within goal_time_tolerance of the end
  std::cout << "follow_joint_trajectory goal (0.8 s) succeeded after " << took << " s\n";
  JointState s;
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  EXPECT_LT((s.arm_position(Arm::kLeft) - target).cwiseAbs().maxCoeff(), 0.02);
  // A new goal preempts a running one.
  d->CommandArm(Arm::kLeft, s0.arm_position(Arm::kLeft), 2.0);
  d->Wait(0.2);
  d->CommandArm(Arm::kLeft, target, 1.0);
  ASSERT_TRUE(d->WaitForGoal(Arm::kLeft, 3.0, &o)) << o.state;
  EXPECT_EQ(o.state, "SUCCEEDED");
}

TEST(RosDriver, AGoalWithAMissingJointIsAbortedWithInvalidJoints) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  RosConfig c = TestConfig(env);
  c.command_interface = "action";
  auto d = ConnectOrFail(sim, c);  // also sets up roscpp for the raw client below
  ASSERT_TRUE(d);
  actionlib::SimpleActionClient<control_msgs::FollowJointTrajectoryAction> client(
      "/r_arm_controller/follow_joint_trajectory", true);
  ASSERT_TRUE(client.waitForServer(ros::Duration(3.0)));
  control_msgs::FollowJointTrajectoryGoal g;
  for (int j = 0; j < 6; ++j) g.trajectory.joint_names.push_back(JointName(Arm::kRight, j));
  g.trajectory.points.resize(1);
  g.trajectory.points[0].positions.assign(6, 0.0);
  g.trajectory.points[0].time_from_start = ros::Duration(0.5);
  client.sendGoal(g);
  ASSERT_TRUE(client.waitForResult(ros::Duration(3.0)));
  EXPECT_EQ(client.getState().toString(), "ABORTED");
  EXPECT_EQ(client.getResult()->error_code,
            control_msgs::FollowJointTrajectoryResult::INVALID_JOINTS);
  EXPECT_NE(client.getResult()->error_string.find("r_wrist_roll_joint"), std::string::npos);
}
#endif

TEST(RosDriver, ReportsAMissingMasterAtStart) {
  RosTestEnv env(/*start_master=*/false);
  RosConfig c = TestConfig(env);  // nothing listens on this port
  std::string error;
  const double t0 = Seconds();
  auto d = RosPr2Driver::Connect(Model(), c, &error);
  EXPECT_FALSE(d);
  EXPECT_LT(Seconds() - t0, c.master_timeout + 1.0);
  EXPECT_NE(error.find("no ROS master"), std::string::npos) << error;
  EXPECT_NE(error.find(env.uri()), std::string::npos) << error;
}

TEST(RosDriver, ReportsAMissingRobotAtStart) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  RosConfig c = TestConfig(env);
  c.first_state_timeout = 1.0;
  std::string error;
  const double t0 = Seconds();
  auto d = RosPr2Driver::Connect(Model(), c, &error);
  EXPECT_FALSE(d);
  EXPECT_LT(Seconds() - t0, 2.5);
  EXPECT_NE(error.find("/joint_states"), std::string::npos) << error;
}

TEST(RosDriver, MeasuresTheCommandRoundTrip) {
  RosTestEnv env;
  ASSERT_TRUE(env.master_ready()) << env.MasterLog();
  Process& sim = env.StartSim({"--no-person"});
  auto d = ConnectOrFail(sim, TestConfig(env));
  ASSERT_TRUE(d);
  EchoListener echo("/r_arm_controller/command/echo");
  ASSERT_TRUE(echo.Connected(3.0));
  JointState s;
  std::string error;
  ASSERT_TRUE(d->ReadJointState(&s, &error)) << error;
  const ArmVector q = s.arm_position(Arm::kRight);
  constexpr int kN = 40;
  std::vector<double> sent_at(kN);
  for (int i = 0; i < kN; ++i) {  // 20 Hz, each target marked by its wrist roll
    ArmVector t = q;
    t[6] += 1e-3 * (i + 1);
    sent_at[i] = Seconds();
    d->CommandArm(Arm::kRight, t, 0.5);
    d->Wait(0.05);
  }
  ASSERT_TRUE(WaitFor([&] { return echo.count() >= kN; }, 2.0)) << echo.count();
  std::vector<double> rtt;
  for (const auto& [t, m] : echo.received()) {
    const int i = static_cast<int>(std::lround((m.points[0].positions[6] - q[6]) / 1e-3)) - 1;
    if (i >= 0 && i < kN) rtt.push_back(t - sent_at[i]);
  }
  ASSERT_EQ(rtt.size(), size_t(kN));
  std::sort(rtt.begin(), rtt.end());
  const double median = rtt[kN / 2], p95 = rtt[kN * 95 / 100], max = rtt.back();
  std::cout << "command round trip (CommandArm -> node -> <command>/echo -> test), " << kN
            << " commands: median " << 1e3 * median << " ms, p95 " << 1e3 * p95 << " ms, max "
            << 1e3 * max << " ms\n";
  RecordProperty("rtt_median_ms", std::to_string(1e3 * median));
  RecordProperty("rtt_p95_ms", std::to_string(1e3 * p95));
  EXPECT_LT(median, 0.05);  // loose: the 2 cores are shared
}

}  // namespace
}  // namespace assistopt::robot::ros1
