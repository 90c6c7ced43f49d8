# anicoat_device: instrument description and kinematics, acquisition plan, line protocol, serial
# transport (libserialport) and USB discovery (libusb), the simulated instrument and the capture
# scheduler. Links core; core never links this.
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

# The default instrument is compiled in so that no file has to be found at run time.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/instruments/default.json ANICOAT_DEFAULT_INSTRUMENT_JSON)
configure_file(src/default_instrument.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_instrument.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS instruments/default.json)

add_library(anicoat_device
  src/capture.cpp
  src/file_util.cpp
  src/gonio_kinematics.cpp
  src/hdr.cpp
  src/instrument.cpp
  src/instrument_client.cpp
  src/kinematics.cpp
  src/plan.cpp
  src/protocol.cpp
  src/serial_transport.cpp
  src/sim_coating.cpp
  src/simulator.cpp
  src/usb_discovery.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_instrument.cpp
)
target_include_directories(anicoat_device PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(anicoat_device
  PUBLIC anicoat_core
  PRIVATE PkgConfig::LIBSERIALPORT PkgConfig::LIBUSB anicoat_warnings)

add_executable(anicoat-capture tools/capture_main.cpp)
target_link_libraries(anicoat-capture PRIVATE anicoat_device CLI11::CLI11 anicoat_warnings)
add_executable(anicoat-gonio-sim tools/gonio_sim_main.cpp)
target_link_libraries(anicoat-gonio-sim PRIVATE anicoat_device CLI11::CLI11 anicoat_warnings)
anicoat_sanitizer_o0(anicoat-capture)
anicoat_sanitizer_o0(anicoat-gonio-sim)
