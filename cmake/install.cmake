# Installation: libraries, public headers (never the detail/ ones, never Boost), a CMake package
# with namespaced targets hrisk::models, hrisk::properties, hrisk::lang, hrisk::checker,
# hrisk::abstraction, hrisk::api, hrisk::sim (the working-day study), a version file, and a
# pkg-config file.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(HRISK_LIBRARIES hrisk_base hrisk_diagnostics hrisk_properties hrisk_lang hrisk_models hrisk_checker hrisk_workcell hrisk_api hrisk_sim)
if(TARGET hrisk_abstraction)
  list(APPEND HRISK_LIBRARIES hrisk_abstraction)
endif()
foreach(lib IN LISTS HRISK_LIBRARIES)
  string(REPLACE "hrisk_" "" short ${lib})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${short} OUTPUT_NAME ${lib}
                                          VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  add_library(hrisk::${short} ALIAS ${lib})
endforeach()

install(TARGETS ${HRISK_LIBRARIES} hrisk_umfpack EXPORT hriskTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS hrisk RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

foreach(dir base diagnostics models properties lang checker abstraction workcell api sim)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hrisk/${dir}
          FILES_MATCHING PATTERN "*.hpp"
          PATTERN "detail" EXCLUDE)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/hrisk/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hrisk/hrisk)

install(EXPORT hriskTargets NAMESPACE hrisk:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hrisk)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/hriskConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/hriskConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hrisk)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hriskConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hriskConfig.cmake ${PROJECT_BINARY_DIR}/hriskConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hrisk)

# The pkg-config file names the prefix it is installed to, which `cmake --install --prefix X`
# chooses after configuring: it is written at install time, when CMAKE_INSTALL_PREFIX is X
# (straight to its destination, so two installs from one build folder never share a file).
foreach(kind LIBDIR INCLUDEDIR)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_${kind}}")
    set(HRISK_PC_${kind} "${CMAKE_INSTALL_${kind}}")
    set(HRISK_PC_${kind}_DEST "${CMAKE_INSTALL_${kind}}")
  else()
    set(HRISK_PC_${kind} "\${prefix}/${CMAKE_INSTALL_${kind}}")
    set(HRISK_PC_${kind}_DEST "\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_${kind}}")
  endif()
endforeach()
set(hrisk_pc_code [=[
  set(HRISK_PC_LIBDIR [[@HRISK_PC_LIBDIR@]])
  set(HRISK_PC_INCLUDEDIR [[@HRISK_PC_INCLUDEDIR@]])
  set(PROJECT_VERSION [[@PROJECT_VERSION@]])
  set(hrisk_pc "$ENV{DESTDIR}@HRISK_PC_LIBDIR_DEST@/pkgconfig/hrisk.pc")
  message(STATUS "Installing: ${hrisk_pc}")
  configure_file([[@PROJECT_SOURCE_DIR@/cmake/hrisk.pc.in]] "${hrisk_pc}" @ONLY)
  list(APPEND CMAKE_INSTALL_MANIFEST_FILES "${hrisk_pc}")
]=])
string(CONFIGURE "${hrisk_pc_code}" hrisk_pc_code @ONLY)
install(CODE "${hrisk_pc_code}")
