# The ctest suite: tests/<module>/CMakeLists.txt registers that module's tests.
find_package(GTest REQUIRED)
# Every test's main (spingrasp_test links it): skips reach ctest as skips (tests/support/gtest_main.cc).
add_library(spingrasp_gtest_main STATIC support/gtest_main.cc)
target_link_libraries(spingrasp_gtest_main PUBLIC GTest::gtest)
foreach(dir planner proto storage coordinator worker services integration deploy fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
