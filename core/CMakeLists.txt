# anicoat_core: data model, geometry, dataset I/O, synthetic coatings, framework, CPU shading.
# No OpenGL, window, serial or Ceres dependency.
add_library(anicoat_core
  src/util/atomic_file.cpp
  src/framework/averaging.cpp
  src/framework/baselines.cpp
  src/shading/alignment_field.cpp
  src/model/aniso_model.cpp
  src/framework/characteristic.cpp
  src/dataset/coating.cpp
  src/dataset/provenance.cpp
  src/dataset/compare.cpp
  src/framework/composition.cpp
  src/geometry/car_model.cpp
  src/shading/cpu_render.cpp
  src/dataset/dataset.cpp
  src/shading/environment.cpp
  src/util/error.cpp
  src/util/half.cpp
  src/plot/font_freetype.cpp
  src/geometry/gltf_loader.cpp
  src/geometry/grid.cpp
  src/geometry/halfdiff.cpp
  src/dataset/image.cpp
  src/dataset/image_io.cpp
  src/dataset/exr_codec.cpp
  src/dataset/png_codec.cpp
  src/dataset/oiio_codec.cpp
  src/util/json_limits.cpp
  src/dataset/import.cpp
  src/framework/lowfreq.cpp
  src/util/parallel.cpp
  src/util/parse_number.cpp
  src/util/parameter_flags.cpp
  src/framework/reconstruct.cpp
  src/framework/render_mode.cpp
  src/plot/plot.cpp
  src/geometry/mesh.cpp
  src/shading/shading.cpp
  src/shading/render_modes.cpp
  src/shading/light.cpp
  src/shading/table_builder.cpp
  src/shading/simple_material.cpp
  src/shading/tile_sampling.cpp
  src/framework/shift_table.cpp
  src/synth/synth.cpp
  src/synth/synth_optics.cpp
  src/synth/synth_params.cpp
)
find_package(Freetype REQUIRED)
target_include_directories(anicoat_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE TinyGLTF::TinyGLTF OpenEXR::OpenEXR OpenEXR::OpenEXRCore PNG::PNG Freetype::Freetype PkgConfig::FFTW3
          ${CMAKE_DL_LIBS} anicoat_warnings)

# OpenImageIO (every image format but EXR and PNG) as a module that core loads on first use:
# linked into core, its 260 shared libraries cost every anicoat process a quarter of a second
# of symbol binding at start (docs/development.md). Built before core, so before anything that
# can load it.
add_library(anicoat_oiio MODULE src/dataset/oiio_module.cpp)
target_link_libraries(anicoat_oiio PRIVATE OpenImageIO::OpenImageIO anicoat_warnings)
set_target_properties(anicoat_oiio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                                              CXX_VISIBILITY_PRESET hidden)
add_dependencies(anicoat_core anicoat_oiio)
target_compile_definitions(anicoat_core PRIVATE "ANICOAT_OIIO_MODULE_PATH=\"$<TARGET_FILE:anicoat_oiio>\"")

