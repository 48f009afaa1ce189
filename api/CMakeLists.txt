# The façade: load, parse, check, export — the small stable API for embedding (docs/embedding.md);
# the robot cell and its collision predictor (cell.hpp), and the online monitor's fail-safe
# rules over it (monitor.hpp).
add_library(hrisk_api hrisk.cpp cell.cpp work_cell.cpp)
target_include_directories(hrisk_api PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
target_link_libraries(hrisk_api PUBLIC hrisk_workcell hrisk_checker hrisk_abstraction hrisk_models hrisk_properties
                      PRIVATE hrisk_lang fmt::fmt $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>
                      $<BUILD_INTERFACE:hrisk_warnings>)
