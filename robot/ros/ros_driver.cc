#include "robot/ros/ros_driver.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Bool.h>
#include <trajectory_msgs/JointTrajectory.h>

#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "robot/ros/ros_init.h"

#ifdef ASSISTOPT_ROS_ACTION
#include <actionlib/client/simple_action_client.h>
#include <control_msgs/FollowJointTrajectoryAction.h>

#include "core/message.h"
#endif

namespace assistopt::robot::ros1 {

struct RosPr2Driver::Impl {
  explicit Impl(const RosConfig& c) : config(c), picker(c.joint_names) {}

  RosConfig config;
  std::unique_ptr<ros::NodeHandle> nh;
  ros::CallbackQueue queue;
  std::unique_ptr<ros::AsyncSpinner> spinner;
  ros::Subscriber joint_sub, pose_sub, size_sub, image_sub, faucet_sub;
  ros::Publisher arm_pub[2], faucet_pub, gripper_pub[2];
  bool use_action = false;
#ifdef ASSISTOPT_ROS_ACTION
  using Client = actionlib::SimpleActionClient<control_msgs::FollowJointTrajectoryAction>;
  std::unique_ptr<Client> action[2];
#endif
  bool goal_sent[2] = {false, false};

  // Whether the arm's command reaches a controller (topic subscriber / action server).
  bool ArmConnected(int a) const {
#ifdef ASSISTOPT_ROS_ACTION
    if (use_action) return action[a] && action[a]->isServerConnected();
#endif
    return arm_pub[a].getNumSubscribers() > 0;
  }
  std::string ArmName(int a) const {
    return use_action ? config.topics.follow_joint_trajectory[a] : config.topics.arm_command[a];
  }

  mutable std::mutex mutex;
  std::condition_variable changed;
  JointStatePicker picker;
  JointState state;
  std::deque<JointState> history;  // the last kJointStateHistory states taken
  RosDriverStats stats;
  ObjectBox box;  // stamp: receipt of the pose
  bool have_size = false;
  RgbImage image;
  double image_stamp = -1;
  long long faucet_replies = 0;
  bool faucet_state = false;
  bool stopped = false;
  std::string stop_reason;

  void OnJointState(const sensor_msgs::JointState::ConstPtr& m) {
    const double now = SteadySeconds();
    std::lock_guard<std::mutex> lock(mutex);
    std::string error;
    JointState s = state;
    if (picker.Pick(m->name, m->position, m->velocity, m->effort, &s, &error)) {
      s.stamp = now;
      state = s;
      history.push_back(s);
      if (history.size() > static_cast<size_t>(kJointStateHistory)) history.pop_front();
      ++stats.states_received;
    } else {
      ++stats.states_rejected;
      stats.last_state_error = error;
    }
    changed.notify_all();
  }
  void OnPose(const geometry_msgs::PoseStamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto& p = m->pose;
    box.position = {p.position.x, p.position.y, p.position.z};
    box.orientation =
        Eigen::Quaterniond(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
    box.stamp = SteadySeconds();
  }
  void OnSize(const geometry_msgs::Vector3Stamped::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    box.size = {m->vector.x, m->vector.y, m->vector.z};
    have_size = true;
  }
  void OnImage(const sensor_msgs::Image::ConstPtr& m) {
    const bool rgb = m->encoding == "rgb8", bgr = m->encoding == "bgr8";
    if ((!rgb && !bgr) || m->step < m->width * 3 || m->data.size() < size_t(m->step) * m->height)
      return;
    RgbImage img;
    img.width = static_cast<int>(m->width);
    img.height = static_cast<int>(m->height);
    img.rgb.resize(size_t(img.width) * img.height * 3);
    for (int y = 0; y < img.height; ++y) {
      const uint8_t* src = m->data.data() + size_t(y) * m->step;
      uint8_t* dst = img.rgb.data() + size_t(y) * img.width * 3;
      for (int x = 0; x < img.width; ++x) {
        dst[3 * x + 0] = src[3 * x + (bgr ? 2 : 0)];
        dst[3 * x + 1] = src[3 * x + 1];
        dst[3 * x + 2] = src[3 * x + (bgr ? 0 : 2)];
      }
    }
    std::lock_guard<std::mutex> lock(mutex);
    image = std::move(img);
    image_stamp = SteadySeconds();
  }
  void OnFaucet(const std_msgs::Bool::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex);
    faucet_state = m->data;
    ++faucet_replies;
    changed.notify_all();
  }

