# Fuzzing (issue 26, item 6): the harnesses' entries as a library, their kept findings as a test of
# the default build, and with -DVBC_FUZZ=ON (clang) one libFuzzer binary per entry.
vbc_add_library(NAME vbc_fuzz_entries
  SRCS fuzz_entries.cc
  DEPS vbc_actor vbc_camera vbc_database vbc_motion vbc_query vbc_retrieval)
target_include_directories(vbc_fuzz_entries PUBLIC ${PROJECT_SOURCE_DIR})

vbc_add_test(NAME fuzz_regression_test SRCS fuzz_regression_test.cc DEPS vbc_fuzz_entries)
if(TARGET fuzz_regression_test)
  target_compile_definitions(fuzz_regression_test PRIVATE
    VBC_FUZZ_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regressions")
endif()

if(VBC_FUZZ)
  # name in fuzz_entries.h's Entries() -> the entry function
  set(VBC_FUZZ_HARNESSES
    bvh:Bvh actor_glb:ActorGlb cameras_json:CamerasJson cameras_easymocap:CamerasEasyMocap
    cameras_qualisys:CamerasQualisys query:Query plan:Plan blobs:Blobs)
  foreach(pair ${VBC_FUZZ_HARNESSES})
    string(REPLACE ":" ";" parts ${pair})
    list(GET parts 0 name)
    list(GET parts 1 entry)
    add_executable(fuzz_${name} fuzz_main.cc)
    target_compile_definitions(fuzz_${name} PRIVATE VBC_FUZZ_ENTRY=${entry})
    target_link_libraries(fuzz_${name} PRIVATE vbc_fuzz_entries)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
