# Tests of toy2d (ctest -L toy2d).
assistopt_add_test(toy2d_game_test LABEL toy2d SOURCES game_test.cc LIBS assistopt::toy2d)
assistopt_add_test(toy2d_human_test LABEL toy2d SOURCES human_test.cc LIBS assistopt::toy2d)
assistopt_add_test(toy2d_runner_test LABEL toy2d SOURCES runner_test.cc LIBS assistopt::toy2d)
assistopt_add_test(toy2d_collect_test LABEL toy2d SOURCES collect_test.cc LIBS assistopt::toy2d)
assistopt_add_test(toy2d_metrics_test LABEL toy2d SOURCES metrics_test.cc LIBS assistopt::toy2d)
assistopt_add_test(toy2d_plot_test LABEL toy2d SOURCES plot_test.cc LIBS assistopt::toy2d)
assistopt_add_test(toy2d_oracle_test LABEL toy2d SOURCES oracle_test.cc LIBS assistopt::toy2d)
