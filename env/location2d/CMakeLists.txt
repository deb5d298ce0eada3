ssc_add_env(location2d SPEC_SOURCES location2d_spec.cc SOURCES location2d.cc)
