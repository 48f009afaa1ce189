hrisk_test(cli_test
  SOURCES cli_test.cpp predict_monitor_test.cpp options_test.cpp ${PROJECT_SOURCE_DIR}/cli/cli_options.cpp
  LIBS hrisk_models nlohmann_json::nlohmann_json CLI11::CLI11 fmt::fmt)
add_dependencies(cli_test hrisk)
