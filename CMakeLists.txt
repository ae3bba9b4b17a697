cmake_minimum_required(VERSION 3.20)
project(granseg VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRANSEG_WERROR "Treat compiler warnings as errors" OFF)
option(GRANSEG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (and the engine's invariant check after every step)" OFF)
option(GRANSEG_BUILD_TESTS "Build the test suite" ON)
option(GRANSEG_BUILD_BENCH "Build the benchmarks" ON)
option(GRANSEG_MPI "granseg sweep over the ranks of an MPI job (Open MPI), when MPI is found" ON)
option(GRANSEG_PYTHON "Build the Python module (import granseg), when pybind11 is found" ON)
option(GRANSEG_KERNEL_CLONES "Compile the particle kernels for AVX-512, AVX2 and baseline x86-64, chosen at load time" ON)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow)
# No fused multiply-adds from contraction: every ISA (baseline, AVX2, AVX-512 kernel clones,
# -march=native) then rounds the same operations the same way, and a run gives bitwise the
# same trajectory on any x86-64 machine.
add_compile_options(-ffp-contract=off)
# sqrt without errno (granseg never reads errno): GCC can then vectorize loops with sqrt, which
# stays correctly rounded, so the results do not change.
add_compile_options(-fno-math-errno)
# FP operations assumed not to trap (granseg enables no FP exceptions): GCC may then evaluate
# both sides of a select such as `sliding ? a / vt : 0`, which is what vectorizing the contact
# kernels for AVX2 (no masked division there) needs. Rounding is untouched: same results.
add_compile_options(-fno-trapping-math)
if(GRANSEG_KERNEL_CLONES AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  add_compile_definitions(GRANSEG_KERNEL_CLONES=1)
endif()
if(GRANSEG_WERROR)
  add_compile_options(-Werror)
endif()
if(GRANSEG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # System::check_invariants() after every step: the sparse contact sums and the lists the
  # engine's speed rests on, checked over every test of the sanitizer pass.
  add_compile_definitions(GRANSEG_CHECK_INVARIANTS)
endif()
# Release flags: -O3 and the host ISA are left to the user (-DCMAKE_CXX_FLAGS=-march=native);
# the default build must run on any x86-64 machine that CI or a user hands it.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Boost 1.74 REQUIRED)  # header-only: Math (PCHIP, roots, minima) and Odeint
find_package(Threads REQUIRED)

# The build's identity (git describe, build type), refreshed at every build.
set(GRANSEG_BUILD_INFO "${CMAKE_BINARY_DIR}/generated/granseg_build_info.h")
add_custom_target(granseg_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANSEG_BUILD_INFO} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${CMAKE_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${GRANSEG_BUILD_INFO}
  COMMENT "Recording the build's git describe")

add_library(granseg_lib STATIC
  src/core/build_info.cpp
  src/config/config.cpp
  src/config/toml_overrides.cpp
  src/neighbor/verlet_list.cpp
  src/engine/system.cpp
  src/engine/drift.cpp
  src/engine/scan_pairs.cpp
  src/engine/scan_walls.cpp
  src/engine/apply.cpp
  src/engine/books.cpp
  src/engine/list_upkeep.cpp
  src/engine/checkpoint.cpp
  src/engine/invariants.cpp
  src/measure/time_series.cpp
  src/measure/energy_budget.cpp
  src/measure/density_profile.cpp
  src/measure/virtual_window_counter.cpp
  src/measure/containment_guard.cpp
  src/measure/progress_reporter.cpp
  src/measure/compartment_counter.cpp
  src/measure/snapshot_writer.cpp
  src/measure/steady_stop.cpp
  src/analysis/block_average.cpp
  src/analysis/segregation.cpp
  src/analysis/seed_statistics.cpp
  src/scenario/initial_state.cpp
  src/scenario/resolve.cpp
  src/scenario/scenario_parts.cpp
  src/scenario/single_cell.cpp
  src/scenario/double_cell.cpp
  src/io/particle_csv.cpp
  src/io/vtk_writer.cpp
  src/io/atomic_file.cpp
  src/io/timeseries_csv.cpp
  src/run/run.cpp
  src/run/checkpoint_file.cpp
  src/run/stop_signal.cpp
  src/ensemble/ensemble.cpp
  src/flux/flux_table.cpp
  src/flux/flux_function.cpp
  src/flux/flux_model.cpp
  src/flux/flux_uncertainty.cpp
  src/sweep/sweep.cpp
  src/sweep/plan.cpp
  src/design/design_spec.cpp
  src/design/design_model.cpp
  src/design/design_report.cpp
)
target_include_directories(granseg_lib PUBLIC src PRIVATE ${CMAKE_BINARY_DIR}/generated)
add_dependencies(granseg_lib granseg_build_info)
target_link_libraries(granseg_lib PUBLIC tomlplusplus::tomlplusplus fmt::fmt nlohmann_json::nlohmann_json
                                         OpenMP::OpenMP_CXX Boost::headers Threads::Threads)
target_compile_definitions(granseg_lib PUBLIC GRANSEG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                              GRANSEG_VERSION="${PROJECT_VERSION}")

add_executable(granseg src/cli/main.cpp src/cli/flux_command.cpp src/cli/model_command.cpp src/cli/sweep_command.cpp
                       src/cli/reproduce_command.cpp src/cli/design_command.cpp
                       src/cli/tool_paths.cpp)
target_link_libraries(granseg PRIVATE granseg_lib CLI11::CLI11)
# MPI only in the executable: the library and the tests stay free of it.
if(GRANSEG_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(GRANSEG_MPI AND MPI_CXX_FOUND)
  target_sources(granseg PRIVATE src/sweep/ranks_mpi.cpp)
  target_link_libraries(granseg PRIVATE MPI::MPI_CXX)
  set(GRANSEG_WITH_MPI ON)
  message(STATUS "granseg sweep: with MPI")
else()
  target_sources(granseg PRIVATE src/sweep/ranks_single.cpp)
  set(GRANSEG_WITH_MPI OFF)
  message(STATUS "granseg sweep: without MPI (libopenmpi-dev not found or GRANSEG_MPI=OFF)")
endif()

# The Python module links the library into a shared object: position-independent code, with
# -fno-semantic-interposition so that calls within the library stay inlinable as before.
# Not in the sanitizer build (an ASan module needs the interpreter preloaded with libasan).
if(GRANSEG_PYTHON AND NOT GRANSEG_SANITIZE)
  # Debian's interpreter, the one pybind11-dev, python3-numpy and the plotting scripts are for,
  # even where another python3 comes first on PATH.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development)
  find_package(pybind11 CONFIG)
  if(Python3_FOUND AND pybind11_FOUND)
    set_target_properties(granseg_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_compile_options(granseg_lib PRIVATE -fno-semantic-interposition)
    add_subdirectory(src/python)
    set(GRANSEG_WITH_PYTHON ON)
    message(STATUS "Python module: build/python/granseg")
  else()
    message(STATUS "Python module: not built (pybind11-dev or python3-dev not found)")
  endif()
endif()

if(GRANSEG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRANSEG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
