ssc_unit_test(setter_test
  SOURCES goal_gan_test.cc setter_losses_test.cc setter_trainer_test.cc
  LIBS ssc::setter_train ssc::models)
