# spingrasp-daemon: the online planning daemon (request/reply over DDS, table read from SQLite).
spingrasp_library(daemon SOURCES daemon.cc DEPS spingrasp::plan_service)

add_executable(spingrasp-daemon main.cc)
target_link_libraries(spingrasp-daemon PRIVATE spingrasp::daemon CLI11::CLI11)
target_compile_options(spingrasp-daemon PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
set_target_properties(spingrasp-daemon PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
