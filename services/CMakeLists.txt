# User-facing executables: the `spingrasp` CLI, the planning daemon and its clients.
add_subdirectory(cli)
add_subdirectory(common)
add_subdirectory(daemon)
add_subdirectory(client)
