# Header-only helpers shared by the test suites and the benchmarks (temporary folders, error
# messages, running the executables, test coatings, hostile-file builders, render and window
# fixtures), included as "support/NAME.h".
add_library(anicoat_test_support INTERFACE)
target_include_directories(anicoat_test_support INTERFACE ${PROJECT_SOURCE_DIR}/tests)
