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
