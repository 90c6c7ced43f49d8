anicoat_test(anicoat_device_tests
  test_kinematics.cpp
  test_plan.cpp
  test_protocol.cpp
  test_fuzz_protocol.cpp
  test_hdr.cpp
  test_capture.cpp
  test_second_instrument.cpp
  LIBS anicoat_device
)
# The kill-and-resume test runs the real executable as a child process.
add_dependencies(anicoat_device_tests anicoat-capture)
target_compile_definitions(anicoat_device_tests PRIVATE ANICOAT_CAPTURE_EXE="$<TARGET_FILE:anicoat-capture>")

# With clang, the same fuzz body also builds as a libFuzzer target (run it by hand for longer).
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(anicoat_fuzz_protocol fuzz_protocol_main.cpp)
  target_compile_options(anicoat_fuzz_protocol PRIVATE -fsanitize=fuzzer)
  target_link_options(anicoat_fuzz_protocol PRIVATE -fsanitize=fuzzer)
  target_link_libraries(anicoat_fuzz_protocol PRIVATE anicoat_device anicoat_warnings)
endif()
