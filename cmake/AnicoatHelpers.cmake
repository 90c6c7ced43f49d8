# Warning flags and sanitizers live in one INTERFACE target that every anicoat target links.
add_library(anicoat_warnings INTERFACE)
target_compile_options(anicoat_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor -Wno-missing-field-initializers)
if(ANICOAT_SANITIZE)
  target_compile_options(anicoat_warnings INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(anicoat_warnings INTERFACE -fsanitize=address,undefined)
endif()

# anicoat_test(NAME SOURCES... LIBS lib...) builds one Catch2 executable and registers each of its
# test cases with ctest (catch_discover_tests), so that `ctest -j` spreads them over the cores.
include(Catch)
function(anicoat_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain anicoat_warnings ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    ANICOAT_SOURCE_DIR="${PROJECT_SOURCE_DIR}" ANICOAT_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # Under the sanitizers, cases tagged [slow] (large synthetic sets) are left to the release
  # build, which runs every case.
  if(ANICOAT_SANITIZE)
    catch_discover_tests(${name} TEST_SPEC "~[slow]" EXTRA_ARGS --warn NoAssertions)
  else()
    catch_discover_tests(${name} EXTRA_ARGS --warn NoAssertions)
  endif()
endfunction()
