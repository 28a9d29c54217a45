# Examples for integrators: programs written against the protocol alone (docs/client-protocol.md),
# built with the project so that they keep compiling, and run by their tests against the real daemon.

# spingrasp-c-client: one plan request in plain C. It links the generated C types of the IDL
# (idlc's output, compiled into this target from spingrasp_idl's sources) and Cyclone DDS's C
# library, nothing else of the project.
add_executable(spingrasp-c-client c_client/plan_request.c)
target_link_libraries(spingrasp-c-client PRIVATE spingrasp_idl CycloneDDS::ddsc m)
target_compile_options(spingrasp-c-client PRIVATE -Wall -Wextra)
set_target_properties(spingrasp-c-client PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
