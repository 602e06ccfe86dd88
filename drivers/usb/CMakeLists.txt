# Thorlabs APT motion controllers over libusb (FTDI set-up done by hand, no libftdi).
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
target_sources(pinhole_drivers PRIVATE
  apt_codec.cpp
  apt_stage.cpp
  ftdi_framing.cpp
  ftdi_port.cpp
  register.cpp
)
target_link_libraries(pinhole_drivers PRIVATE PkgConfig::LIBUSB spdlog::spdlog)
