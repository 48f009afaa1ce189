add_library(hrisk_models
  state_set.cpp
  dtmc.cpp
  mapped_file.cpp
  text_input.cpp
  prism_explicit.cpp
  prism_rewards.cpp
  storm_drn.cpp
  human_motion.cpp
  robot.cpp
  task_program.cpp
  occupancy.cpp
  robot_motion.cpp
  scenario.cpp
  robot_environment.cpp
  parallel_for.cpp
  system_memory.cpp
)
target_include_directories(hrisk_models PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
# The version, from project(): hrisk/version.hpp, generated for every library above models (the
# API, the CLI's --version, the fit's generator field); cmake/install.cmake installs it.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/hrisk/version.hpp @ONLY)
target_include_directories(hrisk_models PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(hrisk_models PUBLIC Eigen3::Eigen hrisk_diagnostics PRIVATE $<BUILD_INTERFACE:hrisk_warnings>)
# Scenario files (models/scenario.cpp); static builds export it: hriskConfig needs find_dependency(yaml-cpp).
target_link_libraries(hrisk_models PRIVATE yaml-cpp)
# The .tra reader parses large files with two threads. The installed package's consumers get
# -pthread as a flag (hriskConfig does not look for the Threads package).
target_link_libraries(hrisk_models PRIVATE $<BUILD_INTERFACE:Threads::Threads> $<INSTALL_INTERFACE:-pthread>)
