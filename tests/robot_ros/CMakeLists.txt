# Tests of the ROS 1 backend (label "ros"). ros_driver_test starts its own rosmaster on a
# free loopback port per test case and the assistopt_pr2_sim node.
assistopt_add_test(robot_ros_config_test LABEL ros TIMEOUT 60
  SOURCES ros_config_test.cc LIBS assistopt::robot_ros)
target_compile_definitions(robot_ros_config_test PRIVATE
  ASSISTOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(ASSISTOPT_ROS_ACTION)
  assistopt_add_test(robot_ros_control_msgs_test LABEL ros TIMEOUT 60
    SOURCES control_msgs_test.cc LIBS PkgConfig::ROS)
  add_dependencies(robot_ros_control_msgs_test assistopt_control_msgs)
  target_include_directories(robot_ros_control_msgs_test SYSTEM PRIVATE
    ${ASSISTOPT_CONTROL_MSGS_INCLUDE_DIR})
  set_source_files_properties(control_msgs_test.cc PROPERTIES COMPILE_OPTIONS "${ASSISTOPT_ROS_CXX17}")
endif()

if(ASSISTOPT_ROSMASTER)
  assistopt_add_test(robot_ros_driver_test LABEL ros TIMEOUT 90
    SOURCES ros_driver_test.cc LIBS assistopt::robot_ros assistopt::robot_sim assistopt::washing PkgConfig::ROS)
  target_compile_definitions(robot_ros_driver_test PRIVATE
    ASSISTOPT_ROSMASTER="${ASSISTOPT_ROSMASTER}"
    ASSISTOPT_PR2_SIM="$<TARGET_FILE:assistopt_pr2_sim>")
  add_dependencies(robot_ros_driver_test assistopt_pr2_sim)
  if(ASSISTOPT_ROS_ACTION)
    add_dependencies(robot_ros_driver_test assistopt_control_msgs)
    target_include_directories(robot_ros_driver_test SYSTEM PRIVATE ${ASSISTOPT_CONTROL_MSGS_INCLUDE_DIR})
    target_link_libraries(robot_ros_driver_test PRIVATE PkgConfig::ROS_ACTIONLIB)
    target_compile_definitions(robot_ros_driver_test PRIVATE ASSISTOPT_ROS_ACTION=1)
  endif()
  assistopt_add_test(robot_ros_washing_test LABEL ros TIMEOUT 90
    SOURCES ros_washing_test.cc LIBS assistopt::robot_ros assistopt::robot_sim assistopt::washing assistopt::solvers)
  target_compile_definitions(robot_ros_washing_test PRIVATE
    ASSISTOPT_ROSMASTER="${ASSISTOPT_ROSMASTER}"
    ASSISTOPT_PR2_SIM="$<TARGET_FILE:assistopt_pr2_sim>")
  add_dependencies(robot_ros_washing_test assistopt_pr2_sim)
  # Includes ROS message headers (see robot/ros/CMakeLists.txt): C++17.
  set_source_files_properties(ros_driver_test.cc PROPERTIES COMPILE_OPTIONS "${ASSISTOPT_ROS_CXX17}")
else()
  message(STATUS "assistopt: rosmaster not found: the ROS loopback tests are skipped")
endif()
