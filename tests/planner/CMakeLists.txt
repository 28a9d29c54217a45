# Planner tests: one file per component, registered from tests/planner/<component>/CMakeLists.txt.
foreach(c spatial dynamics model spline target collision integration problem solver search lookup validation)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${c}/CMakeLists.txt)
    add_subdirectory(${c})
  endif()
endforeach()
