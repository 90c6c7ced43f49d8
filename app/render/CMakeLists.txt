# The GL renderer library shared by the headless command and the desktop viewer. It links no
# GL library: entry points come from the context's getProcAddress (src/gl_api.cpp).
set(ANICOAT_SHADER_FILES
  ${PROJECT_SOURCE_DIR}/shaders/surface_coating.vert
  ${PROJECT_SOURCE_DIR}/shaders/surface_coating.frag
  ${PROJECT_SOURCE_DIR}/shaders/common_shading.glsl
  ${PROJECT_SOURCE_DIR}/shaders/common_halfdiff.glsl
  ${PROJECT_SOURCE_DIR}/shaders/common_alignment.glsl
  ${PROJECT_SOURCE_DIR}/shaders/common_tiling.glsl
  ${PROJECT_SOURCE_DIR}/shaders/surface_simple.frag
  ${PROJECT_SOURCE_DIR}/shaders/bench_floor.frag
  ${PROJECT_SOURCE_DIR}/shaders/present_display.vert
  ${PROJECT_SOURCE_DIR}/shaders/present_display.frag
  ${PROJECT_SOURCE_DIR}/shaders/environment_lighting.glsl
  ${PROJECT_SOURCE_DIR}/shaders/scene_background.frag
  ${PROJECT_SOURCE_DIR}/shaders/present_accumulate.frag
)
# The uniform block of the scene programs, generated from coating_uniforms.h (the C++ struct is
# the one definition) and embedded with the shaders.
add_executable(anicoat_generate_uniforms src/generate_uniforms_main.cpp src/coating_uniforms_glsl.cpp)
target_include_directories(anicoat_generate_uniforms PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_generate_uniforms PRIVATE anicoat_warnings)
set(ANICOAT_UNIFORMS_GLSL ${CMAKE_CURRENT_BINARY_DIR}/generated/coating_uniforms.glsl)
add_custom_command(
  OUTPUT ${ANICOAT_UNIFORMS_GLSL}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND anicoat_generate_uniforms ${ANICOAT_UNIFORMS_GLSL}
  DEPENDS anicoat_generate_uniforms
  COMMENT "Generating coating_uniforms.glsl"
  VERBATIM)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp
  COMMAND ${CMAKE_COMMAND} "-DSHADERS=${ANICOAT_SHADER_FILES};${ANICOAT_UNIFORMS_GLSL}"
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/src/embed_shaders.cmake
  DEPENDS ${ANICOAT_SHADER_FILES} ${ANICOAT_UNIFORMS_GLSL} ${CMAKE_CURRENT_SOURCE_DIR}/src/embed_shaders.cmake
  COMMENT "Embedding shaders"
  VERBATIM)
add_library(anicoat_render
  src/coating_renderer.cpp
  src/coating_uniforms_glsl.cpp
  src/gl_api.cpp
  src/scene.cpp
  src/scene_file.cpp
  src/shader_library.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp
)
target_include_directories(anicoat_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE src)
target_compile_definitions(anicoat_render PRIVATE ANICOAT_SHADER_SOURCE_DIR="${PROJECT_SOURCE_DIR}/shaders"
  ANICOAT_MODEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}/models")
target_link_libraries(anicoat_render PUBLIC anicoat_core PRIVATE anicoat_warnings)

# Headless OpenGL through OSMesa: only for binaries without a window.
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(anicoat_headless src/headless_context.cpp)
target_include_directories(anicoat_headless PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_headless PUBLIC anicoat_core PRIVATE PkgConfig::OSMESA anicoat_warnings)
