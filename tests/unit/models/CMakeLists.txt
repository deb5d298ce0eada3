ssc_unit_test(models_test
  SOURCES extra_ops_test.cc real_nvp_test.cc setter_models_test.cc
  LIBS ssc::models)
# Its own binary: it interposes malloc to count allocations.
ssc_unit_test(models_solver_test
  SOURCES solver_net_test.cc alloc_counter.cc
  LIBS ssc::models)
