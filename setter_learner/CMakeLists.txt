# setter_learner: the setter/judge training step (ssc::setter_train, no transport), the process
# loop over the shared runtime (ssc::setter_learner) and a thin main.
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

add_library(ssc_setter_learner learner.cc)
add_library(ssc::setter_learner ALIAS ssc_setter_learner)
target_include_directories(ssc_setter_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_setter_learner
  PUBLIC ssc::base
  PRIVATE ssc::setter_train ssc::env_spec ssc::dds ssc::process ssc_warnings ssc_arch)

add_executable(setter_learner main.cc)
target_link_libraries(setter_learner PRIVATE ssc::setter_learner ssc::process ssc_warnings ssc_arch)
