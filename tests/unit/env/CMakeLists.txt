ssc_unit_test(env_test
  SOURCES conformance_test.cc registry_test.cc alchemy_test.cc location2d_test.cc
  LIBS ssc::env)
ssc_unit_test(env_tools_test SOURCES gif_writer_test.cc LIBS ssc::env_tools GIF::GIF)
