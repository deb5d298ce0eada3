ssc_unit_test(rl_vtrace_test SOURCES vtrace_test.cc LIBS ssc::rl)
ssc_unit_test(rl_stats_test SOURCES stats_test.cc LIBS ssc::rl)
