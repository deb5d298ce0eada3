# The curriculum bench's statistics (tests/bench/curriculum/paired_stats.py), run with the system
# python: Debian's python3-scipy lives in its dist-packages, not in another python3 on PATH.
add_test(NAME curriculum_paired_stats
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bench/curriculum/paired_stats_test.py)
set_tests_properties(curriculum_paired_stats PROPERTIES LABELS unit)
