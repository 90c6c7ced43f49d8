# Benchmarks: each prints its measurements next to a floor measured in the same run, as a ratio.
# Results are recorded in docs/benchmarks.md. Run them all with `make bench`.
function(anicoat_bench name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(anicoat_bench_${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(anicoat_bench_${name} PRIVATE anicoat_warnings ${ARG_LIBS})
  target_include_directories(anicoat_bench_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()
anicoat_bench(synth bench_synth.cpp LIBS anicoat_core)
anicoat_bench(framework bench_framework.cpp LIBS anicoat_core)
anicoat_bench(fit bench_fit.cpp LIBS anicoat_fit anicoat_core)
anicoat_bench(render bench_render.cpp LIBS anicoat_render anicoat_headless anicoat_core)
target_include_directories(anicoat_bench_render PRIVATE ${PROJECT_SOURCE_DIR}/tests)
anicoat_bench(capture bench_capture.cpp LIBS anicoat_device)
