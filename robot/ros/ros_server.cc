#include "robot/ros/ros_server.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

#include "robot/ros/ros_init.h"

#ifdef ASSISTOPT_ROS_ACTION
#include <actionlib/server/simple_action_server.h>
#include <control_msgs/FollowJointTrajectoryAction.h>

#include "core/message.h"
#endif

namespace assistopt::robot::ros1 {

const std::vector<std::string>& OtherPr2JointNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const char* c : {"fl", "fr", "bl", "br"})
      for (const char* j :
           {"_caster_rotation_joint", "_caster_l_wheel_joint", "_caster_r_wheel_joint"})
        n.push_back(std::string(c) + j);
    for (const char* j : {"torso_lift_joint", "torso_lift_motor_screw_joint", "head_pan_joint",
                          "head_tilt_joint", "laser_tilt_mount_joint"})
      n.push_back(j);
    for (const char* s : {"r", "l"})
      for (const char* j :
           {"_gripper_motor_slider_joint", "_gripper_motor_screw_joint", "_gripper_l_finger_joint",
            "_gripper_r_finger_joint", "_gripper_l_finger_tip_joint", "_gripper_r_finger_tip_joint",
            "_gripper_joint"})
        n.push_back(std::string(s) + j);
    return n;
  }();
  return names;
}

bool ServerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!config.IsValid(error)) return false;
  if (!(state_rate > 0 && state_rate <= 1000))
    return fail("state_rate = " + core::NumberText(state_rate) + " Hz must be in (0, 1000]");
  if (!(box_rate > 0)) return fail("box_rate must be > 0");
  if (!(image_rate > 0)) return fail("image_rate must be > 0");
  if (!(backend_step > 0)) return fail("backend_step must be > 0");
  if (!(real_time_factor > 0)) return fail("real_time_factor must be > 0");
  return true;
}

struct Pr2RosServer::Impl {
  Impl(Pr2Driver& b, const ServerOptions& o) : backend(b), options(o), rng(o.seed) {}

  Pr2Driver& backend;
  ServerOptions options;
  ServerStats stats;
  std::mt19937_64 rng;
  bool faucet = false;
  std::unique_ptr<ros::NodeHandle> nh;
  ros::Publisher joint_pub, pose_pub, size_pub, image_pub, faucet_pub, echo_pub[2];
  ros::Subscriber arm_sub[2], faucet_sub, gripper_sub[2];
  std::vector<std::string> names;  // published order (before shuffling)
  std::vector<int> arm_slot;       // names index -> arm joint 0..13 or -1

#ifdef ASSISTOPT_ROS_ACTION
  using Server = actionlib::SimpleActionServer<control_msgs::FollowJointTrajectoryAction>;
  std::unique_ptr<Server> action[2];
#endif
  struct Goal {
    bool active = false;
    ArmVector target = ArmVector::Zero();
    ArmVector tolerance = ArmVector::Zero();
    double end = 0, time_tolerance = 0, next_feedback = 0;
  } goal[2];

  // Target and duration of a trajectory's last point, joints matched by name (like the
  // JTAC). False with the reason (`code`: control_msgs error code).
  bool Target(int a, const trajectory_msgs::JointTrajectory& m, ArmVector* target, double* duration,
              std::string* why, int* code) {
    const auto& want = options.config.joint_names;
    *code = -1;  // INVALID_GOAL
    if (m.points.empty()) return *why = "no points", false;
    const auto& pt = m.points.back();
    if (pt.positions.size() != m.joint_names.size())
      return *why = "positions and joint_names differ in size", false;
    for (int j = 0; j < kArmDof; ++j) {
      const auto it = std::find(m.joint_names.begin(), m.joint_names.end(), want[7 * a + j]);
      if (it == m.joint_names.end()) {
        *code = -2;  // INVALID_JOINTS
        return *why = "INVALID_JOINTS: missing " + want[7 * a + j], false;
      }
      (*target)[j] = pt.positions[it - m.joint_names.begin()];
    }
    *duration = std::max(pt.time_from_start.toSec(), backend.driver_options().min_duration);
    if (!target->allFinite() || !std::isfinite(*duration)) return *why = "non-finite values", false;
    return true;
  }

  void PreemptGoal(int a) {
#ifdef ASSISTOPT_ROS_ACTION
    if (goal[a].active && action[a] && action[a]->isActive()) action[a]->setPreempted();
#endif
    goal[a].active = false;
  }

