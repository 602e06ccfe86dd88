find_package(PNG REQUIRED)  # the PNG test decodes what the daemon encodes
pinhole_add_test(daemon_unit_tests
  SOURCES scan_id_test.cpp listen_address_test.cpp bearer_token_test.cpp event_stream_test.cpp
          frame_png_test.cpp frame_previews_test.cpp state_store_test.cpp plan_intake_test.cpp metrics_text_test.cpp
          scan_list_test.cpp
  LIBS pinhole_daemon PNG::PNG
  LABELS unit acquisition daemon)
target_include_directories(daemon_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)

# The live view's files: which requests go without the token, where the page is found.
pinhole_add_test(daemon_web_assets_tests
  SOURCES web_assets_test.cpp
  LIBS pinhole_daemon
  LABELS unit acquisition daemon)
target_include_directories(daemon_web_assets_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