  // Caller holds the mutex.
  void Stop(const std::string& reason) {
    if (!stopped) {
      stopped = true;
      stop_reason = reason;
      ROS_ERROR("assistopt ROS driver: safe stop: %s", reason.c_str());
    }
  }
};

RosPr2Driver::RosPr2Driver(const Pr2Model& model, const RosConfig& config)
    : Pr2Driver(model, config.driver_options()), impl_(std::make_unique<Impl>(config)) {}

bool RosPr2Driver::HasActionInterface() {
#ifdef ASSISTOPT_ROS_ACTION
  return true;
#else
  return false;
#endif
}

RosPr2Driver::~RosPr2Driver() {
  if (impl_->spinner) impl_->spinner->stop();
#ifdef ASSISTOPT_ROS_ACTION
  for (auto& c : impl_->action) c.reset();
#endif
  impl_->queue.disable();
  impl_->queue.clear();
}

std::unique_ptr<RosPr2Driver> RosPr2Driver::Connect(const Pr2Model& model, const RosConfig& config,
                                                    std::string* error) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument("RosConfig: " + why);
  if (config.command_interface == "action" && !HasActionInterface()) {
    if (error) *error = "command_interface 'action': this build has no control_msgs/actionlib";
    return nullptr;
  }
  if (!InitRos(config.node_name, config.master_uri, config.ip, config.master_timeout, error))
    return nullptr;
  std::unique_ptr<RosPr2Driver> d(new RosPr2Driver(model, config));
  Impl& s = *d->impl_;
  const RosTopics& t = config.topics;
  s.nh = std::make_unique<ros::NodeHandle>();
  s.nh->setCallbackQueue(&s.queue);
  Impl* p = &s;
  auto nodelay = ros::TransportHints().tcpNoDelay();
  s.joint_sub = s.nh->subscribe<sensor_msgs::JointState>(
      t.joint_states, 10, [p](const sensor_msgs::JointState::ConstPtr& m) { p->OnJointState(m); },
      ros::VoidConstPtr(), nodelay);
  s.pose_sub = s.nh->subscribe<geometry_msgs::PoseStamped>(
      t.object_pose, 2, [p](const geometry_msgs::PoseStamped::ConstPtr& m) { p->OnPose(m); },
      ros::VoidConstPtr(), nodelay);
  s.size_sub = s.nh->subscribe<geometry_msgs::Vector3Stamped>(
      t.object_size, 2, [p](const geometry_msgs::Vector3Stamped::ConstPtr& m) { p->OnSize(m); });
  s.image_sub = s.nh->subscribe<sensor_msgs::Image>(
      t.camera_image, 1, [p](const sensor_msgs::Image::ConstPtr& m) { p->OnImage(m); });
  s.faucet_sub = s.nh->subscribe<std_msgs::Bool>(
      t.faucet_state, 4, [p](const std_msgs::Bool::ConstPtr& m) { p->OnFaucet(m); },
      ros::VoidConstPtr(), nodelay);
  s.use_action = config.command_interface == "action";
  for (int a = 0; a < 2; ++a) {
#ifdef ASSISTOPT_ROS_ACTION
    if (s.use_action)
      s.action[a] = std::make_unique<Impl::Client>(*s.nh, t.follow_joint_trajectory[a], false);
#endif
    if (!s.use_action)
      s.arm_pub[a] = s.nh->advertise<trajectory_msgs::JointTrajectory>(t.arm_command[a], 4);
    s.gripper_pub[a] = s.nh->advertise<std_msgs::Bool>(t.gripper_command[a], 2);
  }
  s.faucet_pub = s.nh->advertise<std_msgs::Bool>(t.faucet_command, 2);
  s.spinner = std::make_unique<ros::AsyncSpinner>(1, &s.queue);
  s.spinner->start();

