# Fuzzing (issue 26, item 6): the harnesses' entries (one file per parser family, so that each
# libFuzzer binary links only its parser), their kept findings as a test of the default build, and
# with -DVBC_FUZZ=ON (clang) one libFuzzer binary per entry.
add_library(vbc_fuzz_common STATIC fuzz_common.cc)
target_include_directories(vbc_fuzz_common PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)

# harness name (fuzz_entries.h's Entries()) : entry function : source : the library it parses with
set(VBC_FUZZ_HARNESSES
  bvh:Bvh:fuzz_motion.cc:vbc_motion
  actor_glb:ActorGlb:fuzz_actor.cc:vbc_actor
  cameras_json:CamerasJson:fuzz_camera.cc:vbc_camera
  cameras_easymocap:CamerasEasyMocap:fuzz_camera.cc:vbc_camera
  cameras_qualisys:CamerasQualisys:fuzz_camera.cc:vbc_camera
  query:Query:fuzz_query.cc:vbc_query
  plan:Plan:fuzz_plan.cc:vbc_retrieval
  blobs:Blobs:fuzz_blobs.cc:vbc_database)

set(entry_sources "")
set(entry_libraries "")
foreach(row ${VBC_FUZZ_HARNESSES})
  string(REPLACE ":" ";" parts ${row})
  list(GET parts 2 source)
  list(GET parts 3 library)
  list(APPEND entry_sources ${source})
  list(APPEND entry_libraries ${library})
endforeach()
list(REMOVE_DUPLICATES entry_sources)
list(REMOVE_DUPLICATES entry_libraries)

vbc_add_library(NAME vbc_fuzz_entries SRCS fuzz_entries.cc mutator.cc ${entry_sources} DEPS vbc_fuzz_common ${entry_libraries})
vbc_add_test(NAME fuzz_regression_test SRCS fuzz_regression_test.cc DEPS vbc_fuzz_entries)
if(TARGET fuzz_regression_test)
  target_compile_definitions(fuzz_regression_test PRIVATE
    VBC_FUZZ_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/regressions")
endif()

# Mutants of every harness's corpus through its entry (fuzz/mutator.h): CI's brief fuzzing.
vbc_add_test(NAME fuzz_smoke_test SRCS fuzz_smoke_test.cc DEPS vbc_fuzz_entries)
if(TARGET fuzz_smoke_test)
  target_compile_definitions(fuzz_smoke_test PRIVATE VBC_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
endif()

if(VBC_FUZZ)
  foreach(row ${VBC_FUZZ_HARNESSES})
    string(REPLACE ":" ";" parts ${row})
    list(GET parts 0 name)
    list(GET parts 1 entry)
    list(GET parts 2 source)
    list(GET parts 3 library)
    add_executable(fuzz_${name} fuzz_main.cc ${source})
    target_compile_definitions(fuzz_${name} PRIVATE VBC_FUZZ_ENTRY=${entry})
    target_link_libraries(fuzz_${name} PRIVATE vbc_fuzz_common ${library})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
