# The curriculum bench's statistics (tests/bench/curriculum/paired_stats.py), run with the system
# python: Debian's python3-scipy lives in its dist-packages, not in another python3 on PATH.
add_test(NAME curriculum_paired_stats
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bench/curriculum/paired_stats_test.py)
set_tests_properties(curriculum_paired_stats PROPERTIES LABELS unit)

# The alchemy configs (deploy/experiments/alchemy/) carry settings.yaml's shared values.
add_test(NAME alchemy_configs_share_settings
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bench/learning/check_alchemy_configs.py
                 $<TARGET_FILE_DIR:solver_learner>)
set_tests_properties(alchemy_configs_share_settings PROPERTIES LABELS unit)
