# Several hosts on one machine: network namespaces joined by veth pairs (netns.py), real UDP
# between separate network stacks. Skipped (exit 77) where namespaces cannot be created.
if(TARGET solver_learner AND TARGET actor)
  foreach(case train_cut security)
    add_test(NAME multihost_${case}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/multihost_test.py $<TARGET_FILE_DIR:solver_learner>
                     ${PROJECT_SOURCE_DIR}/deploy/experiments/trivial_smoke.yaml ${case})
    set_tests_properties(multihost_${case} PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE
                         SKIP_RETURN_CODE 77)
  endforeach()
  # deploy/launch.sh, stop.sh and collect.sh over ssh to each namespace's sshd, DDS Security on.
  add_test(NAME multihost_launch
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/launch_hosts_test.py $<TARGET_FILE_DIR:solver_learner>
                   ${PROJECT_SOURCE_DIR}/deploy/experiments/trivial_smoke.yaml)
  set_tests_properties(multihost_launch PROPERTIES LABELS integration TIMEOUT 300 RUN_SERIAL TRUE
                       SKIP_RETURN_CODE 77)
endif()
