# Clients of the planning daemon: spingrasp-plan (one request over DDS) and spingrasp-evaluate (the
# paper's evaluation protocol, in-process or against the daemon); spingrasp-plot (pictures from files).
spingrasp_library(evaluation SOURCES evaluation.cc DEPS spingrasp::lookup)
# SVG pictures without dependencies: svg_plot draws, pictures reads the CSVs and makes the figures.
spingrasp_library(svg_plot SOURCES svg_plot.cc)
spingrasp_library(pictures SOURCES pictures.cc DEPS spingrasp::svg_plot)

add_executable(spingrasp-plan plan_main.cc)
target_link_libraries(spingrasp-plan PRIVATE spingrasp::plan_service spingrasp::pictures CLI11::CLI11)
add_executable(spingrasp-evaluate evaluate_main.cc)
target_link_libraries(spingrasp-evaluate PRIVATE spingrasp::evaluation spingrasp::plan_service spingrasp::pictures
                      CLI11::CLI11)
add_executable(spingrasp-plot plot_main.cc)
target_link_libraries(spingrasp-plot PRIVATE spingrasp::pictures CLI11::CLI11)
foreach(exe spingrasp-plan spingrasp-evaluate spingrasp-plot)
  target_compile_options(${exe} PRIVATE -Wall -Wextra -Wno-maybe-uninitialized)
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()
