ssc_unit_test(process_learner_loop_test SOURCES learner_loop_test.cc LIBS ssc::process)
# Its own binary: Shutdown::Request cannot be undone within a process.
ssc_unit_test(process_learner_loop_shutdown_test SOURCES learner_loop_shutdown_test.cc LIBS ssc::process)
