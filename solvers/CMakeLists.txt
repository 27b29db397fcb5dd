# assistopt::solvers: one adapter per optimiser behind core::Optimizer, and the
# registry that builds one from a name and string options (see README.md).
# Backends (NLopt, Ipopt, Ceres) are PRIVATE: no public header includes them.
find_package(NLopt 2.7 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt>=3.11)
find_package(Ceres 2.1 REQUIRED)
# LAPACK's Bunch-Kaufman factorization behind the dense linear solver Ipopt is given
# (internal/dense_ma27.h).
find_package(LAPACK REQUIRED)

add_library(assistopt_solvers
  registry.cc
  internal/dense_ma27.cc
  internal/guarded_problem.cc
  internal/option_table.cc
  nsgd/nsgd.cc
  nlopt/nlopt_solver.cc
  ipopt/ipopt_solver.cc
  ipopt/ipopt_timers.cc
  ceres/ceres_solver.cc
  cem/cem.cc
)
add_library(assistopt::solvers ALIAS assistopt_solvers)
set_target_properties(assistopt_solvers PROPERTIES EXPORT_NAME solvers OUTPUT_NAME assistopt_solvers)
assistopt_target_defaults(assistopt_solvers)
target_include_directories(assistopt_solvers PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/assistopt>)
target_link_libraries(assistopt_solvers
  PUBLIC assistopt::core
  PRIVATE NLopt::nlopt PkgConfig::IPOPT Ceres::ceres LAPACK::LAPACK)
# In a static build the backends are exported as $<LINK_ONLY:...> dependencies, so
# the package config must find NLopt, Ceres, LAPACK and ipopt.pc too (see README.md).
set_property(GLOBAL APPEND PROPERTY ASSISTOPT_EXPORT_TARGETS assistopt_solvers)

# Public headers only: the registry and the per-solver options. internal/ and
# testing/ stay in the source tree.
install(FILES registry.h DESTINATION include/assistopt/solvers)
foreach(dir nsgd nlopt ipopt ceres cem)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/ DESTINATION include/assistopt/solvers/${dir}
    FILES_MATCHING PATTERN "*.h")
endforeach()
