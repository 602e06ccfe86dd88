# What `cmake --install` puts where (GNU layout under CMAKE_INSTALL_PREFIX):
#   bin/pinhole, bin/pinholed
#   lib/libpinhole_processing.a, include/pinhole/processing.hpp and processing/*.hpp
#   lib/cmake/pinhole/ (find_package(pinhole): pinhole::processing), lib/pkgconfig/pinhole-processing.pc
#   the Python package pinhole (python/CMakeLists.txt)
#   share/pinhole/: the example configs (hardware, scans, specimens, calibration, dyes.yaml)
#   SYSCONFDIR/pinhole/hardware/instrument.yaml: the profile pinholed.service starts with (the simulator)
#   lib/systemd/system/pinholed.service, lib/sysusers.d/pinhole.conf (its service user)
#   share/doc/pinhole/: README and docs
# tools/check-install.sh installs into a staging directory and checks all of it.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS pinhole pinholed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)

# The processing library and its headers, exported as pinhole::processing.
set_target_properties(pinhole_processing PROPERTIES EXPORT_NAME processing)
install(TARGETS pinhole_processing EXPORT pinholeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
file(GLOB pinhole_processing_headers ${PINHOLE_SOURCE_DIR}/processing/include/pinhole/processing/*.hpp)
# Those two are the segmentation library's (OpenCV), which is not installed.
list(FILTER pinhole_processing_headers EXCLUDE REGEX "/(local_operator|ellipse_fit_measurer)\\.hpp$")
install(FILES ${pinhole_processing_headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pinhole/processing
        COMPONENT development)
install(FILES ${PINHOLE_SOURCE_DIR}/processing/include/pinhole/processing.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pinhole COMPONENT development)

set(pinhole_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/pinhole)
install(EXPORT pinholeTargets NAMESPACE pinhole:: DESTINATION ${pinhole_cmake_dir} COMPONENT development)
configure_package_config_file(${PINHOLE_SOURCE_DIR}/cmake/pinholeConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/generated/pinholeConfig.cmake
                              INSTALL_DESTINATION ${pinhole_cmake_dir})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/generated/pinholeConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/generated/pinholeConfig.cmake
              ${CMAKE_BINARY_DIR}/generated/pinholeConfigVersion.cmake
        DESTINATION ${pinhole_cmake_dir} COMPONENT development)
# Relocatable: the prefix found from where the file lies (a staging directory, a DESTDIR).
file(RELATIVE_PATH PINHOLE_PC_TO_PREFIX /root/${CMAKE_INSTALL_LIBDIR}/pkgconfig /root)
configure_file(${PINHOLE_SOURCE_DIR}/cmake/pinhole-processing.pc.in
               ${CMAKE_BINARY_DIR}/generated/pinhole-processing.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/generated/pinhole-processing.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT development)

# The example configs keep their layout: they name each other by relative paths.
install(DIRECTORY ${PINHOLE_SOURCE_DIR}/config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pinhole
        COMPONENT runtime PATTERN systemd EXCLUDE)

# The daemon's profile: the simulator's, its references made absolute into share/pinhole.
set(pinhole_share_dir ${CMAKE_INSTALL_FULL_DATADIR}/pinhole)
file(READ ${PINHOLE_SOURCE_DIR}/config/hardware/sim.yaml pinhole_instrument)
string(REPLACE "dyes: ../dyes.yaml" "dyes: ${pinhole_share_dir}/dyes.yaml" pinhole_instrument "${pinhole_instrument}")
string(REPLACE "specimen: ../specimens/" "specimen: ${pinhole_share_dir}/specimens/" pinhole_instrument
       "${pinhole_instrument}")
file(WRITE ${CMAKE_BINARY_DIR}/generated/instrument.yaml
     "# pinholed's instrument (pinholed.service --hardware): the simulator as shipped.\n"
     "# Replace it with the real instrument's profile (${pinhole_share_dir}/hardware has examples).\n"
     "${pinhole_instrument}")
install(FILES ${CMAKE_BINARY_DIR}/generated/instrument.yaml
        DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/pinhole/hardware COMPONENT runtime)

# systemd: the unit with this prefix's paths, and the service user it runs as.
set(PINHOLE_SHARE_DIR ${pinhole_share_dir})
set(PINHOLE_DOC_DIR ${CMAKE_INSTALL_FULL_DOCDIR})
set(PINHOLE_BIN_DIR ${CMAKE_INSTALL_FULL_BINDIR})
set(PINHOLE_ETC_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR}/pinhole)
configure_file(${PINHOLE_SOURCE_DIR}/config/systemd/pinholed.service.in
               ${CMAKE_BINARY_DIR}/generated/pinholed.service @ONLY)
# systemd's own directories: lib/, never the multiarch library directory.
install(FILES ${CMAKE_BINARY_DIR}/generated/pinholed.service DESTINATION lib/systemd/system COMPONENT runtime)
install(FILES ${PINHOLE_SOURCE_DIR}/config/systemd/pinhole.sysusers.conf
        DESTINATION lib/sysusers.d RENAME pinhole.conf COMPONENT runtime)

install(FILES ${PINHOLE_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
install(DIRECTORY ${PINHOLE_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT runtime)
