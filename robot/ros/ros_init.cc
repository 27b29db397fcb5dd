#include "robot/ros/ros_init.h"

#include <ros/master.h>
#include <ros/ros.h>

#include <chrono>
#include <map>
#include <mutex>

namespace assistopt::robot::ros1 {

double SteadySeconds() {
  static const auto t0 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool InitRos(const std::string& node_name, const std::string& master_uri, const std::string& ip,
             double master_timeout, std::string* error) {
  static std::mutex mutex;
  static bool initialised = false;
  static std::string initialised_master;
  std::lock_guard<std::mutex> lock(mutex);
  SteadySeconds();
  if (!initialised) {
    std::map<std::string, std::string> remappings;
    if (!master_uri.empty()) remappings["__master"] = master_uri;
    if (!ip.empty()) remappings["__ip"] = ip;
    ros::init(remappings, node_name,
              ros::init_options::NoSigintHandler | ros::init_options::AnonymousName |
                  ros::init_options::NoRosout);
    initialised = true;
    initialised_master = master_uri;
  } else if (!master_uri.empty() && master_uri != initialised_master &&
             master_uri != ros::master::getURI()) {
    if (error)
      *error = "roscpp is already initialised with master " + ros::master::getURI() +
               " (asked for " + master_uri + ")";
    return false;
  }
  ros::master::setRetryTimeout(ros::WallDuration(master_timeout));
  if (!ros::master::check()) {
    if (error) *error = "no ROS master answers at " + ros::master::getURI() + " (ROS_MASTER_URI)";
    return false;
  }
  return true;
}

}  // namespace assistopt::robot::ros1
