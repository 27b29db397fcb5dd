# assistopt::robot: PR2 model and IK (Ceres), the Pr2Driver seam, a simulated PR2
# washing scene in MuJoCo, and the washing task's initial trajectories.
find_package(Ceres 2.1 REQUIRED)
# ${ASSISTOPT_MUJOCO_LIB} from libmujoco-dev 2.2.2 lists a missing /usr/include/libqhull_r/ in its
# include dirs (CMake refuses it), so the header and library are found directly.
find_path(ASSISTOPT_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(ASSISTOPT_MUJOCO_LIB mujoco REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo>=1.16)

# Lean OpenCV (libopencv-core-dev + libopencv-imgproc-dev) ships no OpenCVConfig.cmake.
find_path(ASSISTOPT_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(ASSISTOPT_OPENCV_CORE_LIB opencv_core REQUIRED)
find_library(ASSISTOPT_OPENCV_IMGPROC_LIB opencv_imgproc REQUIRED)

set(robot_sources
  pr2_model.cc
  ik.cc
  pr2_driver.cc
  fake_driver.cc
)
set(robot_optional_sources
  sim/dishes.cc
  sim/scene.cc
  sim/dish_surface.cc
  sim/camera.cc
  sim/person.cc
  sim/sim_pr2.cc
  washing/trajectories.cc
  washing/figures.cc
  washing/demo.cc
)
foreach(f ${robot_optional_sources})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
    list(APPEND robot_sources ${f})
  endif()
endforeach()

add_library(assistopt_robot ${robot_sources})
add_library(assistopt::robot ALIAS assistopt_robot)
set_target_properties(assistopt_robot PROPERTIES EXPORT_NAME robot OUTPUT_NAME assistopt_robot)
assistopt_target_defaults(assistopt_robot)
target_include_directories(assistopt_robot PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(assistopt_robot
  PUBLIC assistopt::core
  PRIVATE Ceres::ceres ${ASSISTOPT_MUJOCO_LIB} ${ASSISTOPT_OPENCV_IMGPROC_LIB} ${ASSISTOPT_OPENCV_CORE_LIB} PkgConfig::CAIRO
          nlohmann_json::nlohmann_json)
target_include_directories(assistopt_robot SYSTEM PRIVATE ${ASSISTOPT_OPENCV_INCLUDE_DIR} ${ASSISTOPT_MUJOCO_INCLUDE_DIR})
set_property(GLOBAL APPEND PROPERTY ASSISTOPT_EXPORT_TARGETS assistopt_robot)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION include/robot FILES_MATCHING PATTERN "*.h")
