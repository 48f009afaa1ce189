add_library(hrisk_checker
  graph.cpp
  next.cpp
  bounded_until.cpp
  until.cpp
  linear_solve.cpp
  rewards.cpp
  direct_lu.cpp
  state_sets.cpp
  filter.cpp
  signature.cpp
  step_limit.cpp
  check.cpp
)
target_include_directories(hrisk_checker PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
target_link_libraries(hrisk_checker PUBLIC hrisk_models hrisk_properties
                      PRIVATE hrisk_umfpack $<BUILD_INTERFACE:hrisk_warnings>)
# OpenMP for the bounded iterations (bounded_until.cpp, next.cpp). The installed package asks
# for the flag itself rather than the imported target, so that its consumers need no
# find_package(OpenMP).
target_link_libraries(hrisk_checker PRIVATE $<BUILD_INTERFACE:OpenMP::OpenMP_CXX>
                                            $<INSTALL_INTERFACE:${OpenMP_CXX_FLAGS}>)
