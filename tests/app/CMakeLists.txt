anicoat_test(anicoat_app_tests
  test_renderer.cpp
  test_glsl_twin.cpp
  test_environment_render.cpp
  test_colour_render.cpp
  test_cli_environment.cpp
  test_alignment_render.cpp
  test_cli.cpp
  test_cli_sweep.cpp
  test_report_browser.cpp
  test_demo.cpp
  test_cli_pipeline.cpp
  ${PROJECT_SOURCE_DIR}/app/tools/anicoat/demo_metrics.cpp
  ${PROJECT_SOURCE_DIR}/app/tools/anicoat/report_html.cpp
  LIBS anicoat_render anicoat_headless anicoat_core
)
# app/render/src: the GLSL twin test drives GL through the renderer's entry-point table (gl_api.h).
target_include_directories(anicoat_app_tests PRIVATE ${PROJECT_SOURCE_DIR}/app/tools/anicoat
  ${PROJECT_SOURCE_DIR}/app/render/src)
add_dependencies(anicoat_app_tests anicoat)

# The alignment panel's picking is tested here; its file includes ImGui.
pkg_check_modules(TEST_IMGUI REQUIRED IMPORTED_TARGET imgui)
# The desktop viewer: the session on a headless context, the window-free units, and the real
# window under Xvfb driven by scripts.
anicoat_test(anicoat_viewer_tests
  test_viewer_units.cpp
  test_viewer_session.cpp
  test_viewer_window.cpp
  x11_keys.cpp
  test_alignment_panel.cpp
  ${PROJECT_SOURCE_DIR}/app/tools/anicoat-view/alignment_panel.cpp
  LIBS anicoat_view anicoat_headless anicoat_render anicoat_core PkgConfig::TEST_IMGUI
)
target_include_directories(anicoat_viewer_tests PRIVATE ${PROJECT_SOURCE_DIR}/app/tools/anicoat-view)
# Xlib: the window tests send key events to the viewer's window (a fast Ctrl+Z).
find_package(X11 REQUIRED)
target_link_libraries(anicoat_viewer_tests PRIVATE X11::X11)
add_dependencies(anicoat_viewer_tests anicoat-view anicoat)
