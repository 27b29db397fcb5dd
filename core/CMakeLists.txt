add_library(assistopt_core
  atomic_file.cc
  control_kernels.cc
  control_objective.cc
  controller.cc
  dataset_io.cc
  episode.cc
  intervals.cc
  layout.cc
  float_control_pass.cc
  float_kernels.cc
  training_fast_math.cc
  inference_lstm.cc
  training_kernels.cc
  lstm.cc
  model.cc
  model_io.cc
  no_optimizer.cc
  normalizer.cc
  parallel_for.cc
  sample_quantile.cc
  strict_json.cc
  optimizer.cc
  trainer.cc
  training_loss.cc
)
add_library(assistopt::core ALIAS assistopt_core)
set_target_properties(assistopt_core PROPERTIES EXPORT_NAME core OUTPUT_NAME assistopt_core)
assistopt_target_defaults(assistopt_core)
# SampleQuantile's arithmetic as written (sample_quantile.cc); the rest of core keeps
# contraction, with which its committed results were made (cmake/AssistoptCompileOptions.cmake).
set_source_files_properties(sample_quantile.cc PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(assistopt_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/assistopt>)
target_link_libraries(assistopt_core
  PUBLIC Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION include/assistopt/core FILES_MATCHING PATTERN "*.h"
  PATTERN internal EXCLUDE)
