# assistopt::robot_ros: the ROS 1 backend of Pr2Driver (roscpp from Debian, see
# ../shared/notes/pr2.md sec. 2) and the assistopt_pr2_sim node. Built only when roscpp
# and the message packages are found; scripts/setup.sh installs them.
find_package(PkgConfig REQUIRED)
include(GNUInstallDirs)
pkg_check_modules(ROS QUIET IMPORTED_TARGET GLOBAL
  roscpp rosconsole roscpp_serialization rostime std_msgs geometry_msgs sensor_msgs trajectory_msgs)
if(NOT ROS_FOUND)
  message(STATUS "assistopt: roscpp not found: the ROS 1 backend (robot/ros) is skipped "
                 "(scripts/setup.sh installs libroscpp-dev and the message packages)")
  return()
endif()
find_program(ASSISTOPT_ROSMASTER rosmaster)
message(STATUS "assistopt: ROS 1 backend on (roscpp ${ROS_roscpp_VERSION}, rosmaster: ${ASSISTOPT_ROSMASTER})")

add_library(assistopt_robot_ros
  ros_config.cc
  ros_init.cc
  ros_driver.cc
  ros_server.cc
)
add_library(assistopt::robot_ros ALIAS assistopt_robot_ros)
set_target_properties(assistopt_robot_ros PROPERTIES EXPORT_NAME robot_ros OUTPUT_NAME assistopt_robot_ros)
assistopt_target_defaults(assistopt_robot_ros)
target_include_directories(assistopt_robot_ros PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# The generated ROS 1 message headers use std::allocator<void>::rebind, which C++20
# removed: the files that include ROS headers are compiled as C++17 (ABI-compatible with
# the C++20 rest under GCC/libstdc++; only they see ROS).
set(ASSISTOPT_ROS_CXX17 -std=c++17 CACHE INTERNAL "")
set_source_files_properties(ros_init.cc ros_driver.cc ros_server.cc
  PROPERTIES COMPILE_OPTIONS "${ASSISTOPT_ROS_CXX17}")
# ROS headers and libraries stay private: the public headers use no ROS type.
target_link_libraries(assistopt_robot_ros
  PUBLIC assistopt::robot
  PRIVATE PkgConfig::ROS nlohmann_json::nlohmann_json)

find_package(CLI11 2.0 CONFIG REQUIRED)
add_executable(assistopt_pr2_sim sim_node_main.cc)
assistopt_target_defaults(assistopt_pr2_sim)
target_link_libraries(assistopt_pr2_sim PRIVATE assistopt_robot_ros assistopt::robot CLI11::CLI11)
install(TARGETS assistopt_robot_ros assistopt_pr2_sim
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES config/pr2.json DESTINATION share/assistopt/ros)
