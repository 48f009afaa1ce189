# One GoogleTest binary per library target, mirroring the source folders.
set(HRISK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The read-only shared material")
set(HRISK_TEST_DEFINES
  HRISK_SHARED_DIR="${HRISK_SHARED_DIR}"
  HRISK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HRISK_BINARY="$<TARGET_FILE:hrisk>")

function(hrisk_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main hrisk_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ${HRISK_TEST_DEFINES})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(support)
add_subdirectory(diagnostics)
add_subdirectory(models)
add_subdirectory(checker)
add_subdirectory(properties)
add_subdirectory(lang)
add_subdirectory(abstraction)
add_subdirectory(workcell)
add_subdirectory(cli)
add_subdirectory(sim)
add_subdirectory(api)
if(HRISK_HAVE_PYTHON)
  add_subdirectory(python)  # pytest on the Python module (python/)
endif()

# The installed package, used from outside the tree by examples/embedding.
add_test(NAME embedding_example
         COMMAND ${PROJECT_SOURCE_DIR}/tests/embedding/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(embedding_example PROPERTIES TIMEOUT 600)
