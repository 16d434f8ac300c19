# The Python module `vbc` (pybind11; docs/python.md): build/python/vbc.cpython-*.so, importable with
# PYTHONPATH=build/python. Its tests (pytest) run the module against the built `vbc`.
# Debian's interpreter (its numpy is python3-numpy), not the first python3 on the PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(vbc_python
  module.cc errors.cc conversions.cc data.cc retrieval.cc synthesis.cc images.cc metrics.cc)
set_target_properties(vbc_python PROPERTIES
  OUTPUT_NAME vbc
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(vbc_python PRIVATE vbc_synthesis vbc_retrieval vbc_eval vbc_actor vbc_database vbc_query vbc_camera vbc_util)
target_compile_options(vbc_python PRIVATE -Wall -Wextra -Wno-unused-parameter)

if(VBC_BUILD_TESTS)
  # pytest on a tiny studio capture: a frame equals the CLI's PNG, retrieval equals `vbc retrieve`'s
  # plan, bad paths raise vbc.Error naming the file, README.md's Python example runs.
  add_test(NAME python_test
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_test PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;VBC_EXE=$<TARGET_FILE:vbc>;VBC_README=${PROJECT_SOURCE_DIR}/README.md;VBC_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/test_data"
    TIMEOUT 600)
endif()
