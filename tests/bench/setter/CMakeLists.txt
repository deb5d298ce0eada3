add_executable(bench_setter bench_setter.cc)
target_link_libraries(bench_setter PRIVATE ssc::setter_train ssc::env_spec ssc::process ssc_warnings ssc_arch)
