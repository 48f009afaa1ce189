add_library(hrisk_models
  state_set.cpp
  dtmc.cpp
  text_input.cpp
  prism_explicit.cpp
  prism_rewards.cpp
  storm_drn.cpp
  human_motion.cpp
)
target_include_directories(hrisk_models PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
target_link_libraries(hrisk_models PUBLIC Eigen3::Eigen hrisk_diagnostics hrisk_base PRIVATE $<BUILD_INTERFACE:hrisk_warnings>)
# The .tra reader parses large files with two threads. The installed package's consumers get
# -pthread as a flag (hriskConfig does not look for the Threads package).
target_link_libraries(hrisk_models PRIVATE $<BUILD_INTERFACE:Threads::Threads> $<INSTALL_INTERFACE:-pthread>)
