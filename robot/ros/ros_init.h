// Process-wide roscpp set-up shared by the driver and the server (private to robot/ros).
#pragma once

#include <string>

namespace assistopt::robot::ros1 {

// ros::init once per process (remapping __master / __ip from the arguments when they are
// not empty, no SIGINT handler, no /rosout), roscpp's master retry limited to
// master_timeout, then a master check. False and the reason when the master does not
// answer or a second call asks for another master.
bool InitRos(const std::string& node_name, const std::string& master_uri, const std::string& ip,
             double master_timeout, std::string* error);

// Seconds on the steady clock since the first call in this process.
double SteadySeconds();

}  // namespace assistopt::robot::ros1
