# User-facing executables: the `spingrasp` CLI, the planning daemon and its clients.
foreach(dir common client cli daemon examples)
  add_subdirectory(${dir})
endforeach()
