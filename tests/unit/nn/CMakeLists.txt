ssc_unit_test(nn_test SOURCES grad_check_test.cc graph_test.cc optim_test.cc checkpoint_test.cc conv_test.cc
  LIBS ssc::nn)
ssc_unit_test(nn_grad_double_test SOURCES grad_check_double_test.cc LIBS ssc::nn)
