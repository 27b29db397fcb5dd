# End-to-end tests of the experiment programs.
if(TARGET assistopt_experiments AND ASSISTOPT_WITH_TOY2D)
  assistopt_add_test(experiments_toy2d_reproduce_test LABEL toy2d SOURCES toy2d_reproduce_test.cc
                     LIBS assistopt_experiments TIMEOUT 600)
  target_compile_definitions(experiments_toy2d_reproduce_test PRIVATE ASSISTOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(TARGET assistopt_experiments AND ASSISTOPT_WITH_TOY2D)
  assistopt_add_test(experiments_sweep_test LABEL toy2d SOURCES sweep_test.cc LIBS assistopt_experiments TIMEOUT 300)
  assistopt_add_test(experiments_sweep_shard_test LABEL toy2d SOURCES sweep_shard_test.cc
                     LIBS assistopt_experiments TIMEOUT 300)
endif()
if(TARGET assistopt_experiments AND ASSISTOPT_WITH_ROBOT)
  assistopt_add_test(experiments_robot_demo_test LABEL robot SOURCES robot_demo_test.cc
                     LIBS assistopt_experiments TIMEOUT 300)
endif()
if(TARGET assistopt_experiments AND ASSISTOPT_WITH_ROBOT)
  assistopt_add_test(experiments_robot_prepare_test LABEL robot SOURCES robot_prepare_test.cc
                     LIBS assistopt_experiments TIMEOUT 300)
  target_compile_definitions(experiments_robot_prepare_test PRIVATE ASSISTOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
if(TARGET assistopt_experiments AND ASSISTOPT_WITH_ROBOT)
  assistopt_add_test(experiments_robot_wash_test LABEL robot SOURCES robot_wash_test.cc
                     LIBS assistopt_experiments TIMEOUT 300)
  target_compile_definitions(experiments_robot_wash_test PRIVATE ASSISTOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  assistopt_add_test(experiments_robot_summary_test LABEL robot SOURCES robot_summary_test.cc
                     LIBS assistopt_experiments)
endif()
if(TARGET assistopt_experiments)
  find_package(CLI11 2.0 CONFIG REQUIRED)
  assistopt_add_test(experiments_cli_paths_test LABEL core SOURCES cli_paths_test.cc
                     LIBS assistopt_experiments CLI11::CLI11)
endif()
if(TARGET assistopt AND ASSISTOPT_WITH_ROBOT)
  add_test(NAME robot.ReproduceQuickWritesEveryOutput
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/robot_reproduce_smoke.sh $<TARGET_FILE:assistopt>
                   ${PROJECT_SOURCE_DIR}/experiments/robot/paper.yaml ${CMAKE_CURRENT_BINARY_DIR}/robot_reproduce_smoke)
  set_tests_properties(robot.ReproduceQuickWritesEveryOutput PROPERTIES LABELS robot TIMEOUT 300)
  add_test(NAME robot.CollectTakesTheSceneFromItsConfig
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/robot_collect_config_smoke.sh $<TARGET_FILE:assistopt>
                   ${PROJECT_SOURCE_DIR}/experiments/robot/checks ${CMAKE_CURRENT_BINARY_DIR}/robot_collect_config_smoke)
  set_tests_properties(robot.CollectTakesTheSceneFromItsConfig PROPERTIES LABELS robot TIMEOUT 120)
  # Hostile input (2026-12-24): robot wash ran on with its defaults for a NaN abort threshold and
  # for another command's config. Both are refused before any model is loaded.
  add_test(NAME robot.WashRefusesANanAbortThreshold
           COMMAND $<TARGET_FILE:assistopt> robot wash --phase rinse --model missing.model
                   --abort-threshold nan --out ${CMAKE_CURRENT_BINARY_DIR}/wash_nan)
  set_tests_properties(robot.WashRefusesANanAbortThreshold PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "abort-threshold: nan is outside \\(0, 1\\]")
  # Hostile input (2026-12-24): robot p-floor took --threshold nan and --out '' (./.json).
  add_test(NAME robot.PFloorRefusesANanThreshold
           COMMAND $<TARGET_FILE:assistopt> robot p-floor --prepared ${CMAKE_CURRENT_BINARY_DIR}
                   --traces ${CMAKE_CURRENT_BINARY_DIR} --threshold nan
                   --out ${CMAKE_CURRENT_BINARY_DIR}/p_floor_nan)
  set_tests_properties(robot.PFloorRefusesANanThreshold PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "threshold: nan is outside \\[0, 1\\]")
  add_test(NAME robot.PFloorRefusesAnEmptyOutputPrefix
           COMMAND $<TARGET_FILE:assistopt> robot p-floor --prepared ${CMAKE_CURRENT_BINARY_DIR}
                   --traces ${CMAKE_CURRENT_BINARY_DIR} --out "")
  set_tests_properties(robot.PFloorRefusesAnEmptyOutputPrefix PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "empty output prefix")
  add_test(NAME robot.WashRefusesAnotherCommandsConfig
           COMMAND $<TARGET_FILE:assistopt> robot wash --phase rinse --model missing.model
                   --config ${PROJECT_SOURCE_DIR}/experiments/toy2d/paper.yaml
                   --out ${CMAKE_CURRENT_BINARY_DIR}/wash_toy_config)
  set_tests_properties(robot.WashRefusesAnotherCommandsConfig PROPERTIES LABELS robot
                       PASS_REGULAR_EXPRESSION "paper.yaml: .*game")
endif()
if(TARGET assistopt AND ASSISTOPT_WITH_TOY2D)
  # The quick sweep as a 4-shard SLURM job array + merge on a single-node cluster the test
  # starts and stops (issue 13); skipped (77) where slurm-wlm / munge are missing.
  add_test(NAME cluster.SlurmShardedSweepEqualsOneProcess
           COMMAND ${PROJECT_SOURCE_DIR}/tests/cluster/slurm_sweep_test.sh $<TARGET_FILE:assistopt>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(cluster.SlurmShardedSweepEqualsOneProcess PROPERTIES LABELS cluster TIMEOUT 600
                       SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
  # Run from a folder without experiments/toy2d/paper.yaml, the default config is an error,
  # not the struct defaults (which differ from paper.yaml: issue 12 item 8).
  add_test(NAME toy2d.TheDefaultConfigIsNeverSilentlyReplaced
           COMMAND $<TARGET_FILE:assistopt> toy2d collect --out ${CMAKE_CURRENT_BINARY_DIR}/no_config_data
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(toy2d.TheDefaultConfigIsNeverSilentlyReplaced PROPERTIES LABELS toy2d
                       PASS_REGULAR_EXPRESSION "experiments/toy2d/paper.yaml: cannot open the config file")
endif()
