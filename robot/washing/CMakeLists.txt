# assistopt::washing: the paper's section 4 (initial trajectories, collection, labelling,
# preprocessing, dirt detection, the washing loop) on any Pr2Driver. It includes no
# simulator header: what wires the simulator (or ROS) in lives with the CLI (experiments/).
find_package(PkgConfig REQUIRED)
# OMPL plans the place-and-return motion in joint space (Debian libompl-dev; its config names
# three Boost libraries it does not need, which scripts/setup.sh installs).
find_package(ompl REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo>=1.16)

add_library(assistopt_washing
  trajectories.cc
  figures.cc
  labeller.cc
  preprocess.cc
  dirt_detector.cc
  collect.cc
  assist_metrics.cc
  references.cc
  wash_controller.cc
  recovery.cc
  camera_dirt_source.cc
)
add_library(assistopt::washing ALIAS assistopt_washing)
set_target_properties(assistopt_washing PROPERTIES EXPORT_NAME washing OUTPUT_NAME assistopt_washing)
assistopt_target_defaults(assistopt_washing)
assistopt_reproducible_fp(assistopt_washing)
target_link_libraries(assistopt_washing
  PUBLIC assistopt::robot
  PRIVATE Ceres::ceres ${ASSISTOPT_OPENCV_IMGPROC_LIB} ${ASSISTOPT_OPENCV_CORE_LIB} PkgConfig::CAIRO
          nlohmann_json::nlohmann_json ${OMPL_LIBRARIES})
target_include_directories(assistopt_washing SYSTEM PRIVATE ${ASSISTOPT_OPENCV_INCLUDE_DIR} ${OMPL_INCLUDE_DIRS})
set_property(GLOBAL APPEND PROPERTY ASSISTOPT_EXPORT_TARGETS assistopt_washing)
install(FILES trajectories.h figures.h labeller.h preprocess.h dirt_detector.h collect.h assist_metrics.h references.h wash_controller.h
  recovery.h camera_dirt_source.h DESTINATION include/assistopt/robot/washing)
