# The live view in headless Chromium against a real pinholed (about a minute: label slow).
# Screenshots and figures.json land in this build dir's artefacts/.
find_program(PINHOLE_CHROMIUM chromium REQUIRED)
# Under the sanitizers (make test-asan) it runs every step; its wall-time bounds are only logged.
set(live_view_sanitized)
if(PINHOLE_SANITIZE)
  set(live_view_sanitized --sanitized)
endif()
add_test(NAME live_view_e2e
  COMMAND ${PINHOLE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/live_view_e2e.mjs
          --pinholed $<TARGET_FILE:pinholed> --source ${PINHOLE_SOURCE_DIR}
          --node-modules ${CMAKE_BINARY_DIR}/web/node_modules --out ${CMAKE_CURRENT_BINARY_DIR}/artefacts
          --chromium ${PINHOLE_CHROMIUM} ${live_view_sanitized})
# Alone: its figures (render time, the twenty pages' slowdown) and the provisional
# measurement, which takes only idle cores, need the machine to itself.
set_tests_properties(live_view_e2e PROPERTIES LABELS "integration;daemon;web;slow" TIMEOUT 600 RUN_SERIAL TRUE)