  const double t0 = SteadySeconds();
  {
    std::unique_lock<std::mutex> lock(s.mutex);
    s.changed.wait_for(lock, std::chrono::duration<double>(config.first_state_timeout),
                       [&] { return s.state.stamp >= 0; });
    if (s.state.stamp < 0) {
      if (error) {
        *error = "no usable " + t.joint_states + " within " +
                 core::NumberText(config.first_state_timeout) + " s";
        if (!s.stats.last_state_error.empty()) *error += " (" + s.stats.last_state_error + ")";
      }
      return nullptr;
    }
  }
  for (int a = 0; a < 2; ++a) {
    while (!s.ArmConnected(a) && SteadySeconds() - t0 < config.subscriber_timeout)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (!s.ArmConnected(a)) {
      if (error)
        *error = std::string(s.use_action ? "no action server at " : "no subscriber on ") +
                 s.ArmName(a) + " within " + core::NumberText(config.subscriber_timeout) + " s";
      return nullptr;
    }
  }
  // The faucet and gripper topics are optional on a robot: wait briefly only.
  while (s.faucet_pub.getNumSubscribers() == 0 && SteadySeconds() - t0 < 0.5)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return d;
}

JointState RosPr2Driver::LatestJointState() {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  // Seeing a stale state (ReadJointState, CommandArm) latches the stop at once.
  const double age = Now() - s.state.stamp;
  if (!s.stopped && s.state.stamp >= 0 && age > s.config.state_timeout)
    s.Stop(s.config.topics.joint_states + " is stale (" + core::NumberText(age) +
           " s old, timeout " + core::NumberText(s.config.state_timeout) + " s)");
  return s.state;
}

std::vector<JointState> RosPr2Driver::JointStatesSince(double since) {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lock(s.mutex);
  std::vector<JointState> out;
  for (const JointState& j : s.history)
    if (j.stamp > since) out.push_back(j);
  return out;
}

bool RosPr2Driver::SendArmCommand(Arm arm, const ArmVector& target, double duration,
                                  std::string* error) {
  Impl& s = *impl_;
  const int a = static_cast<int>(arm);
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    const double age = Now() - s.state.stamp;
    if (!s.stopped && s.state.stamp < 0) s.Stop("no joint state received");
    if (!s.stopped && age > s.config.state_timeout)
      s.Stop(s.config.topics.joint_states + " is stale (" + core::NumberText(age) +
             " s old, timeout " + core::NumberText(s.config.state_timeout) + " s)");
    if (!s.stopped && !s.ArmConnected(a))
      s.Stop(std::string(s.use_action ? "no action server at " : "no subscriber on ") +
             s.ArmName(a));
    if (!s.stopped && !ros::ok()) s.Stop("roscpp is shut down");
    if (s.stopped) {
      ++s.stats.commands_refused;
      *error = "safe stop: " + s.stop_reason;
      return false;
    }
  }
  trajectory_msgs::JointTrajectory m;
  m.header.stamp = ros::Time(0);  // start now (JTAC, header.stamp == 0)
  m.joint_names.assign(s.config.joint_names.begin() + 7 * a,
                       s.config.joint_names.begin() + 7 * a + 7);
  m.points.resize(1);
  m.points[0].positions.assign(target.data(), target.data() + kArmDof);
  // Publishing can still fail (an invalid publisher, a duration out of ros::Duration's
  // range): that is a refusal too, not a command the caller believes was sent.
  try {
    m.points[0].time_from_start = ros::Duration(duration);
#ifdef ASSISTOPT_ROS_ACTION
    if (s.use_action) {
      control_msgs::FollowJointTrajectoryGoal goal;
      goal.trajectory = m;  // tolerances empty: the controller's defaults
      s.action[a]->sendGoal(goal);
      s.goal_sent[a] = true;
    }
#endif
    if (!s.use_action) {
      if (!s.arm_pub[a]) throw std::runtime_error("invalid publisher for " + s.ArmName(a));
      s.arm_pub[a].publish(m);
    }
  } catch (const std::exception& e) {
    std::lock_guard<std::mutex> lock(s.mutex);
    ++s.stats.commands_refused;
    *error = "publish on " + s.ArmName(a) + " failed: " + e.what();
    return false;
  }
  std::lock_guard<std::mutex> lock(s.mutex);
  ++s.stats.commands_sent;
  return true;
}

