# libFuzzer harnesses, one per reader (docs/reliability.md; run them with scripts/fuzz.sh).
# Configured with HRISK_FUZZ=ON (clang only, top-level CMakeLists.txt), normally in build-san
# together with HRISK_SANITIZE=address,undefined.

# Coverage instrumentation for the libraries the harnesses read through (the tests and the
# other executables linking them need no libFuzzer: the sanitizer runtimes provide the hooks).
foreach(lib hrisk_base hrisk_diagnostics hrisk_properties hrisk_lang hrisk_models hrisk_checker hrisk_workcell
            hrisk_abstraction hrisk_api)
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endforeach()

set(HRISK_FUZZ_HARNESSES
  prism_tra:hrisk_models
  prism_lab:hrisk_models
  prism_sta:hrisk_models
  prism_rewards:hrisk_models
  storm_drn:hrisk_models
  property:hrisk_lang,hrisk_checker
  const:hrisk_lang
  scenario:hrisk_workcell
  motion_model:hrisk_abstraction
  abstraction:hrisk_abstraction,hrisk_workcell
  monitor:hrisk_workcell
  monitor_ids:hrisk_workcell)

foreach(entry ${HRISK_FUZZ_HARNESSES})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 libs)
  string(REPLACE "," ";" libs ${libs})
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE ${libs} hrisk_warnings)
endforeach()
