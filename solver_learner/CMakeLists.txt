# solver_learner: IMPALA / V-trace learner of the solver (a library with the loop, a thin main).
add_library(ssc_solver_learner
  batch.cc
  impala_loss.cc
  learner.cc
  trainer.cc
)
add_library(ssc::solver_learner ALIAS ssc_solver_learner)
target_include_directories(ssc_solver_learner PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_solver_learner
  PUBLIC ssc::base ssc::trajectory ssc::rl ssc::nn ssc::models
  PRIVATE ssc::env_spec ssc::dds ssc::process ssc_warnings ssc_arch)

ssc_config_table(ssc_solver_learner_keys SOURCES learner_keys.cc trainer_keys.cc
                 LIBS ssc::trajectory ssc::rl ssc::nn ssc::models)

add_executable(solver_learner main.cc)
target_link_libraries(solver_learner PRIVATE ssc::solver_learner ssc::process ssc_warnings ssc_arch)
