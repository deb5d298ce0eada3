ssc_unit_test(process_learner_loop_test SOURCES learner_loop_test.cc LIBS ssc::process)
# Its own binary: Shutdown::Request cannot be undone within a process.
ssc_unit_test(process_learner_loop_shutdown_test SOURCES learner_loop_shutdown_test.cc LIBS ssc::process)
ssc_unit_test(process_peer_status_test SOURCES peer_status_test.cc LIBS ssc::peer_status)
ssc_unit_test(monitor_table_test SOURCES monitor_table_test.cc LIBS ssc::monitor_table)
