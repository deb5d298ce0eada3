ssc_unit_test(env_test
  SOURCES conformance_test.cc registry_test.cc alchemy_test.cc location2d_test.cc
  LIBS ssc::env)
ssc_unit_test(env_tools_test SOURCES gif_writer_test.cc LIBS ssc::env_tools GIF::GIF)

# The spec side alone, reached through a static library like a learner's.
add_library(env_spec_client STATIC spec_client.cc)
target_include_directories(env_spec_client PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(env_spec_client PUBLIC ssc::base PRIVATE ssc::env_spec ssc_warnings ssc_arch)
ssc_unit_test(env_spec_test SOURCES spec_only_test.cc LIBS env_spec_client)
ssc_unit_test(room3d_render_test SOURCES room3d_render_test.cc LIBS ssc::room3d_render)

# The 3D room; includes Bullet's headers for the precision check (ssc_bullet carries the define).
ssc_unit_test(room3d_test SOURCES room3d_test.cc LIBS ssc::env ssc_bullet)
