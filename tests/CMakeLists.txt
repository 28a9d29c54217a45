# The ctest suite: tests/<module>/CMakeLists.txt registers that module's tests.
find_package(GTest REQUIRED)
# Every test's main (spingrasp_test links it): skips reach ctest as skips (tests/support/gtest_main.cc).
add_library(spingrasp_gtest_main STATIC support/gtest_main.cc)
target_link_libraries(spingrasp_gtest_main PUBLIC GTest::gtest)
# A missing folder is an error: a suite that quietly shrinks passes for the wrong reason.
foreach(dir runtime planner proto storage protocol coordinator worker services integration deploy fuzz docs)
  add_subdirectory(${dir})
endforeach()
