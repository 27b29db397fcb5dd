assistopt_add_test(core_layout_test LABEL core SOURCES layout_test.cc LIBS assistopt::core)
