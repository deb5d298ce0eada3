# The learner alone, in-process (the system benchmark's learner baseline; no DDS).
if(TARGET ssc::solver_learner AND TARGET ssc::actor)
  add_executable(bench_learner_alone bench_learner_alone.cc)
  target_link_libraries(bench_learner_alone
    PRIVATE ssc::solver_learner ssc::actor ssc::models ssc::nn ssc::env ssc::base ssc_warnings ssc_arch)
endif()

# The config's environments behind a pipe, for the PyTorch A2C baseline (torch_a2c.py).
if(TARGET ssc::actor)
  add_executable(env_pipe env_pipe.cc)
  target_link_libraries(env_pipe PRIVATE ssc::actor ssc::models ssc::env ssc::base ssc_warnings ssc_arch)
endif()
