# The robot cell: the planar arm, its task program and committed motion, swept occupancy, the
# time-varying atoms of the general path, the collision predictor, and the one decision rule
# (people seen, robot state) -> HALT/GO (decide.hpp).
add_library(hrisk_workcell
  robot.cpp
  task_program.cpp
  robot_motion.cpp
  occupancy.cpp
  scenario.cpp
  robot_environment.cpp
  collision_predictor.cpp
  calibration.cpp
  decide.cpp
  monitor.cpp
)
target_include_directories(hrisk_workcell PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
target_link_libraries(hrisk_workcell PUBLIC hrisk_abstraction hrisk_models Eigen3::Eigen
                      PRIVATE fmt::fmt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json> $<BUILD_INTERFACE:hrisk_warnings>)
# Scenario files (workcell/scenario.cpp); static builds export it: hriskConfig needs find_dependency(yaml-cpp).
target_link_libraries(hrisk_workcell PRIVATE yaml-cpp)