  void OnCommand(int a, const trajectory_msgs::JointTrajectory::ConstPtr& m) {
    const ros::Time received = ros::Time::now();
    ArmVector target;
    double duration;
    std::string why;
    int code;
    if (!Target(a, *m, &target, &duration, &why, &code)) {
      ++stats.commands_rejected;
      ROS_WARN("%s: command rejected: %s", options.config.topics.arm_command[a].c_str(),
               why.c_str());
      return;
    }
    PreemptGoal(a);  // a topic command replaces an action goal, as on the JTAC
    Execute(a, target, duration, received);
  }

  CommandReport Execute(int a, const ArmVector& target, double duration,
                        const ros::Time& received) {
    const auto& want = options.config.joint_names;
    const CommandReport r = backend.CommandArm(static_cast<Arm>(a), target, duration);
    if (!r.accepted) {
      // Nothing moved: no echo, so a test listening there sees that nothing was sent.
      ++stats.commands_refused;
      ROS_WARN("%s: command refused: %s", options.config.topics.arm_command[a].c_str(),
               r.error.c_str());
      return r;
    }
    ++stats.commands_accepted;
    if (r.position_clamped || r.velocity_clamped) ++stats.commands_clamped;
    trajectory_msgs::JointTrajectory echo;
    echo.header.stamp = received;
    echo.joint_names.assign(want.begin() + 7 * a, want.begin() + 7 * a + 7);
    echo.points.resize(1);
    echo.points[0].positions.assign(r.sent.data(), r.sent.data() + kArmDof);
    echo.points[0].time_from_start = ros::Duration(duration);
    // effort[0..1]: 1 where the position / velocity limit clamped the target.
    echo.points[0].effort = {r.position_clamped ? 1.0 : 0.0, r.velocity_clamped ? 1.0 : 0.0};
    echo_pub[a].publish(echo);
    return r;
  }

#ifdef ASSISTOPT_ROS_ACTION
  void OnGoal(int a) {
    const ros::Time received = ros::Time::now();
    const auto g = action[a]->acceptNewGoal();  // the previous goal is preempted
    goal[a].active = false;
    control_msgs::FollowJointTrajectoryResult result;
    ArmVector target;
    double duration;
    std::string why;
    if (!Target(a, g->trajectory, &target, &duration, &why, &result.error_code)) {
      ++stats.commands_rejected;
      result.error_string = why;
      action[a]->setAborted(result, why);
      return;
    }
    const CommandReport r = Execute(a, target, duration, received);
    if (!r.accepted) {
      result.error_code = -1;  // INVALID_GOAL: the backend would not take it
      result.error_string = r.error;
      action[a]->setAborted(result, r.error);
      return;
    }
    Goal& o = goal[a];
    o.active = true;
    o.target = r.sent;
    o.end = backend.Now() + duration;
    o.time_tolerance = g->goal_time_tolerance.toSec() > 0 ? g->goal_time_tolerance.toSec()
                                                          : options.goal_time_tolerance;
    o.tolerance.setConstant(options.goal_tolerance);
    for (const auto& t : g->goal_tolerance)
      for (int j = 0; j < kArmDof; ++j)
        if (t.name == options.config.joint_names[7 * a + j] && t.position > 0)
          o.tolerance[j] = t.position;
    o.next_feedback = backend.Now();
  }
#endif

  // Finishes action goals: succeeded once every joint is within its goal tolerance after
  // the trajectory's end, aborted (GOAL_TOLERANCE_VIOLATED) past end + goal_time_tolerance.
  void CheckGoals() {
#ifdef ASSISTOPT_ROS_ACTION
    for (int a = 0; a < 2; ++a) {
      Goal& o = goal[a];
      if (!o.active || !action[a]) continue;
      if (!action[a]->isActive()) {
        o.active = false;
        continue;
      }
      JointState s;
      if (!backend.ReadJointState(&s)) continue;
      const Arm arm = static_cast<Arm>(a);
      const double now = backend.Now();
      const ArmVector q = backend.model().UnwrapNear(arm, s.arm_position(arm), o.target);
      const ArmVector err = o.target - q;
      if (now >= o.next_feedback) {
        control_msgs::FollowJointTrajectoryFeedback f;
        f.header.stamp = ros::Time::now();
        const auto& want = options.config.joint_names;
        f.joint_names.assign(want.begin() + 7 * a, want.begin() + 7 * a + 7);
        f.desired.positions.assign(o.target.data(), o.target.data() + kArmDof);
        f.actual.positions.assign(q.data(), q.data() + kArmDof);
        f.error.positions.assign(err.data(), err.data() + kArmDof);
        action[a]->publishFeedback(f);
        o.next_feedback = now + 0.05;
      }
      if (now < o.end) continue;
      control_msgs::FollowJointTrajectoryResult result;
      if ((err.cwiseAbs().array() <= o.tolerance.array()).all()) {
        result.error_code = 0;
        action[a]->setSucceeded(result);
        o.active = false;
      } else if (now > o.end + o.time_tolerance) {
        result.error_code = -5;  // GOAL_TOLERANCE_VIOLATED
        Eigen::Index j;
        const double e = err.cwiseAbs().maxCoeff(&j);
        result.error_string = options.config.joint_names[7 * a + j] + " is " + core::NumberText(e) +
                              " rad from the goal";
        action[a]->setAborted(result, result.error_string);
        o.active = false;
      }
    }
#endif
  }

