# Real solver_learner + actor processes over DDS on localhost (own domain and partition per test).
if(TARGET solver_learner AND TARGET actor AND TARGET dds_probe)
  foreach(case learn restart resume eval_never_trains stuck_reader learner_kill actor_kill)
    add_test(NAME solver_system_${case}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/solver_system_test.py $<TARGET_FILE_DIR:solver_learner>
                     ${PROJECT_SOURCE_DIR}/deploy/experiments/trivial_smoke.yaml ${case})
    set_tests_properties(solver_system_${case} PROPERTIES LABELS integration TIMEOUT 400 RUN_SERIAL TRUE)
  endforeach()
endif()
