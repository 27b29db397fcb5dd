foreach(unit atomic_file layout lstm inference_lstm float_control_pass training_kernels training_fast_math trainer control_objective control_kernels controller model_io dataset_io parallel_for strict_json)
  assistopt_add_test(core_${unit}_test LABEL core SOURCES ${unit}_test.cc LIBS assistopt::core)
endforeach()
