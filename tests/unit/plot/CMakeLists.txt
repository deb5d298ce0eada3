ssc_unit_test(plot_test SOURCES density_file_test.cc metrics_file_test.cc LIBS ssc::plot)
