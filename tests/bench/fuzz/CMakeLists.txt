# The fuzz job over the in-place CDR view and the validators (run_fuzz.sh). The entry and the
# seed tool build in every build: the unit test dds_cdr_fuzz_replay_test replays the seeds and
# the committed reproducers (regressions/) through the same entry. The libFuzzer binary builds
# only with SSC_FUZZ (clang, the `fuzz` preset), never in the ci build.
add_library(ssc_cdr_fuzz_entry STATIC cdr_fuzz_entry.cc)
add_library(ssc::cdr_fuzz_entry ALIAS ssc_cdr_fuzz_entry)
target_link_libraries(ssc_cdr_fuzz_entry PUBLIC ssc::dds ssc::dds_synthetic PRIVATE ssc_warnings ssc_arch)

add_executable(cdr_fuzz_seeds cdr_fuzz_seeds.cc)
target_link_libraries(cdr_fuzz_seeds PRIVATE ssc::cdr_fuzz_entry ssc_warnings ssc_arch)
# Neither reads a config: without the config tables the fuzz build compiles only base, dds and
# what they need.
set_target_properties(cdr_fuzz_seeds PROPERTIES SSC_NO_CONFIG_TABLES TRUE)

if(SSC_FUZZ)
  add_executable(cdr_fuzz cdr_fuzz.cc)
  target_link_libraries(cdr_fuzz PRIVATE ssc::cdr_fuzz_entry ssc_warnings ssc_arch)
  target_link_options(cdr_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(cdr_fuzz PROPERTIES SSC_NO_CONFIG_TABLES TRUE)
endif()
