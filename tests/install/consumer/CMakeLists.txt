# A tiny project that uses an installed assistopt the way a user would.
cmake_minimum_required(VERSION 3.20)
project(assistopt_consumer LANGUAGES CXX)
find_package(assistopt CONFIG REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE assistopt::core)
if(TARGET assistopt::solvers)
  target_link_libraries(consumer PRIVATE assistopt::solvers)
  target_compile_definitions(consumer PRIVATE HAVE_SOLVERS=1)
endif()
if(TARGET assistopt::robot)
  target_link_libraries(consumer PRIVATE assistopt::robot)
  target_compile_definitions(consumer PRIVATE HAVE_ROBOT=1)
endif()
# Deliberately no -march: the consumer compiles for the generic x86-64 baseline while the
# libraries were built for this CPU.
target_compile_features(consumer PRIVATE cxx_std_20)
