anicoat_test(anicoat_core_tests
  test_halfdiff.cpp
  test_grid.cpp
  test_dataset.cpp
  test_aniso_model.cpp
  test_characteristic.cpp
  test_plot.cpp
  test_import.cpp
  test_framework.cpp
  test_synth.cpp
  test_framework_validation.cpp
  test_framework_presets.cpp
  test_framework_fidelity.cpp
  test_footprint.cpp
  test_mesh.cpp
  test_shading.cpp
  test_alignment_field.cpp
  test_gltf.cpp
  test_environment.cpp
  test_fuzz_inputs.cpp
  LIBS anicoat_core
)
target_include_directories(anicoat_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests
)
