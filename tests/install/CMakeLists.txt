# `cmake --install` into a staging directory, checked (tools/check-install.sh):
# the layout, the systemd unit, a consumer of the installed library.
add_test(NAME install.staging
         COMMAND ${PINHOLE_SOURCE_DIR}/tools/check-install.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/install-check)
set_tests_properties(install.staging PROPERTIES LABELS "install;integration" TIMEOUT 600)
