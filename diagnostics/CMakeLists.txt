# One diagnostic type, one formatter, one "did you mean" rule for every input (the lowest folder).
add_library(hrisk_diagnostics diagnostic.cpp)
target_include_directories(hrisk_diagnostics PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
target_link_libraries(hrisk_diagnostics PRIVATE $<BUILD_INTERFACE:hrisk_warnings>)
