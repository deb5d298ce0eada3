# ssc::rl: reinforcement-learning maths independent of the autodiff (V-trace).
add_library(ssc_rl
  vtrace.cc
)
add_library(ssc::rl ALIAS ssc_rl)
target_include_directories(ssc_rl PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_rl
  PUBLIC ssc::base Eigen3::Eigen
  PRIVATE ssc_warnings ssc_arch)
