# Warning flags and sanitizers live in one INTERFACE target that every anicoat target links.
add_library(anicoat_warnings INTERFACE)
target_compile_options(anicoat_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wnon-virtual-dtor -Wno-missing-field-initializers)
# A local that shadows another local or a parameter: GCC's -Wshadow=local; Clang (the sanitizer
# tree's compiler) has no such level, its -Wshadow also covers namespace-scope names.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(anicoat_warnings INTERFACE -Wshadow=local)
elseif(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_options(anicoat_warnings INTERFACE -Wshadow)
endif()
if(ANICOAT_WERROR)
  target_compile_options(anicoat_warnings INTERFACE -Werror)
  # GCC 12 reports -Wrestrict and -Wstringop-overflow on libstdc++'s std::string concatenation
  # (GCC bugs 105329, 105651) and, with the sanitizers' instrumentation, -Wmaybe-uninitialized
  # inside std::regex and std::function: false positives in the standard library that stay warnings.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(anicoat_warnings INTERFACE -Wno-error=restrict -Wno-error=stringop-overflow
      -Wno-error=maybe-uninitialized)
  endif()
endif()
# In a unity build each source is an #included file of the batch, so GCC's -Wsubobject-linkage
# (meant for headers) reports every class of a source that holds a type of its anonymous namespace.
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(anicoat_warnings INTERFACE -Wno-subobject-linkage)
endif()
if(ANICOAT_SANITIZE AND ANICOAT_TSAN)
  message(FATAL_ERROR "ANICOAT_SANITIZE (ASan/UBSan) and ANICOAT_TSAN cannot be combined: use two build trees")
endif()
if(ANICOAT_SANITIZE)
  target_compile_options(anicoat_warnings INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(anicoat_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(ANICOAT_TSAN)
  # The threaded parts (core/parallel, the capture scheduler, the viewer's edit pipeline).
  target_compile_options(anicoat_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(anicoat_warnings INTERFACE -fsanitize=thread)
endif()

# anicoat_sanitizer_o0(TARGET): in the sanitizer trees, a target whose own code is not where the
# time goes (test cases, command-line front ends: template-heavy JSON, Catch2 and CLI11 code) builds
# at -O0, which halves its compile time there (dataset.cpp 20.5 s -> 10.9 s, capture_main.cpp
# 24.3 s -> 12.7 s); the libraries keep -O1. Reports are as exact at -O0.
function(anicoat_sanitizer_o0 target)
  if(ANICOAT_SANITIZE OR ANICOAT_TSAN)
    target_compile_options(${target} PRIVATE -O0)
  endif()
endfunction()

# anicoat_test(NAME SOURCES... LIBS lib...) builds one Catch2 executable and registers each of its
# test cases with ctest (catch_discover_tests), so that `ctest -j` spreads them over the cores.
# Every case is labelled with its layer (anicoat_core_tests -> core); cases tagged [slow] (large
# synthetic sets) are labelled `<layer>-slow` instead and left out of the sanitizer builds; cases
# tagged [long] stay in the fast suite and only start first.
# Labels are regular expressions to ctest: `ctest -L core` runs every core case, `-LE slow` the fast ones.
include(Catch)
function(anicoat_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain anicoat_test_support anicoat_warnings ${ARG_LIBS})
  anicoat_sanitizer_o0(${name})
  # In a Release tree the test code itself (Catch2 cases, their fixtures) builds at -O1: the code
  # under test is the libraries', which keep -O3, and -O1 compiles the Catch2-heavy cases faster.
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  target_compile_definitions(${name} PRIVATE
    ANICOAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ANICOAT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  string(REGEX REPLACE "^anicoat_(.*)_tests$" "\\1" layer "${name}")
  # COST orders a parallel ctest run (without a previous run's timings, as on a clean clone): the
  # long cases ([slow], and [long] for fast-suite cases that take tens of seconds) start first so
  # that they overlap the many short ones instead of running alone at the end.
  catch_discover_tests(${name} TEST_SPEC "~[slow]~[long]" EXTRA_ARGS --warn NoAssertions
    TEST_LIST ${name}_FAST PROPERTIES LABELS "${layer}")
  catch_discover_tests(${name} TEST_SPEC "[long]~[slow]" EXTRA_ARGS --warn NoAssertions
    TEST_LIST ${name}_LONG PROPERTIES LABELS "${layer}" COST 100)
  if(NOT ANICOAT_SANITIZE AND NOT ANICOAT_TSAN)
    catch_discover_tests(${name} TEST_SPEC "[slow]" EXTRA_ARGS --warn NoAssertions
      TEST_LIST ${name}_SLOW PROPERTIES LABELS "${layer}-slow" COST 1000)
  endif()
endfunction()
