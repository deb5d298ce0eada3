ssc_add_env(alchemy SPEC_SOURCES alchemy_spec.cc SOURCES alchemy.cc)
