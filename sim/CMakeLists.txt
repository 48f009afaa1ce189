# The simulated working day of a robot cell and the halt policies compared on it (issue 7).
add_library(hrisk_sim
  baselines.cpp
  matched.cpp
  operators.cpp
  policies.cpp
  study.cpp
  study_outputs.cpp
  working_day.cpp
)
target_include_directories(hrisk_sim PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include/hrisk>)
target_link_libraries(hrisk_sim
  PUBLIC hrisk_workcell hrisk_checker hrisk_abstraction hrisk_models
  PRIVATE fmt::fmt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:hrisk_warnings>)
