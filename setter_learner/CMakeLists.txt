# setter_learner: the setter/judge training library (no transport). The process main and its
# DDS loop are added on top of ssc::setter_train.
add_library(ssc_setter_train
  setter_example.cc
  setter_metrics.cc
  setter_trainer.cc
)
add_library(ssc::setter_train ALIAS ssc_setter_train)
target_include_directories(ssc_setter_train PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_setter_train
  PUBLIC ssc::base ssc::nn ssc::models
  PRIVATE ssc_warnings ssc_arch)