  void OnFaucet(const std_msgs::Bool::ConstPtr& m) {
    ++stats.faucet_requests;
    std::string why;
    if (backend.SetFaucet(m->data, &why)) {
      faucet = m->data;
    } else {
      // The old state goes out again below: the driver sees that the toggle did not happen.
      ++stats.faucet_failures;
      ROS_WARN("%s: %s", options.config.topics.faucet_command.c_str(), why.c_str());
    }
    std_msgs::Bool s;
    s.data = faucet;
    faucet_pub.publish(s);
  }

  void PublishState() {
    JointState s;
    if (!backend.ReadJointState(&s)) return;  // the backend has none: publish nothing
    sensor_msgs::JointState m;
    m.header.stamp = ros::Time::now();
    const size_t n = names.size();
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    if (options.shuffle_joints) std::shuffle(order.begin(), order.end(), rng);
    m.name.resize(n);
    m.position.assign(n, 0.0);
    m.velocity.assign(n, 0.0);
    m.effort.assign(n, 0.0);
    for (size_t k = 0; k < n; ++k) {
      const size_t i = order[k];
      m.name[k] = names[i];
      const int j = arm_slot[i];
      if (j >= 0) {
        m.position[k] = s.position[j];
        m.velocity[k] = s.velocity[j];
        m.effort[k] = s.effort[j];
      }
    }
    joint_pub.publish(m);
    ++stats.states_published;
  }

  void PublishBox() {
    ObjectBox b;
    if (!backend.GetObjectBox(&b)) return;
    const ros::Time now = ros::Time::now();
    geometry_msgs::PoseStamped p;
    p.header.stamp = now;
    p.header.frame_id = "base_footprint";
    p.pose.position.x = b.position.x();
    p.pose.position.y = b.position.y();
    p.pose.position.z = b.position.z();
    const Eigen::Quaterniond q = b.orientation.normalized();
    p.pose.orientation.w = q.w();
    p.pose.orientation.x = q.x();
    p.pose.orientation.y = q.y();
    p.pose.orientation.z = q.z();
    geometry_msgs::Vector3Stamped v;
    v.header = p.header;
    v.vector.x = b.size.x();
    v.vector.y = b.size.y();
    v.vector.z = b.size.z();
    size_pub.publish(v);
    pose_pub.publish(p);
  }

  void PublishImage() {
    RgbImage img;
    if (!backend.GetCameraImage(&img) || img.width <= 0) return;
    sensor_msgs::Image m;
    m.header.stamp = ros::Time::now();
    m.header.frame_id = "dish_camera";
    m.width = img.width;
    m.height = img.height;
    m.encoding = "rgb8";
    m.step = img.width * 3;
    m.data = std::move(img.rgb);
    image_pub.publish(m);
  }
};

Pr2RosServer::Pr2RosServer(Pr2Driver& backend, const ServerOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("ServerOptions: " + error);
  impl_ = std::make_unique<Impl>(backend, options);
}

Pr2RosServer::~Pr2RosServer() = default;

ServerStats Pr2RosServer::stats() const { return impl_->stats; }

