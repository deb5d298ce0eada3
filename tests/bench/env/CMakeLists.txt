add_executable(bench_env bench_env.cc)
target_link_libraries(bench_env PRIVATE ssc::env ssc::base ssc_warnings ssc_arch)
add_executable(bench_render bench_render.cc)
target_link_libraries(bench_render PRIVATE ssc::room3d_render ssc::base ssc_warnings ssc_arch)
