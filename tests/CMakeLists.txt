# Tests of the documentation: shell scripts that run the built vbc (docs/cli.md is current, every
# --help is complete, the commands in README.md and docs/ run as written).
if(NOT VBC_BUILD_TESTS)
  return()
endif()

add_test(NAME cli_reference_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/cli_reference_test.sh $<TARGET_FILE:vbc>)
add_test(NAME docs_commands_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/docs_commands_test.sh $<TARGET_FILE:vbc>)
add_test(NAME readme_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/docs/readme_test.sh $<TARGET_FILE:vbc>)
set_tests_properties(readme_test PROPERTIES TIMEOUT 900)

# Issue 27's acceptance: a single-node Slurm cluster started on this machine runs a sharded capture
# and synthesis (job arrays + merge/assembly) equal to single-process runs (about 1 minute).
# Skipped without root or slurm-wlm + munge (scripts/packages-test.txt installs them).
add_test(NAME slurm_cluster_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/cluster_test.sh $<TARGET_FILE:vbc>)
set_tests_properties(slurm_cluster_test PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 900)
