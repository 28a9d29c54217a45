# Planner tests: one folder per component, registered from tests/planner/<component>/CMakeLists.txt.
# A missing folder is an error naming it, as for the modules above: a suite that quietly shrinks
# passes for the wrong reason.
foreach(c dynamics model spline target collision integration problem solver search lookup validation)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${c}/CMakeLists.txt)
    message(FATAL_ERROR "tests/planner: component '${c}' has no tests (no tests/planner/${c}/CMakeLists.txt)")
  endif()
  add_subdirectory(${c})
endforeach()
