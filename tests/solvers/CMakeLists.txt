# Tests of solvers are registered here.
