anicoat_test(anicoat_fit_tests
  test_fit_model.cpp
  test_fit_presets.cpp
  test_fit_global.cpp
  LIBS anicoat_fit anicoat_core
)
