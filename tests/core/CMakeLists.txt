anicoat_test(anicoat_core_tests
  test_halfdiff.cpp
  test_half.cpp
  test_grid.cpp
  test_dataset.cpp
  test_image_io.cpp
  test_aniso_model.cpp
  test_lobes.cpp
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
  test_render_modes_lights.cpp
  test_alignment_field.cpp
  test_gltf.cpp
  test_environment.cpp
  test_fuzz_inputs.cpp
  test_enum_names.cpp
  test_parameter_flags.cpp
  LIBS anicoat_core
)

# The Lobe concept catches a forgotten function at compile time (core/include/anicoat/core/model/lobe.h):
# the same trait compiles when complete and is rejected, naming the missing function, when not.
add_test(NAME core.lobe_concept.complete
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only -DANICOAT_COMPLETE_LOBE
                 -I${PROJECT_SOURCE_DIR}/core/include ${CMAKE_CURRENT_SOURCE_DIR}/compile_checks/lobe_concept_check.cpp)
add_test(NAME core.lobe_concept.forgotten_function_fails
         COMMAND ${CMAKE_CXX_COMPILER} -std=c++20 -fsyntax-only
                 -I${PROJECT_SOURCE_DIR}/core/include ${CMAKE_CURRENT_SOURCE_DIR}/compile_checks/lobe_concept_check.cpp)
# Passes only on the compiler's constraint diagnostic for the missing `inverse` (its exit status
# is ignored with a pass expression; any other failure, a missing header say, does not match):
# GCC says the required expression "is invalid", Clang that it "would be invalid".
set_tests_properties(core.lobe_concept.forgotten_function_fails PROPERTIES
                     PASS_REGULAR_EXPRESSION "L::inverse\\(q, nu\\)[^\n]*(is|would be) invalid")
set_tests_properties(core.lobe_concept.complete core.lobe_concept.forgotten_function_fails PROPERTIES LABELS core)
