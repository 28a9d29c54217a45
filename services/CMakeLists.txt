# User-facing executables: the `spingrasp` CLI (and, later, the planning daemon).
add_subdirectory(cli)
