anicoat_test(anicoat_app_tests
  test_renderer.cpp
  test_cli.cpp
  LIBS anicoat_render anicoat_headless anicoat_core
)
target_include_directories(anicoat_app_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
add_dependencies(anicoat_app_tests anicoat)
