# Benchmarks: each prints its measurements next to a floor measured in the same run, as a ratio.
# Results are recorded in docs/benchmarks.md. Run them all with `make bench`.
function(anicoat_bench name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(anicoat_bench_${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(anicoat_bench_${name} PRIVATE anicoat_warnings ${ARG_LIBS})
  target_include_directories(anicoat_bench_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()
anicoat_bench(framework bench_framework.cpp LIBS anicoat_core)
