# `cpack -G DEB` (make deb): one Debian package of everything `cmake --install`
# installs, for a tree configured with -DCMAKE_INSTALL_PREFIX=/usr (the unit's
# and the profile's paths are the configured prefix's). Its maintainer scripts
# (packaging/debian/) create the service user and reload systemd.
# Packaging what was built, not building everything first (the test suite too):
# `cmake --build` is its own step before cpack and `cmake --install`.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME pinhole)
set(CPACK_PACKAGE_VENDOR pinhole)
set(CPACK_PACKAGE_CONTACT "pinhole maintainers <pinhole@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "confocal z-stack acquisition with live marching-cubes measurement")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_STRIP_FILES ON)  # the debug information stays in the build tree
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# The shared libraries the binaries and the module link, found by dpkg-shlibdeps;
# NumPy is imported at run time, systemd reads the unit.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "python3 (>= 3.11), python3 (<< 3.12), python3-numpy, systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PINHOLE_SOURCE_DIR}/packaging/debian/postinst
    ${PINHOLE_SOURCE_DIR}/packaging/debian/prerm
    ${PINHOLE_SOURCE_DIR}/packaging/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# The profile pinholed starts with is the administrator's to edit: a conffile.
list(APPEND CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/generated/conffiles)
file(WRITE ${CMAKE_BINARY_DIR}/generated/conffiles "${CMAKE_INSTALL_FULL_SYSCONFDIR}/pinhole/hardware/instrument.yaml\n")
include(CPack)
