if(TARGET ssc::solver_learner)
  ssc_unit_test(solver_loss_test SOURCES impala_loss_test.cc LIBS ssc::solver_learner)
endif()
