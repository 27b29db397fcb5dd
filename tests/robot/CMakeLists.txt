# Tests of robot (label "robot").
assistopt_add_test(robot_pr2_model_test LABEL robot SOURCES pr2_model_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_ik_test LABEL robot SOURCES ik_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_pr2_driver_test LABEL robot SOURCES pr2_driver_test.cc LIBS assistopt::robot)
