# assistopt::toy2d: the Box2D path-planning game of the paper's section 3.
find_package(box2d 2.4 REQUIRED)

add_library(assistopt_toy2d
  collect.cc
  evaluate.cc
  figure_data.cc
  learned_control.cc
  control.cc
  game.cc
  human.cc
  metrics.cc
  oracle.cc
  runner.cc
  world.cc
)
add_library(assistopt::toy2d ALIAS assistopt_toy2d)
set_target_properties(assistopt_toy2d PROPERTIES EXPORT_NAME toy2d OUTPUT_NAME assistopt_toy2d)
assistopt_target_defaults(assistopt_toy2d)
target_link_libraries(assistopt_toy2d
  PUBLIC assistopt::core
  PRIVATE box2d::box2d)
set_property(GLOBAL APPEND PROPERTY ASSISTOPT_EXPORT_TARGETS assistopt_toy2d)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION include/assistopt/toy2d FILES_MATCHING PATTERN "*.h")