void RosPr2Driver::OnCommandRefused(Arm, const std::string& reason) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  ++impl_->stats.commands_refused;
  ROS_WARN("assistopt ROS driver: %s", reason.c_str());
}

GoalOutcome RosPr2Driver::LastGoal(Arm arm) const {
  GoalOutcome o;
  const int a = static_cast<int>(arm);
  o.sent = impl_->goal_sent[a];
#ifdef ASSISTOPT_ROS_ACTION
  if (!o.sent || !impl_->action[a]) return o;
  const actionlib::SimpleClientGoalState st = impl_->action[a]->getState();
  o.state = st.toString();
  o.done = st.isDone();
  if (o.done) {
    const auto r = impl_->action[a]->getResult();
    if (r) {
      o.error_code = r->error_code;
      o.error_string = r->error_string;
    }
  }
#endif
  return o;
}

bool RosPr2Driver::WaitForGoal(Arm arm, double timeout, GoalOutcome* outcome) {
  const double t0 = Now();
  GoalOutcome o = LastGoal(arm);
  while (o.sent && !o.done && Now() - t0 < timeout) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    o = LastGoal(arm);
  }
  if (outcome) *outcome = o;
  return o.sent && o.done;
}

bool RosPr2Driver::ReadObjectBox(ObjectBox* box, std::string* error) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const Impl& s = *impl_;
  if (s.box.stamp < 0 || !s.have_size) {
    *error = "no object box yet (" + s.config.topics.object_pose + ", " +
             s.config.topics.object_size + ")";
    return false;
  }
  *box = s.box;
  return true;
}

bool RosPr2Driver::ReadCameraImage(RgbImage* image, std::string* error) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const Impl& s = *impl_;
  if (s.image_stamp < 0) {
    *error = "no image yet on " + s.config.topics.camera_image;
    return false;
  }
  *image = s.image;
  image->stamp = s.image_stamp;
  return true;
}

bool RosPr2Driver::WriteFaucet(bool on, std::string* error) {
  Impl& s = *impl_;
  const RosTopics& t = s.config.topics;
  if (s.faucet_pub.getNumSubscribers() == 0) {
    *error = "no subscriber on " + t.faucet_command;
    return false;
  }
  std::unique_lock<std::mutex> lock(s.mutex);
  const long long before = s.faucet_replies;
  std_msgs::Bool m;
  m.data = on;
  s.faucet_pub.publish(m);
  s.changed.wait_for(lock, std::chrono::duration<double>(s.config.faucet_timeout),
                     [&] { return s.faucet_replies > before; });
  if (s.faucet_replies == before) {
    *error = "no reply on " + t.faucet_state + " within " +
             core::NumberText(s.config.faucet_timeout) + " s";
    return false;
  }
  if (s.faucet_state != on) {
    *error = t.faucet_state + " says " + (s.faucet_state ? "on" : "off") +
             " after the request: the toggle did not happen";
    return false;
  }
  return true;
}

bool RosPr2Driver::WriteGripper(Arm arm, bool open, std::string* error) {
  Impl& s = *impl_;
  const int a = static_cast<int>(arm);
  if (s.gripper_pub[a].getNumSubscribers() == 0) {
    *error = "no subscriber on " + s.config.topics.gripper_command[a];
    return false;
  }
  std_msgs::Bool m;
  m.data = open;
  s.gripper_pub[a].publish(m);
  return true;
}

double RosPr2Driver::Now() const { return SteadySeconds(); }

void RosPr2Driver::Wait(double seconds) {
  if (seconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

const RosConfig& RosPr2Driver::config() const { return impl_->config; }
bool RosPr2Driver::stopped() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stopped;
}
std::string RosPr2Driver::stop_reason() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stop_reason;
}
void RosPr2Driver::ClearStop() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->stopped = false;
  impl_->stop_reason.clear();
}
RosDriverStats RosPr2Driver::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->stats;
}

}  // namespace assistopt::robot::ros1
