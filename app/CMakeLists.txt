# app: the GL renderer library (render/), the viewer's window-free library (view/) and the
# executables (tools/: anicoat, anicoat-view, anicoat-make-car).
add_subdirectory(render)
add_subdirectory(view)
add_subdirectory(tools)
