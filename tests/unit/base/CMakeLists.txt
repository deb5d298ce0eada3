ssc_unit_test(base_test SOURCES config_test.cc rng_test.cc LIBS ssc::base)
