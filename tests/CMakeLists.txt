add_subdirectory(core)
add_subdirectory(fit)
add_subdirectory(app)
add_subdirectory(device)
