# The robot side, split by dependency so a real-robot build needs no simulator:
#   assistopt::robot      PR2 model, Ceres IK, the Pr2Driver seam, the fake driver (Ceres only)
#   assistopt::robot_sim  the MuJoCo PR2 washing scene (sim/)
#   assistopt::washing    the paper's section 4 on any Pr2Driver (washing/)
find_package(Ceres 2.1 REQUIRED)

add_library(assistopt_robot
  pr2_model.cc
  ik.cc
  pr2_driver.cc
  fake_driver.cc
  wash_phase.cc
  camera_model.cc
)
add_library(assistopt::robot ALIAS assistopt_robot)
set_target_properties(assistopt_robot PROPERTIES EXPORT_NAME robot OUTPUT_NAME assistopt_robot)
assistopt_target_defaults(assistopt_robot)
assistopt_reproducible_fp(assistopt_robot)
target_include_directories(assistopt_robot PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/assistopt>)
target_link_libraries(assistopt_robot PUBLIC assistopt::core PRIVATE Ceres::ceres)
set_property(GLOBAL APPEND PROPERTY ASSISTOPT_EXPORT_TARGETS assistopt_robot)
install(FILES pr2_model.h ik.h pr2_driver.h fake_driver.h wash_phase.h camera_model.h DESTINATION include/assistopt/robot)

# Lean OpenCV (libopencv-core-dev + libopencv-imgproc-dev) ships no OpenCVConfig.cmake.
find_path(ASSISTOPT_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(ASSISTOPT_OPENCV_CORE_LIB opencv_core REQUIRED)
find_library(ASSISTOPT_OPENCV_IMGPROC_LIB opencv_imgproc REQUIRED)

add_subdirectory(sim)
add_subdirectory(washing)
