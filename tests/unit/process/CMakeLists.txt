ssc_unit_test(process_learner_loop_test SOURCES learner_loop_test.cc LIBS ssc::process)
# Its own binary: Shutdown::Request cannot be undone within a process.
ssc_unit_test(process_learner_loop_shutdown_test SOURCES learner_loop_shutdown_test.cc LIBS ssc::process)
ssc_unit_test(process_peer_status_test SOURCES peer_status_test.cc LIBS ssc::peer_status)
ssc_unit_test(monitor_table_test SOURCES monitor_table_test.cc LIBS ssc::monitor_table)
# Its own binary: it sets the process's malloc options as the DDS node does.
ssc_unit_test(process_heap_trim_test SOURCES heap_trim_test.cc LIBS ssc::process)
# Its own binary: it raises the nice value of every thread of the test process.
ssc_unit_test(process_priority_test SOURCES priority_test.cc LIBS ssc::process)
