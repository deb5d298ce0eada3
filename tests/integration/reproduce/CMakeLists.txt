# deploy/reproduce.sh: `figures` draws every study's figures and page from a fixture of finished
# runs (no processes, no network: unit); `smoke` runs `reproduce.sh losses --seeds 2` at a smoke
# size over real DDS and runs it again to see the finished runs reused (integration). The system
# python: Debian's python3-scipy and python3-yaml live in its dist-packages.
if(TARGET solver_learner AND TARGET setter_learner AND TARGET actor AND TARGET solver_eval AND TARGET plot_metrics
   AND TARGET plot_curriculum)
  add_test(NAME reproduce_figures
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.py $<TARGET_FILE_DIR:solver_learner> figures)
  set_tests_properties(reproduce_figures PROPERTIES LABELS unit TIMEOUT 600)
  add_test(NAME reproduce_smoke
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.py $<TARGET_FILE_DIR:solver_learner> smoke)
  set_tests_properties(reproduce_smoke PROPERTIES LABELS integration TIMEOUT 600)
endif()
