# The desktop viewer's window-free part (session, edit pipeline, camera, scripts, plots, hover
# probe; docs/viewer.md): a library that the tests drive in a headless context and that the
# anicoat-view executable (tools/anicoat-view) puts in a GLFW window.
add_library(anicoat_view
  src/edit_pipeline.cpp
  src/hover_probe.cpp
  src/orbit_camera.cpp
  src/slice_plots.cpp
  src/view_display.cpp
  src/view_script.cpp
  src/view_state.cpp
  src/viewer_session.cpp
)
target_include_directories(anicoat_view PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_view PUBLIC anicoat_render anicoat_core PRIVATE anicoat_fit anicoat_warnings)
