ssc_unit_test(plot_test SOURCES metrics_file_test.cc LIBS ssc::plot)
