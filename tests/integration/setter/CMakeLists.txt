# Real solver_learner + setter_learner + actor processes over DDS on localhost (own domain and
# partition per test). alchemy and setter_restart run the setter conditioned on the first
# observation on a small alchemy; goal_sources runs every goal source on the trivial corridor;
# malformed sends the setter learner malformed episode results from dds_probe.
if(TARGET solver_learner AND TARGET setter_learner AND TARGET actor AND TARGET dds_probe)
  foreach(case alchemy goal_sources setter_restart malformed)
    if(case STREQUAL goal_sources)
      set(config ${PROJECT_SOURCE_DIR}/deploy/experiments/trivial_smoke.yaml)
    else()
      set(config ${CMAKE_CURRENT_SOURCE_DIR}/alchemy_setter_test.yaml)
    endif()
    add_test(NAME setter_system_${case}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/setter_system_test.py $<TARGET_FILE_DIR:solver_learner>
                     ${config} ${case})
    set_tests_properties(setter_system_${case} PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE)
  endforeach()
endif()

# The Goal GAN baseline end to end on location finding (goal_gan_system_test.py).
if(TARGET solver_learner AND TARGET setter_learner AND TARGET actor)
  add_test(NAME setter_system_goal_gan
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/goal_gan_system_test.py $<TARGET_FILE_DIR:solver_learner>
                   ${PROJECT_SOURCE_DIR}/deploy/experiments/location/goal_gan.yaml)
  set_tests_properties(setter_system_goal_gan PROPERTIES LABELS integration TIMEOUT 600 RUN_SERIAL TRUE)
endif()
