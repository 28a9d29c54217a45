# The planning library, one static library per component; spingrasp::planner links them all.
# Components, lowest first: spatial/dynamics -> model (URDF + scenario) -> spline, target -> collision
# -> problem / solver / search. None of them depends on DDS or SQLite.
# A missing component is an error naming it, not a quietly smaller library (as the top level does
# for a missing module).
set(components dynamics model spline target collision integration solver problem validation search lookup)
set(libraries "")
foreach(c ${components})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${c}/CMakeLists.txt)
    message(FATAL_ERROR "planner: component '${c}' is missing (no planner/${c}/CMakeLists.txt)")
  endif()
  add_subdirectory(${c})
  list(APPEND libraries spingrasp::${c})
endforeach()
add_library(spingrasp_planner INTERFACE)
add_library(spingrasp::planner ALIAS spingrasp_planner)
target_link_libraries(spingrasp_planner INTERFACE ${libraries})
