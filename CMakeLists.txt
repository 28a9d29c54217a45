# SpinGrasp: trajectory planning for grasping a spinning target with a free-flying 7-DOF robot,
# plus the distributed look-up-table service around it. See README.md and docs/.
cmake_minimum_required(VERSION 3.22)
# C is enabled because Cyclone DDS's idlc generates C sources from proto/*.idl.
project(SpinGrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(SPINGRASP_BUILD_TESTS "Build the ctest suite" ON)
option(SPINGRASP_BUILD_BENCH "Build the benchmarks in bench/" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SpinGraspHelpers)
include(SpinGraspArch)

# Instruction set. The planner's exact derivatives are forward-mode AD on 16-wide derivative vectors;
# with AVX2 and FMA they take 30-45% less time (docs/history/2026-12-20-solve-time.md). "auto" uses
# x86-64-v3 when the building machine has it (the binaries then need it too); set SPINGRASP_ARCH to
# "" for binaries that run on any x86-64, e.g. a container image built on one machine for many.
set(SPINGRASP_ARCH "auto" CACHE STRING "-march value: auto, empty (compiler default), or e.g. x86-64-v3, native")
spingrasp_select_arch("${SPINGRASP_ARCH}" spingrasp_march)
if(spingrasp_march)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-march=${spingrasp_march}>)
  message(STATUS "SpinGrasp: compiling for -march=${spingrasp_march} (SPINGRASP_ARCH=${SPINGRASP_ARCH})")
else()
  message(STATUS "SpinGrasp: compiling for the compiler's default x86-64 (SPINGRASP_ARCH=${SPINGRASP_ARCH})")
endif()

# Third-party packages, all from Debian 12 (deploy/install-deps.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(fcl 0.7 REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# Modules, lowest layer first. The planner knows nothing of DDS or SQLite; runtime/ knows nothing of
# the planner, DDS or SQLite. A missing module is an error, not a quietly smaller build.
foreach(module runtime planner proto storage protocol coordinator worker services)
  add_subdirectory(${module})
endforeach()

include(SpinGraspInstall)

if(SPINGRASP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPINGRASP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
