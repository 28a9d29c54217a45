# The ctest suite: tests/<module>/CMakeLists.txt registers that module's tests.
find_package(GTest REQUIRED)
foreach(dir planner proto storage coordinator worker services integration deploy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
