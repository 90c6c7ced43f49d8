# The GL renderer library shared by the headless command and the desktop viewer. It links no
# GL library: entry points come from the context's getProcAddress (render/gl_api.cpp).
set(ANICOAT_SHADER_FILES
  ${PROJECT_SOURCE_DIR}/shaders/surface_coating.vert
  ${PROJECT_SOURCE_DIR}/shaders/surface_coating.frag
  ${PROJECT_SOURCE_DIR}/shaders/common_shading.glsl
  ${PROJECT_SOURCE_DIR}/shaders/common_alignment.glsl
  ${PROJECT_SOURCE_DIR}/shaders/common_tiling.glsl
  ${PROJECT_SOURCE_DIR}/shaders/surface_simple.frag
  ${PROJECT_SOURCE_DIR}/shaders/bench_floor.frag
  ${PROJECT_SOURCE_DIR}/shaders/present_display.vert
  ${PROJECT_SOURCE_DIR}/shaders/present_display.frag
  ${PROJECT_SOURCE_DIR}/shaders/environment_lighting.glsl
  ${PROJECT_SOURCE_DIR}/shaders/scene_background.frag
)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp
  COMMAND ${CMAKE_COMMAND} "-DSHADERS=${ANICOAT_SHADER_FILES}"
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/src/render/embed_shaders.cmake
  DEPENDS ${ANICOAT_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/src/render/embed_shaders.cmake
  COMMENT "Embedding shaders"
  VERBATIM)
add_library(anicoat_render
  src/render/coating_renderer.cpp
  src/render/gl_api.cpp
  src/render/scene.cpp
  src/render/scene_file.cpp
  src/render/shader_library.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp
)
target_include_directories(anicoat_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE src)
target_compile_definitions(anicoat_render PRIVATE ANICOAT_SHADER_SOURCE_DIR="${PROJECT_SOURCE_DIR}/shaders"
  ANICOAT_MODEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}/models")
target_link_libraries(anicoat_render PUBLIC anicoat_core PRIVATE anicoat_warnings)

# Headless OpenGL through OSMesa: only for binaries without a window.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(anicoat_headless src/render/headless_context.cpp)
target_include_directories(anicoat_headless PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_headless PUBLIC anicoat_core PRIVATE PkgConfig::OSMESA anicoat_warnings)

# The anicoat command line.
add_executable(anicoat
  src/cli/main.cpp
  src/cli/cmd_dataset.cpp
  src/cli/cmd_synth.cpp
  src/cli/cmd_import.cpp
  src/cli/cmd_framework.cpp
  src/cli/cmd_model.cpp
  src/cli/cmd_render.cpp
  src/cli/cmd_demo.cpp
  src/cli/demo_metrics.cpp
  src/cli/demo_runner.cpp
  src/cli/report_html.cpp
  src/cli/video_writer.cpp
)
target_include_directories(anicoat PRIVATE src)
target_link_libraries(anicoat PRIVATE anicoat_render anicoat_headless anicoat_fit anicoat_core CLI11::CLI11
  anicoat_warnings)

# Generates models/car.gltf (committed; rerun only when makeCarBody changes).
add_executable(anicoat-make-car src/render/make_car.cpp)
target_link_libraries(anicoat-make-car PRIVATE anicoat_core anicoat_warnings)

# The desktop viewer anicoat-view (docs/viewer.md). Its window-free part (session, edit pipeline,
# camera, scripts) is a library that the tests drive in a headless context; the executable adds
# GLFW, OpenGL (for its display texture) and Dear ImGui.
pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
add_library(anicoat_view
  src/view/edit_pipeline.cpp
  src/view/hover_probe.cpp
  src/view/orbit_camera.cpp
  src/view/slice_plots.cpp
  src/view/view_display.cpp
  src/view/view_script.cpp
  src/view/view_state.cpp
  src/view/viewer_session.cpp
)
target_include_directories(anicoat_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/view)
target_link_libraries(anicoat_view PUBLIC anicoat_render anicoat_core PRIVATE anicoat_fit anicoat_warnings)
add_executable(anicoat-view src/view/main.cpp src/view/viewer_app.cpp src/view/environment_panel.cpp
  src/view/alignment_panel.cpp)
target_link_libraries(anicoat-view PRIVATE anicoat_view PkgConfig::IMGUI PkgConfig::GLFW3 OpenGL::OpenGL
  CLI11::CLI11 ${CMAKE_DL_LIBS} anicoat_warnings)
