# deploy/launch.sh, stop.sh, scale.sh, collect.sh with real processes on localhost (own domain,
# partition and run root per case). bad_hosts starts nothing; stop and kill_each run the small
# alchemy setter system of the setter tests; scale, ssh and run_local (run_local.sh to its end,
# with its plot) the trivial corridor. ssh exits 77
# (skipped, saying why) where no private sshd can be started.
if(TARGET solver_learner AND TARGET setter_learner AND TARGET actor)
  foreach(case bad_hosts stop kill_each scale ssh run_local)
    add_test(NAME launch_${case}
             COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/launch_test.py $<TARGET_FILE_DIR:solver_learner> ${case})
    set_tests_properties(launch_${case} PROPERTIES LABELS integration TIMEOUT 400 SKIP_RETURN_CODE 77)
    if(case STREQUAL stop OR case STREQUAL kill_each)
      set_tests_properties(launch_${case} PROPERTIES RUN_SERIAL TRUE)
    endif()
  endforeach()
endif()
