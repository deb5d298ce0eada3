add_test(NAME curriculum_bench_merge COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/curriculum_merge_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(curriculum_bench_merge PROPERTIES LABELS unit)
