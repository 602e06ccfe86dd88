# The live view pinholed serves at / (docs/live-view.md): npm ci of the locked
# packages into the build tree, then esbuild bundles src/ into web/dist, which
# pinholed finds there and cmake --install puts in DATADIR/pinhole/web.
include(GNUInstallDirs)
find_program(PINHOLE_NPM npm REQUIRED)
find_program(PINHOLE_NODE node REQUIRED)

set(web_build ${CMAKE_CURRENT_BINARY_DIR})
# npm ci writes node_modules/.package-lock.json last: the stamp, so npm ci runs
# again only when package.json or the lock changes, and a build with
# node_modules present needs no network. --prefer-offline: packages in npm's
# cache are not checked again with the registry.
set(web_stamp ${web_build}/node_modules/.package-lock.json)
add_custom_command(
  OUTPUT ${web_stamp}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
          ${web_build}
  # Install scripts stay off: esbuild's binary comes as its own npm package.
  COMMAND ${PINHOLE_NPM} ci --no-audit --no-fund --ignore-scripts --prefer-offline --loglevel=error
  WORKING_DIRECTORY ${web_build}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "npm ci (the live view's packages)")

file(GLOB web_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*)
add_custom_command(
  OUTPUT ${web_build}/dist/index.html ${web_build}/dist/assets/main.js
  COMMAND ${PINHOLE_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs ${web_build}/node_modules ${web_build}/dist
  DEPENDS ${web_stamp} ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/build.mjs
  COMMENT "Bundling the live view (esbuild)")
add_custom_target(web_assets ALL DEPENDS ${web_build}/dist/index.html)

install(DIRECTORY ${web_build}/dist/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pinhole/web COMPONENT runtime)
add_dependencies(pinholed web_assets)  # a pinholed built here serves its page
