# Every test that runs the hrisk binary lives here (tests/cli/run.hpp runs it); the binary is
# built before the tests, and a missing one or an unregistered subcommand is a failure.
hrisk_test(cli_test
  SOURCES cli_test.cpp predict_monitor_test.cpp options_test.cpp abstract_test.cpp fit_test.cpp
          simulate_test.cpp rewards_cli_test.cpp reading_test.cpp output_test.cpp plot_test.cpp
          ${PROJECT_SOURCE_DIR}/cli/cli_options.cpp
  LIBS hrisk_workcell hrisk_abstraction hrisk_models nlohmann_json::nlohmann_json CLI11::CLI11 fmt::fmt)
add_dependencies(cli_test hrisk)

# The installed hrisk.pc names the prefix given at install time.
add_test(NAME pkgconfig_prefix
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pkgconfig_prefix.sh ${PROJECT_BINARY_DIR})
set_tests_properties(pkgconfig_prefix PROPERTIES TIMEOUT 300)
