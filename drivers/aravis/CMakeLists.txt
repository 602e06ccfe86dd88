# GenICam cameras through Aravis 0.8 (glib); its headers are system includes.
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
target_sources(pinhole_drivers PRIVATE
  aravis_detector.cpp
  register.cpp
)
target_link_libraries(pinhole_drivers PRIVATE PkgConfig::ARAVIS spdlog::spdlog)
