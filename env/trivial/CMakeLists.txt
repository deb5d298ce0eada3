ssc_add_env(trivial SPEC_SOURCES trivial_spec.cc SOURCES trivial.cc)
