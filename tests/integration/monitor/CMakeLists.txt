# deploy/monitor.sh over a real run on localhost, and the one-learner-per-experiment rule (own
# domain and partition per case).
if(TARGET solver_learner AND TARGET setter_learner AND TARGET actor AND TARGET ssc_monitor)
  foreach(case table simultaneous)
    add_test(NAME monitor_${case}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/monitor_test.py $<TARGET_FILE_DIR:solver_learner>
                     ${PROJECT_SOURCE_DIR}/deploy/experiments/trivial_smoke.yaml ${case})
    set_tests_properties(monitor_${case} PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE)
  endforeach()
endif()