bool Pr2RosServer::Run(const std::atomic<bool>& stop, std::string* error) {
  Impl& s = *impl_;
  const ServerOptions& o = s.options;
  const RosConfig& c = o.config;
  if (!InitRos(c.node_name, c.master_uri, c.ip, c.master_timeout, error)) return false;
  s.nh = std::make_unique<ros::NodeHandle>();
  // Published order: the other joints first, the arms interleaved with the grippers in a
  // non-controller order (the robot promises none).
  const auto& other = OtherPr2JointNames();
  if (o.extra_joints) s.names.assign(other.begin(), other.begin() + 17);
  const int arm_order[kArmDof] = {2, 0, 1, 4, 3, 5, 6};
  for (int a = 0; a < 2; ++a) {
    for (int j : arm_order) s.names.push_back(c.joint_names[7 * a + j]);
    if (o.extra_joints)
      s.names.insert(s.names.end(), other.begin() + 17 + 7 * a, other.begin() + 24 + 7 * a);
  }
  s.arm_slot.assign(s.names.size(), -1);
  for (size_t i = 0; i < s.names.size(); ++i)
    for (int j = 0; j < kNumArmJoints; ++j)
      if (s.names[i] == c.joint_names[j]) s.arm_slot[i] = j;

  const RosTopics& t = c.topics;
  auto nodelay = ros::TransportHints().tcpNoDelay();
  s.joint_pub = s.nh->advertise<sensor_msgs::JointState>(t.joint_states, 10);
  s.pose_pub = s.nh->advertise<geometry_msgs::PoseStamped>(t.object_pose, 2);
  s.size_pub = s.nh->advertise<geometry_msgs::Vector3Stamped>(t.object_size, 1, true);
  s.image_pub = s.nh->advertise<sensor_msgs::Image>(t.camera_image, 1);
  s.faucet_pub = s.nh->advertise<std_msgs::Bool>(t.faucet_state, 4, true);
  Impl* p = &s;
  for (int a = 0; a < 2; ++a) {
    s.echo_pub[a] =
        s.nh->advertise<trajectory_msgs::JointTrajectory>(t.arm_command[a] + "/echo", 8);
    s.arm_sub[a] = s.nh->subscribe<trajectory_msgs::JointTrajectory>(
        t.arm_command[a], 8,
        [p, a](const trajectory_msgs::JointTrajectory::ConstPtr& m) { p->OnCommand(a, m); },
        ros::VoidConstPtr(), nodelay);
    s.gripper_sub[a] = s.nh->subscribe<std_msgs::Bool>(
        t.gripper_command[a], 2, [p, a](const std_msgs::Bool::ConstPtr& m) {
          std::string why;
          if (!p->backend.SetGripper(static_cast<Arm>(a), m->data, &why))
            ROS_WARN("%s", why.c_str());
        });
  }
#ifdef ASSISTOPT_ROS_ACTION
  for (int a = 0; a < 2; ++a) {
    s.action[a] = std::make_unique<Impl::Server>(*s.nh, t.follow_joint_trajectory[a], false);
    s.action[a]->registerGoalCallback([p, a] { p->OnGoal(a); });
    s.action[a]->registerPreemptCallback([p, a] { p->PreemptGoal(a); });
    s.action[a]->start();
  }
#endif
  s.faucet_sub = s.nh->subscribe<std_msgs::Bool>(
      t.faucet_command, 4, [p](const std_msgs::Bool::ConstPtr& m) { p->OnFaucet(m); },
      ros::VoidConstPtr(), nodelay);
  {
    std_msgs::Bool f;
    f.data = s.faucet;
    s.faucet_pub.publish(f);
  }

  const double wall0 = SteadySeconds();
  const double backend0 = s.backend.Now();
  const double state_period = 1.0 / o.state_rate, box_period = 1.0 / o.box_rate,
               image_period = 1.0 / o.image_rate;
  double next_state = backend0, next_box = backend0, next_image = backend0;
  while (!stop.load() && ros::ok()) {
    ros::spinOnce();  // commands go into the backend at the current backend time
    const double wall = SteadySeconds() - wall0;
    const double target = backend0 + wall * o.real_time_factor;
    const bool states_on = o.stop_states_after < 0 || wall < o.stop_states_after;
    // Advance the backend in steps, publishing on the backend clock as it passes.
    int steps = 0;
    while (s.backend.Now() + 0.5 * o.backend_step <= target && steps < 1000) {
      s.backend.Wait(o.backend_step);
      ++steps;
      const double now = s.backend.Now();
      if (now + 1e-9 >= next_state) {
        if (states_on) s.PublishState();
        while (next_state <= now + 1e-9) next_state += state_period;
      }
    }
    s.CheckGoals();
    const double now = s.backend.Now();
    if (now >= next_box) {
      s.PublishBox();
      next_box = now + box_period;
    }
    if (now >= next_image) {
      s.PublishImage();
      next_image = now + image_period;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return true;
}

}  // namespace assistopt::robot::ros1
