# anicoat_core: data model, geometry, dataset I/O, synthetic coatings, framework, CPU shading.
# No OpenGL, window, serial or Ceres dependency.
add_library(anicoat_core
  src/atomic_file.cpp
  src/averaging.cpp
  src/baselines.cpp
  src/alignment_field.cpp
  src/aniso_model.cpp
  src/characteristic.cpp
  src/coating.cpp
  src/compare.cpp
  src/composition.cpp
  src/car_model.cpp
  src/cpu_render.cpp
  src/dataset.cpp
  src/environment.cpp
  src/error.cpp
  src/font_freetype.cpp
  src/gltf_loader.cpp
  src/grid.cpp
  src/halfdiff.cpp
  src/image.cpp
  src/image_io.cpp
  src/json_limits.cpp
  src/import.cpp
  src/lowfreq.cpp
  src/parallel.cpp
  src/parse_number.cpp
  src/reconstruct.cpp
  src/plot.cpp
  src/mesh.cpp
  src/shading.cpp
  src/simple_material.cpp
  src/tile_sampling.cpp
  src/shift_table.cpp
  src/synth.cpp
  src/synth_optics.cpp
  src/synth_params.cpp
)
find_package(Freetype REQUIRED)
target_include_directories(anicoat_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE TinyGLTF::TinyGLTF OpenImageIO::OpenImageIO Freetype::Freetype PkgConfig::FFTW3 anicoat_warnings)

add_subdirectory(fit)
