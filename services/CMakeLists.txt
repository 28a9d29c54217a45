# User-facing executables: the `spingrasp` CLI, the planning daemon and its clients.
foreach(dir cli common daemon client)
  add_subdirectory(${dir})
endforeach()
