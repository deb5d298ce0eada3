ssc_unit_test(dds_validate_test SOURCES validate_test.cc LIBS ssc::dds ssc::dds_synthetic)
ssc_unit_test(dds_transport_config_test SOURCES transport_config_test.cc LIBS ssc::dds)
ssc_unit_test(dds_cdr_view_test SOURCES cdr_view_test.cc LIBS ssc::dds ssc::dds_synthetic)
ssc_unit_test(dds_trajectory_sertype_test SOURCES trajectory_sertype_test.cc LIBS ssc::dds ssc::dds_synthetic)
ssc_unit_test(dds_cdr_fuzz_replay_test SOURCES cdr_fuzz_replay_test.cc LIBS ssc::cdr_fuzz_entry)
target_compile_definitions(dds_cdr_fuzz_replay_test
  PRIVATE SSC_FUZZ_REGRESSIONS_DIR="${PROJECT_SOURCE_DIR}/tests/bench/fuzz/regressions")
ssc_unit_test(dds_credits_test SOURCES credits_test.cc LIBS ssc::dds)
