# Small infrastructure under every library: the one parallel loop, mapped files, atomic output
# files, the memory probe, and the generated version header.
add_library(hrisk_base parallel_for.cpp mapped_file.cpp output_file.cpp system_memory.cpp)
target_include_directories(hrisk_base PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
# The version, from project(): hrisk/version.hpp, generated for every library (the API, the
# CLI's --version, the fit's generator field); cmake/install.cmake installs it.
configure_file(${PROJECT_SOURCE_DIR}/cmake/version.hpp.in ${PROJECT_BINARY_DIR}/generated/hrisk/version.hpp @ONLY)
target_include_directories(hrisk_base PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(hrisk_base PRIVATE $<BUILD_INTERFACE:hrisk_warnings>)
# parallel_for's threads. The installed package's consumers get -pthread as a flag.
target_link_libraries(hrisk_base PUBLIC $<BUILD_INTERFACE:Threads::Threads> $<INSTALL_INTERFACE:-pthread>)
