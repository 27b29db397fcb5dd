# assistopt::robot_ros: the ROS 1 backend of Pr2Driver (roscpp from Debian, see
# docs/pr2_interface.md sec. 2) and the assistopt_pr2_sim node. Built only when roscpp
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

# control_msgs/FollowJointTrajectory (not packaged by Debian): C++ headers generated at
# build time from msg/control_msgs with Debian's genaction.py and gen_cpp.py, run by
# /usr/bin/python3 (a pyenv python3 on PATH cannot see genmsg). MD5 sums: see the test.
pkg_check_modules(ROS_ACTIONLIB QUIET IMPORTED_TARGET GLOBAL actionlib actionlib_msgs)
find_program(ASSISTOPT_ROS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(genaction /usr/lib/actionlib_msgs/genaction.py)
set(gencpp /usr/lib/gencpp/gen_cpp.py)
if(ROS_ACTIONLIB_FOUND AND ASSISTOPT_ROS_PYTHON AND EXISTS ${genaction} AND EXISTS ${gencpp}
   AND EXISTS /usr/share/trajectory_msgs/msg AND EXISTS /usr/share/actionlib_msgs/msg)
  set(ASSISTOPT_ROS_ACTION ON CACHE INTERNAL "")
  set(msg_src ${CMAKE_CURRENT_SOURCE_DIR}/msg/control_msgs)
  set(gen_msg ${CMAKE_CURRENT_BINARY_DIR}/gen/msg)
  set(gen_inc ${CMAKE_CURRENT_BINARY_DIR}/gen/include)
  set(action_msgs Action ActionGoal ActionResult ActionFeedback Goal Result Feedback)
  set(headers ${gen_inc}/control_msgs/JointTolerance.h)
  set(commands COMMAND ${ASSISTOPT_ROS_PYTHON} ${genaction} -o ${gen_msg}
                       ${msg_src}/action/FollowJointTrajectory.action)
  set(include_flags -Icontrol_msgs:${gen_msg} -Icontrol_msgs:${msg_src}/msg
      -Istd_msgs:/usr/share/std_msgs/msg -Igeometry_msgs:/usr/share/geometry_msgs/msg
      -Itrajectory_msgs:/usr/share/trajectory_msgs/msg -Iactionlib_msgs:/usr/share/actionlib_msgs/msg)
  foreach(m ${action_msgs})
    list(APPEND headers ${gen_inc}/control_msgs/FollowJointTrajectory${m}.h)
    list(APPEND commands COMMAND ${ASSISTOPT_ROS_PYTHON} ${gencpp}
         ${gen_msg}/FollowJointTrajectory${m}.msg -p control_msgs -o ${gen_inc}/control_msgs
         -e /usr/share/gencpp ${include_flags})
  endforeach()
  list(APPEND commands COMMAND ${ASSISTOPT_ROS_PYTHON} ${gencpp} ${msg_src}/msg/JointTolerance.msg
       -p control_msgs -o ${gen_inc}/control_msgs -e /usr/share/gencpp ${include_flags})
  add_custom_command(OUTPUT ${headers} ${commands}
    DEPENDS ${msg_src}/action/FollowJointTrajectory.action ${msg_src}/msg/JointTolerance.msg
    COMMENT "Generating control_msgs (FollowJointTrajectory) C++ headers" VERBATIM)
  add_custom_target(assistopt_control_msgs DEPENDS ${headers})
  set(ASSISTOPT_CONTROL_MSGS_INCLUDE_DIR ${gen_inc} CACHE INTERNAL "")
else()
  set(ASSISTOPT_ROS_ACTION OFF CACHE INTERNAL "")
  message(STATUS "assistopt: actionlib or genmsg/gencpp missing: follow_joint_trajectory is off")
endif()

add_library(assistopt_robot_ros
  ros_config.cc
  ros_init.cc
  ros_driver.cc
  ros_server.cc
)
if(ASSISTOPT_ROS_ACTION)
  add_dependencies(assistopt_robot_ros assistopt_control_msgs)
  target_include_directories(assistopt_robot_ros SYSTEM PRIVATE ${ASSISTOPT_CONTROL_MSGS_INCLUDE_DIR})
  target_link_libraries(assistopt_robot_ros PRIVATE PkgConfig::ROS_ACTIONLIB)
  target_compile_definitions(assistopt_robot_ros PRIVATE ASSISTOPT_ROS_ACTION=1)
endif()
add_library(assistopt::robot_ros ALIAS assistopt_robot_ros)
set_target_properties(assistopt_robot_ros PROPERTIES EXPORT_NAME robot_ros OUTPUT_NAME assistopt_robot_ros)
assistopt_target_defaults(assistopt_robot_ros)
target_include_directories(assistopt_robot_ros PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/assistopt>)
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
target_link_libraries(assistopt_pr2_sim PRIVATE assistopt_robot_ros assistopt::robot_sim CLI11::CLI11)
set_property(GLOBAL APPEND PROPERTY ASSISTOPT_EXPORT_TARGETS assistopt_robot_ros)
install(FILES ros_config.h ros_driver.h ros_server.h DESTINATION include/assistopt/robot/ros)
install(TARGETS assistopt_pr2_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES config/pr2.json DESTINATION share/assistopt/ros)
