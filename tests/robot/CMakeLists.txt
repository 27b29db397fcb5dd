# Tests of robot, robot_sim and washing (label "robot").
assistopt_add_test(robot_pr2_model_test LABEL robot SOURCES pr2_model_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_ik_test LABEL robot SOURCES ik_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_pr2_driver_test LABEL robot SOURCES pr2_driver_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_dishes_test LABEL robot SOURCES dishes_test.cc LIBS assistopt::robot_sim)
assistopt_add_test(robot_sim_pr2_test LABEL robot SOURCES sim_pr2_test.cc LIBS assistopt::robot_sim)
assistopt_add_test(robot_washing_test LABEL robot SOURCES washing_test.cc
                   LIBS assistopt::washing assistopt::robot_sim)
