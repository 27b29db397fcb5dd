cmake_minimum_required(VERSION 3.20)
project(assistopt VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the model is small, so the cost that matters is overhead.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Module libraries are shared so that their backends (NLopt, Ipopt, Ceres,
# Box2D, MuJoCo, ...) stay private: an installed consumer needs only Eigen.
option(BUILD_SHARED_LIBS "Build the assistopt:: libraries as shared libraries" ON)
option(ASSISTOPT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(ASSISTOPT_BUILD_BENCHMARKS "Build the Google Benchmark binary assistopt_bench" ON)
option(ASSISTOPT_NATIVE "Compile for this machine's CPU (-march=native)" ON)
option(ASSISTOPT_WITH_SOLVERS "Build the solver adapters (NLopt, Ipopt, Ceres, ...)" ON)
option(ASSISTOPT_WITH_TOY2D "Build the Box2D toy game" ON)
option(ASSISTOPT_WITH_ROBOT "Build the PR2 washing task (MuJoCo, Ceres, OpenCV)" ON)
option(ASSISTOPT_WITH_ROS "Build the ROS 1 driver backend (robot/ros) when roscpp is found" ON)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AssistoptCompileOptions)
include(AssistoptSanitizers)
include(AssistoptAllocator)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)

add_subdirectory(core)
if(ASSISTOPT_WITH_SOLVERS)
  add_subdirectory(solvers)
endif()
if(ASSISTOPT_WITH_TOY2D)
  add_subdirectory(toy2d)
endif()
if(ASSISTOPT_WITH_ROBOT)
  add_subdirectory(robot)
  if(ASSISTOPT_WITH_ROS)
    add_subdirectory(robot/ros)
  endif()
endif()
add_subdirectory(experiments)

if(ASSISTOPT_BUILD_TESTS)
  enable_testing()
  include(AssistoptTesting)
  add_subdirectory(tests)
endif()

include(AssistoptInstall)
