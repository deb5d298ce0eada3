# setter_learner: the setter/judge training step (ssc::setter_train, no transport), the process
# loop over the shared runtime (ssc::setter_learner) and a thin main.
#
# The loss terms (terms/) are config tables as well as code: each term's file declares its
# keys and registers itself and them at static initialisation, so adding a term is adding one
# file here. One YAML file drives every process, so every executable must know every term's
# keys: the term files are linked into every executable with the other config tables (their
# objects use ssc::models and ssc::nn, which every executable then links), not into
# ssc::setter_train, which finds the terms by name at run time (FindSetterTerm).
add_library(ssc_setter_train STATIC
  goal_gan_trainer.cc
  setter_example.cc
  setter_metrics.cc
  setter_trainer.cc
)
add_library(ssc::setter_train ALIAS ssc_setter_train)
target_include_directories(ssc_setter_train PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_setter_train
  PUBLIC ssc::base ssc::nn ssc::models
  PRIVATE ssc_warnings ssc_arch)

ssc_config_table(ssc_setter_keys
  SOURCES
    goal_gan_keys.cc
    learner_keys.cc
    setter_trainer_keys.cc
    terms/term.cc
    terms/coverage.cc
    terms/desirability.cc
    terms/entropy_floor.cc
    terms/feasibility.cc
    terms/support.cc
    terms/validity.cc
  LINK ssc::models ssc::nn)

add_library(ssc_setter_learner setter_role.cc learner.cc goal_gan_learner.cc)
add_library(ssc::setter_learner ALIAS ssc_setter_learner)
target_include_directories(ssc_setter_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_setter_learner
  PUBLIC ssc::base
  PRIVATE ssc::setter_train ssc::env_spec ssc::dds ssc::process ssc_warnings ssc_arch)

add_executable(setter_learner main.cc)
target_link_libraries(setter_learner PRIVATE ssc::setter_learner ssc::process ssc_warnings ssc_arch)
