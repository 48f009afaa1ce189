# Boost.Spirit X3 stays private to this target: no X3 type appears in a public header.
add_library(hrisk_lang
  grammar.cpp
  parse.cpp
  check.cpp
  constants.cpp
  const_overrides.cpp
)
target_include_directories(hrisk_lang PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/hrisk>)
target_link_libraries(hrisk_lang PUBLIC hrisk_properties PRIVATE $<BUILD_INTERFACE:Boost::headers> $<BUILD_INTERFACE:hrisk_warnings>)
