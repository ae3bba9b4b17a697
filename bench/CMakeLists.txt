# Benchmarks: never run by the tests. See docs/performance.md.
add_executable(granseg_bench_run bench_run.cpp)
target_link_libraries(granseg_bench_run PRIVATE granseg_lib)

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(granseg_microbench microbench.cpp)
  target_link_libraries(granseg_microbench PRIVATE granseg_lib benchmark::benchmark)
else()
  message(STATUS "Google Benchmark not found: granseg_microbench is not built")
endif()

# The segregation test's calls on series whose answer is known (docs/statistics.md).
add_executable(granseg_segregation_calls segregation_calls.cpp)
target_link_libraries(granseg_segregation_calls PRIVATE granseg_lib)
