ssc_unit_test(rl_vtrace_test SOURCES vtrace_test.cc LIBS ssc::rl)
