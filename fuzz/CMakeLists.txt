# libFuzzer targets for granseg's input readers (config loader, particle CSV, flux table).
# A project of its own, built with clang (Debian: clang, libclang-rt-14-dev); only the reader
# sources are compiled, so no OpenMP runtime for clang is needed:
#   CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz && cmake --build build-fuzz
#   build-fuzz/fuzz_config -max_total_time=20 fuzz/corpus/config
cmake_minimum_required(VERSION 3.20)
project(granseg_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): CXX=clang++")
endif()

find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
get_filename_component(GRANSEG_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
file(READ "${GRANSEG_ROOT}/CMakeLists.txt" top)
string(REGEX MATCH "project\\(granseg VERSION ([0-9.]+)" _ "${top}")
set(GRANSEG_VERSION "${CMAKE_MATCH_1}")

set(info "${CMAKE_BINARY_DIR}/generated/granseg_build_info.h")
add_custom_target(fuzz_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${GRANSEG_ROOT} -DOUT=${info} -DBUILD_TYPE=fuzz -P ${GRANSEG_ROOT}/cmake/build_info.cmake
  BYPRODUCTS ${info})

add_compile_options(-g -O1 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
add_library(fuzz_readers STATIC
  ${GRANSEG_ROOT}/src/config/config.cpp
  ${GRANSEG_ROOT}/src/config/toml_overrides.cpp
  ${GRANSEG_ROOT}/src/core/build_info.cpp
  ${GRANSEG_ROOT}/src/io/particle_csv.cpp
  ${GRANSEG_ROOT}/src/flux/flux_table.cpp
  ${GRANSEG_ROOT}/src/analysis/block_average.cpp
  ${GRANSEG_ROOT}/src/io/atomic_file.cpp)
add_dependencies(fuzz_readers fuzz_build_info)
target_include_directories(fuzz_readers PUBLIC ${GRANSEG_ROOT}/src PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(fuzz_readers PUBLIC GRANSEG_VERSION="${GRANSEG_VERSION}")
target_link_libraries(fuzz_readers PUBLIC tomlplusplus::tomlplusplus fmt::fmt)

foreach(target fuzz_config fuzz_particle_csv fuzz_flux_table)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE fuzz_readers)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
