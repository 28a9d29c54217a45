# User-facing executables: the `spingrasp` CLI, the planning daemon and its clients.
foreach(dir cli common daemon client)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
