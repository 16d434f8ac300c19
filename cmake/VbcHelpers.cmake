# vbc_add_library(NAME name SRCS ... DEPS ...): one library per pipeline stage.
function(vbc_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SRCS})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS})
  target_compile_options(${ARG_NAME} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

# vbc_add_test(NAME name SRCS ... DEPS ... [LABELS ...]): one gtest binary, registered with ctest.
function(vbc_add_test)
  if(NOT VBC_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} vbc_test_main)
  target_compile_definitions(${ARG_NAME} PRIVATE
    VBC_SHARED_DATA_DIR="${VBC_SHARED_DATA_DIR}"
    VBC_SOURCE_DATA_DIR="${VBC_SOURCE_DATA_DIR}")
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  if(VBC_SANITIZE)
    set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT 3600)  # sanitizers: several times slower
  else()
    set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT 600)
  endif()
  if(ARG_LABELS)
    set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# vbc_add_bench(NAME name SRCS ... DEPS ...): one Google Benchmark binary.
function(vbc_add_bench)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} benchmark::benchmark)
endfunction()
