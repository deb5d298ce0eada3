ssc_unit_test(base_test SOURCES config_test.cc flags_test.cc json_test.cc rng_test.cc watchdog_test.cc LIBS ssc::base)
ssc_unit_test(shutdown_test SOURCES shutdown_test.cc LIBS ssc::base)
