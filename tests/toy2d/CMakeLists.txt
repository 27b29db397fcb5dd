# Tests of toy2d (ctest -L toy2d).
assistopt_add_test(toy2d_game_test LABEL toy2d SOURCES game_test.cc LIBS assistopt::toy2d)
assistopt_add_test(toy2d_metrics_test LABEL toy2d SOURCES metrics_test.cc LIBS assistopt::toy2d)
