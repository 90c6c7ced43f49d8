# anicoat_fit: fitting of the parametric anisotropy model (Filip et al. 2021, Sec. 7) with Ceres.
# The only target that includes Ceres; core stays free of it.
find_package(Ceres 2 REQUIRED)
add_library(anicoat_fit
  src/fit_model.cpp
)
target_include_directories(anicoat_fit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_fit PUBLIC anicoat_core PRIVATE Ceres::ceres anicoat_warnings)
