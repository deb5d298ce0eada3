# Real processes on localhost over DDS (dds_probe); each case has its own domain id and partition.
foreach(case trajectory episode params_late_joiner discovery12 partition sigterm bad_input delete_while_blocked orphaned_writer backpressure)
  add_test(NAME dds_integration_${case}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dds_integration.sh $<TARGET_FILE:dds_probe> ${case})
  set_tests_properties(dds_integration_${case} PROPERTIES LABELS integration TIMEOUT 120)
endforeach()
