vbc_add_library(NAME vbc_report
  SRCS html.cc report_images.cc report.cc
  DEPS vbc_retrieval vbc_eval vbc_util opencv_core opencv_imgproc opencv_imgcodecs)

vbc_add_test(NAME report_test
  SRCS report_test.cc
  DEPS vbc_report)

# Headless Chromium loads a generated report: no JS errors, every image decodes, the screenshot
# is not blank. Needs `chromium` (scripts/packages.txt); VBC_SKIP_CHROMIUM=1 skips it (code 77).
if(VBC_BUILD_TESTS)
  add_executable(report_test_tool report_test_tool.cc)
  target_link_libraries(report_test_tool PRIVATE vbc_report)
  add_dependencies(report_test_tool vbc)  # the test runs `vbc eval` and `vbc report`
  add_test(NAME report_screenshot_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_screenshot_test.sh
            $<TARGET_FILE:vbc> $<TARGET_FILE:report_test_tool> ${CMAKE_CURRENT_BINARY_DIR}/screenshot_test)
  set_tests_properties(report_screenshot_test PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
