cmake_minimum_required(VERSION 3.25)
project(anicoat VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANICOAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ANICOAT_BUILD_TESTS "Build the Catch2 test suites" ON)
option(ANICOAT_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(ANICOAT_WERROR "Treat compiler warnings as errors" OFF)
option(ANICOAT_TSAN "Build with ThreadSanitizer (not together with ANICOAT_SANITIZE)" OFF)

# The sanitizer trees are for finding bugs, not speed: -O1 -g1 keeps ASan/UBSan and TSan reports
# exact and usable and halves their compile time against -O2 -g (nlohmann/json and CLI11 are
# template-heavy).
if(ANICOAT_SANITIZE OR ANICOAT_TSAN)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG" CACHE STRING "" FORCE)
  set(CMAKE_C_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG" CACHE STRING "" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AnicoatDependencies)
include(AnicoatHelpers)

add_subdirectory(core)
add_subdirectory(fit)
add_subdirectory(device)
add_subdirectory(app)
add_subdirectory(tests/support)

if(ANICOAT_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(ANICOAT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
