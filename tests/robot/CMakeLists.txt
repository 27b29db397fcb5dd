# Tests of robot are registered here.
