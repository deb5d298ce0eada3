ssc_unit_test(nn_test SOURCES grad_check_test.cc graph_test.cc optim_test.cc checkpoint_test.cc conv_test.cc
  LIBS ssc::nn)
ssc_unit_test(nn_grad_double_test SOURCES grad_check_double_test.cc LIBS ssc::nn)
ssc_unit_test(nn_kernels_test SOURCES kernels_test.cc LIBS ssc::nn)

# The slower kernel paths on any machine (common/nn/kernels.h): the active path follows
# SSC_KERNELS, and the ops' tests (conv forward against loops, every op's gradient check)
# pass on it.
foreach(isa IN ITEMS plain avx2)
  add_test(NAME nn_kernels_env_${isa} COMMAND nn_kernels_test --gtest_filter=KernelsEnv.*)
  add_test(NAME nn_ops_on_${isa} COMMAND nn_test --gtest_filter=*ConvShapes*:MaxPool.*:GradCheck.*:Conv.*)
  add_test(NAME nn_grad_double_on_${isa} COMMAND nn_grad_double_test)
  set_tests_properties(nn_kernels_env_${isa} nn_ops_on_${isa} nn_grad_double_on_${isa} PROPERTIES LABELS unit ENVIRONMENT SSC_KERNELS=${isa}
    SKIP_REGULAR_EXPRESSION "cannot run the ${isa} kernels")
endforeach()

# Each path's object exports only its entry and holds only its own instruction set.
get_property(ssc_nn_kernel_objects GLOBAL PROPERTY SSC_NN_KERNEL_OBJECTS)
add_test(NAME nn_kernel_objects
  COMMAND ${CMAKE_COMMAND} "-DOBJECTS=${ssc_nn_kernel_objects}" -DNM=${CMAKE_NM} -DOBJDUMP=${CMAKE_OBJDUMP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_kernel_objects.cmake)
set_tests_properties(nn_kernel_objects PROPERTIES LABELS unit)
