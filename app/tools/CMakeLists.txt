# The executables.

# The anicoat command line.
add_executable(anicoat
  anicoat/main.cpp
  anicoat/cmd_dataset.cpp
  anicoat/cmd_synth.cpp
  anicoat/cmd_import.cpp
  anicoat/cmd_framework.cpp
  anicoat/cmd_model.cpp
  anicoat/cmd_render.cpp
  anicoat/cmd_demo.cpp
  anicoat/demo_metrics.cpp
  anicoat/demo_runner.cpp
  anicoat/report_html.cpp
  anicoat/video_writer.cpp
)
target_include_directories(anicoat PRIVATE anicoat)
target_link_libraries(anicoat PRIVATE anicoat_render anicoat_headless anicoat_fit anicoat_core CLI11::CLI11
  anicoat_warnings)
anicoat_sanitizer_o0(anicoat)

# Generates models/car.gltf (committed; rerun only when makeCarBody changes).
add_executable(anicoat-make-car make-car/make_car.cpp)
target_link_libraries(anicoat-make-car PRIVATE anicoat_core anicoat_warnings)

# The desktop viewer anicoat-view (docs/viewer.md): the anicoat_view library in a GLFW window with
# OpenGL (for its display texture) and Dear ImGui.
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
add_executable(anicoat-view anicoat-view/main.cpp anicoat-view/viewer_app.cpp
  anicoat-view/environment_panel.cpp anicoat-view/alignment_panel.cpp)
target_include_directories(anicoat-view PRIVATE anicoat-view)
target_link_libraries(anicoat-view PRIVATE anicoat_view PkgConfig::IMGUI PkgConfig::GLFW3 OpenGL::OpenGL
  CLI11::CLI11 ${CMAKE_DL_LIBS} anicoat_warnings)
# Its own files are the window, panels and options; the viewer's work is in anicoat_view.
anicoat_sanitizer_o0(anicoat-view)

# The executables sit together in build/app/ (the README, the Makefile and the tests run them there).
set_target_properties(anicoat anicoat-view anicoat-make-car PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/app)
