ssc_unit_test(base_test SOURCES config_test.cc config_table_test.cc flags_test.cc json_test.cc meters_test.cc rng_test.cc run_dir_test.cc watchdog_test.cc LIBS ssc::base)
# The table tests load every experiment config of the source tree.
target_compile_definitions(base_test PRIVATE SSC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
ssc_unit_test(shutdown_test SOURCES shutdown_test.cc LIBS ssc::base)

add_test(NAME schema_keys_read COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/schema_keys_read_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(schema_keys_read PROPERTIES LABELS unit)
