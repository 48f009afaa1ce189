# The Python module `hrisk` (docs/python.md): the extension hrisk._hrisk (pybind11) and the
# package around it, built into build/python/hrisk so that `PYTHONPATH=build/python python3`
# imports it; installed under HRISK_PYTHON_INSTALL_DIR (relative to the prefix).
# NO_EXTRAS: no link-time optimisation (minutes of linking the libraries for little) and no strip.
pybind11_add_module(hrisk_python MODULE NO_EXTRAS module.cpp cell.cpp)
set_target_properties(hrisk_python PROPERTIES OUTPUT_NAME _hrisk
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/hrisk)
target_include_directories(hrisk_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(hrisk_python PRIVATE hrisk_api hrisk_abstraction hrisk_base fmt::fmt
                      hrisk_warnings)
# The package's pure-Python files beside the extension (copied again when they change).
foreach(f __init__.py __init__.pyi py.typed)
  configure_file(hrisk/${f} ${PROJECT_BINARY_DIR}/python/hrisk/${f} COPYONLY)
endforeach()

set(HRISK_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages"
    CACHE PATH "Where the Python package hrisk is installed, relative to the prefix")
install(TARGETS hrisk_python LIBRARY DESTINATION ${HRISK_PYTHON_INSTALL_DIR}/hrisk)
install(FILES hrisk/__init__.py hrisk/__init__.pyi hrisk/py.typed
        DESTINATION ${HRISK_PYTHON_INSTALL_DIR}/hrisk)
