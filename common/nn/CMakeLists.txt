# ssc::nn: reverse-mode autodiff over Eigen float32 tensors, parameters, optimizers,
# checkpoints.
add_library(ssc_nn
  checkpoint.cc
  graph.cc
  parallel.cc
  ops.cc
  ops_conv.cc
  optim.cc
  params.cc
)
add_library(ssc::nn ALIAS ssc_nn)
target_include_directories(ssc_nn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_nn
  PUBLIC ssc::base Eigen3::Eigen
  PRIVATE ssc_warnings ssc_arch)
# The kernels are the hot path of every learner and actor: always optimise them fully.
set_source_files_properties(ops.cc ops_conv.cc optim.cc parallel.cc PROPERTIES COMPILE_OPTIONS "-O3")
# g++ 12 reports false positives inside Eigen's AVX-512 intrinsics wrappers.
target_compile_options(ssc_nn PRIVATE -Wno-maybe-uninitialized)
