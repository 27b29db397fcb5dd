# assistopt::robot_sim: the simulated PR2 washing scene behind Pr2Driver (MuJoCo 2.2.2).
# ${ASSISTOPT_MUJOCO_LIB} from libmujoco-dev 2.2.2 lists a missing /usr/include/libqhull_r/ in its
# include dirs (CMake refuses it), so the header and library are found directly.
find_path(ASSISTOPT_MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(ASSISTOPT_MUJOCO_LIB mujoco REQUIRED)
# The head camera renders with MuJoCo's offscreen renderer, headless through OSMesa (Mesa's
# software GL; no display or GPU needed).
find_path(ASSISTOPT_OSMESA_INCLUDE_DIR GL/osmesa.h)
find_library(ASSISTOPT_OSMESA_LIB OSMesa)
find_library(ASSISTOPT_GL_LIB GL)
if(NOT ASSISTOPT_OSMESA_INCLUDE_DIR OR NOT ASSISTOPT_OSMESA_LIB)
  message(FATAL_ERROR "robot_sim needs OSMesa (GL/osmesa.h, libOSMesa.so): apt-get install libosmesa6-dev")
endif()
if(NOT ASSISTOPT_GL_LIB)
  message(FATAL_ERROR "robot_sim needs libGL.so: apt-get install libgl-dev")
endif()

add_library(assistopt_robot_sim
  dishes.cc
  scene.cc
  dish_surface.cc
  camera.cc
  person.cc
  sim_pr2.cc
  outcome.cc
)
add_library(assistopt::robot_sim ALIAS assistopt_robot_sim)
set_target_properties(assistopt_robot_sim PROPERTIES EXPORT_NAME robot_sim OUTPUT_NAME assistopt_robot_sim)
assistopt_target_defaults(assistopt_robot_sim)
assistopt_reproducible_fp(assistopt_robot_sim)
target_link_libraries(assistopt_robot_sim
  PUBLIC assistopt::robot
  PRIVATE Ceres::ceres ${ASSISTOPT_MUJOCO_LIB} ${ASSISTOPT_OSMESA_LIB} ${ASSISTOPT_GL_LIB})
target_include_directories(assistopt_robot_sim SYSTEM PRIVATE ${ASSISTOPT_MUJOCO_INCLUDE_DIR} ${ASSISTOPT_OSMESA_INCLUDE_DIR})
set_property(GLOBAL APPEND PROPERTY ASSISTOPT_EXPORT_TARGETS assistopt_robot_sim)
install(FILES dishes.h scene.h dish_surface.h camera.h person.h sim_pr2.h outcome.h DESTINATION include/assistopt/robot/sim)
