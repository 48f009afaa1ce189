# The Python module's tests (pytest), one CTest test per file, run by Debian's interpreter on the
# module in build/python and the hrisk binary of this build.
foreach(name checker cell fit scripts)
  add_test(NAME python_${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(python_${name} PROPERTIES
    TIMEOUT 300
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python;HRISK_BINARY=$<TARGET_FILE:hrisk>;HRISK_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

# The tour of docs/python.md (examples/python_tour.py), short: fit, abstract, check, decide,
# simulate and the calibration curve, into a folder of the build.
add_test(NAME python_tour
         COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python_tour.py --quick
                 --out ${CMAKE_CURRENT_BINARY_DIR}/tour --hrisk $<TARGET_FILE:hrisk>)
set_tests_properties(python_tour PROPERTIES
  TIMEOUT 300
  ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${PROJECT_BINARY_DIR}/python")
