# The planning library, one static library per component; spingrasp::planner links them all.
# Components, lowest first: spatial/dynamics -> model (URDF + scenario) -> spline, target -> collision
# -> problem / solver / search. None of them depends on DDS or SQLite.
set(components dynamics model spline target collision integration solver problem validation search lookup)
set(present "")
foreach(c ${components})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${c}/CMakeLists.txt)
    add_subdirectory(${c})
    list(APPEND present spingrasp::${c})
  endif()
endforeach()
add_library(spingrasp_planner INTERFACE)
add_library(spingrasp::planner ALIAS spingrasp_planner)
target_link_libraries(spingrasp_planner INTERFACE ${present})
