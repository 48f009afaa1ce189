# What the command lines share (hrisk, and hrisk-mpi in distributed/): option checks, number
# formatting, the property file's path to checked properties and the check report.
add_library(hrisk_cli_common STATIC cli_options.cpp check_report.cpp)
target_link_libraries(hrisk_cli_common PUBLIC hrisk_workcell hrisk_checker hrisk_lang hrisk_models CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt PRIVATE hrisk_warnings)

# One file per subcommand; main.cpp only registers them.
add_executable(hrisk
  main.cpp
  cmd_info.cpp
  cmd_export.cpp
  cmd_check.cpp
  cmd_fit.cpp
  cmd_simulate_trajectories.cpp
  cmd_abstract.cpp cmd_validate.cpp
  cmd_predict.cpp predict_plot.cpp
  cmd_monitor.cpp
  cmd_simulate.cpp
  cell_setup.cpp
  progress_bar.cpp
  model_input.cpp
  scripts.cpp
)
target_link_libraries(hrisk PRIVATE hrisk_cli_common hrisk_api hrisk_sim hrisk_checker hrisk_lang hrisk_abstraction hrisk_models
                      CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt hrisk_warnings)
set_source_files_properties(scripts.cpp PROPERTIES COMPILE_DEFINITIONS HRISK_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scripts/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hrisk/scripts FILES_MATCHING PATTERN "*.py")
