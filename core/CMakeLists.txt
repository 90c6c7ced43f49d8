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
  PRIVATE TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO Freetype::Freetype PkgConfig::FFTW3 anicoat_warnings)

