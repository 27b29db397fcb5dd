# Tests of robot, robot_sim and washing (label "robot").
assistopt_add_test(robot_pr2_model_test LABEL robot SOURCES pr2_model_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_ik_test LABEL robot SOURCES ik_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_pr2_driver_test LABEL robot SOURCES pr2_driver_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_dishes_test LABEL robot SOURCES dishes_test.cc LIBS assistopt::robot_sim)
assistopt_add_test(robot_sim_pr2_test LABEL robot SOURCES sim_pr2_test.cc LIBS assistopt::robot_sim)
assistopt_add_test(robot_washing_test LABEL robot SOURCES washing_test.cc
                   LIBS assistopt::washing assistopt::robot_sim)
assistopt_add_test(robot_camera_model_test LABEL robot SOURCES camera_model_test.cc LIBS assistopt::robot)
assistopt_add_test(robot_person_test LABEL robot SOURCES person_test.cc LIBS assistopt::robot_sim)
assistopt_add_test(robot_sim_camera_test LABEL robot SOURCES sim_camera_test.cc LIBS assistopt::robot_sim)
assistopt_add_test(washing_labeller_test LABEL robot SOURCES labeller_test.cc LIBS assistopt::washing)
assistopt_add_test(washing_preprocess_test LABEL robot SOURCES preprocess_test.cc LIBS assistopt::washing)
assistopt_add_test(washing_dirt_detector_test LABEL robot SOURCES dirt_detector_test.cc
                   LIBS assistopt::washing)
target_include_directories(washing_dirt_detector_test SYSTEM PRIVATE ${ASSISTOPT_OPENCV_INCLUDE_DIR})
target_link_libraries(washing_dirt_detector_test PRIVATE ${ASSISTOPT_OPENCV_IMGPROC_LIB} ${ASSISTOPT_OPENCV_CORE_LIB})
assistopt_add_test(washing_collect_test LABEL robot SOURCES collect_test.cc
                   LIBS assistopt::washing assistopt::robot_sim)
assistopt_add_test(washing_assist_metrics_test LABEL robot SOURCES assist_metrics_test.cc LIBS assistopt::washing)
assistopt_add_test(washing_references_test LABEL robot SOURCES references_test.cc LIBS assistopt::washing)
assistopt_add_test(washing_wash_controller_test LABEL robot SOURCES wash_controller_test.cc
                   LIBS assistopt::washing assistopt::solvers)
assistopt_add_test(washing_recovery_test LABEL robot SOURCES recovery_test.cc
                   LIBS assistopt::washing assistopt::robot_sim)
