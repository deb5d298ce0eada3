add_executable(bench_setter bench_setter.cc)
target_link_libraries(bench_setter PRIVATE ssc::setter_train ssc::env_spec ssc::process ssc_warnings ssc_arch)
add_executable(bench_flow_fit bench_flow_fit.cc)
target_link_libraries(bench_flow_fit PRIVATE ssc::setter_train ssc::env ssc::process ssc_warnings ssc_arch)
