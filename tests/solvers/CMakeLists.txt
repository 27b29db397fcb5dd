# Tests of solvers/: one executable (each file one unit) so the static Ceres is
# linked once. `ctest -L solvers` runs them.
assistopt_add_test(assistopt_solvers_test LABEL solvers
  SOURCES
    harness_test.cc
    contract_test.cc
    registry_test.cc
    guarded_problem_test.cc
    nsgd_test.cc
    cem_test.cc
    nlopt_test.cc
    ipopt_test.cc
    dense_ma27_test.cc
    ceres_test.cc
    problems_test.cc
  LIBS assistopt::solvers)
