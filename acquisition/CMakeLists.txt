# pinhole_acquisition: plans, the engine, sinks, storage, reports, and the executables.
configure_file(include/pinhole/acquisition/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/pinhole/acquisition/version.hpp @ONLY)

add_subdirectory(storage)

add_library(pinhole_acquisition
  engine/channel_pair_correction.cpp
  engine/channel_pair_correction_sink.cpp
  engine/engine.cpp
  engine/fault_report.cpp
  engine/frame_averaging.cpp
  engine/frame_bus.cpp
  engine/instrument.cpp
  engine/instrument_check.cpp
  engine/instrument_traits.cpp
  engine/live_measurement_sink.cpp
  engine/measure_sink.cpp
  engine/mesh_output.cpp
  engine/provisional_measurer.cpp
  engine/scan_recovery.cpp
  engine/scan_runner.cpp
  engine/stack_writer_sink.cpp
  engine/time_lapse_runner.cpp
  engine/time_lapse_recovery.cpp
  plan/config_kind.cpp
  plan/measure_method.cpp
  plan/mixing_matrix_file.cpp
  plan/plan_series.cpp
  plan/schedule.cpp
  plan/scan_plan.cpp
  plan/useq_sequence.cpp
  report/channel_psf.cpp
  report/chondron_report.cpp
  report/instrument_report.cpp
  report/psf_from_optics.cpp
  report/recorded_settings.cpp
  report/report.cpp
  report/truth_matching.cpp
  report/time_lapse_report.cpp
)
target_include_directories(pinhole_acquisition PUBLIC include ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(pinhole_acquisition PUBLIC pinhole_processing pinhole_segmentation pinhole_drivers pinhole_sim
  pinhole_storage nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt Threads::Threads)

add_executable(pinhole
  cli/batch_inputs.cpp
  cli/batch_measure.cpp
  cli/batch_table.cpp
  cli/calibrate_command.cpp
  cli/chondron_table.cpp
  cli/corrected_planes.cpp
  cli/dry_run.cpp
  cli/devices_command.cpp
  cli/dividing_measure.cpp
  cli/ellipse_fit_measure.cpp
  cli/existing_outputs.cpp
  cli/export_command.cpp
  cli/filtered_planes.cpp
  cli/main.cpp
  cli/binary_measure.cpp
  cli/measure_command.cpp
  cli/measure_inputs.cpp
  cli/measure_output.cpp
  cli/measure_settings_choice.cpp
  cli/progress_printer.cpp
  cli/psf_command.cpp
  cli/psf_estimate_option.cpp
  cli/recover_command.cpp
  cli/result_table.cpp
  cli/scan_command.cpp
  cli/time_lapse_scan.cpp
  cli/series_summary.cpp
  cli/simulate_command.cpp
  cli/validate_command.cpp
  cli/warning_lines.cpp
)
target_link_libraries(pinhole PRIVATE pinhole_acquisition CLI11::CLI11)
set_target_properties(pinhole PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# `pinhole reproduce`: the 1998 report's tables on simulated data, measured
# through the measure command's own entry point (cli/), plotted with PLplot.
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
target_sources(pinhole PRIVATE
  cli/reproduce_command.cpp
  reproduce/datasets.cpp
  reproduce/findings.cpp
  reproduce/measure_runs.cpp
  reproduce/plots.cpp
  reproduce/progress_line.cpp
  reproduce/report_1998.cpp
  reproduce/report_tables.cpp
  reproduce/report_writer.cpp
  reproduce/reproduce_plan.cpp
  reproduce/reproduction.cpp
  reproduce/studies.cpp
  reproduce/table.cpp
)
target_include_directories(pinhole PRIVATE cli reproduce)
target_link_libraries(pinhole PRIVATE PkgConfig::PLPLOT yaml-cpp)
target_compile_definitions(pinhole PRIVATE PINHOLE_CONFIG_DIR="${PINHOLE_SOURCE_DIR}/config")

# pinholed: the daemon library (HTTP API, scan queue, state dir) and executable.
# The server is Boost.Beast (header-only): every connection asynchronous, so idle
# clients and event followers hold no thread. cpp-httplib is the clients' only.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Boost 1.74 REQUIRED)
find_package(PNG REQUIRED)
add_library(pinhole_daemon
  daemon/api_routes.cpp
  daemon/bearer_token.cpp
  daemon/daemon_client.cpp
  daemon/event_follower.cpp
  daemon/event_stream.cpp
  daemon/frame_png.cpp
  daemon/frame_previews.cpp
  daemon/http_connection.cpp
  daemon/http_exchange.cpp
  daemon/http_router.cpp
  daemon/http_server.cpp
  daemon/listen_address.cpp
  daemon/live_event.cpp
  daemon/metrics_text.cpp
  daemon/plan_intake.cpp
  daemon/request_target.cpp
  daemon/scan_id.cpp
  daemon/scan_list.cpp
  daemon/scan_service.cpp
  daemon/process_figures.cpp
  daemon/instrument_snapshot.cpp
  daemon/scan_service_recovery.cpp
  daemon/scan_status.cpp
  daemon/state_store.cpp
  daemon/web_assets.cpp
)
# Where pinholed looks for the live view (web/): installed, and in this build tree.
include(GNUInstallDirs)
set_source_files_properties(daemon/web_assets.cpp PROPERTIES COMPILE_DEFINITIONS
  "PINHOLE_WEB_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/pinhole/web\";PINHOLE_WEB_BUILD_DIR=\"${CMAKE_BINARY_DIR}/web/dist\"")
target_link_libraries(pinhole_daemon PUBLIC pinhole_acquisition PkgConfig::HTTPLIB PRIVATE PNG::PNG Boost::headers)
target_compile_definitions(pinhole_daemon PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)

add_executable(pinholed daemon/main.cpp)
target_link_libraries(pinholed PRIVATE pinhole_daemon CLI11::CLI11)
set_target_properties(pinholed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# The CLI's daemon client commands (submit, status, watch, cancel).
target_sources(pinhole PRIVATE
  cli/client_cancel.cpp
  cli/client_connection.cpp
  cli/client_status.cpp
  cli/client_submit.cpp
  cli/client_watch.cpp
)
target_link_libraries(pinhole PRIVATE pinhole_daemon)
