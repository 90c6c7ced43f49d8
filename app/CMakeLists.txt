# The anicoat command line.
add_executable(anicoat
  src/cli/main.cpp
  src/cli/cmd_dataset.cpp
  src/cli/cmd_synth.cpp
)
target_include_directories(anicoat PRIVATE src)
target_link_libraries(anicoat PRIVATE anicoat_core CLI11::CLI11 anicoat_warnings)
