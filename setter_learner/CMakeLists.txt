# setter_learner: the setter/judge training step (ssc::setter_train, no transport), the process
# loop over the shared runtime (ssc::setter_learner) and a thin main.
#
# The loss terms (terms/) register themselves at static initialisation from objects nothing
# references by symbol, so the archive is linked whole ($<LINK_LIBRARY:WHOLE_ARCHIVE,...>, as
# env/CMakeLists.txt does for the envs): link it only through ssc::setter_train.
add_library(ssc_setter_train_lib STATIC
  setter_example.cc
  setter_metrics.cc
  setter_trainer.cc
  terms/term.cc
  terms/coverage.cc
  terms/desirability.cc
  terms/entropy_floor.cc
  terms/feasibility.cc
  terms/support.cc
  terms/validity.cc
)
target_include_directories(ssc_setter_train_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_setter_train_lib
  PUBLIC ssc::base ssc::nn ssc::models
  PRIVATE ssc_warnings ssc_arch)
add_library(ssc_setter_train INTERFACE)
target_link_libraries(ssc_setter_train INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,ssc_setter_train_lib>")
add_library(ssc::setter_train ALIAS ssc_setter_train)

add_library(ssc_setter_learner learner.cc)
add_library(ssc::setter_learner ALIAS ssc_setter_learner)
target_include_directories(ssc_setter_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_setter_learner
  PUBLIC ssc::base
  PRIVATE ssc::setter_train ssc::env_spec ssc::dds ssc::process ssc_warnings ssc_arch)

add_executable(setter_learner main.cc)
target_link_libraries(setter_learner PRIVATE ssc::setter_learner ssc::process ssc_warnings ssc_arch)
