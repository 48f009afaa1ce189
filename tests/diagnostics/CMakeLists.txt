hrisk_test(diagnostics_test
  SOURCES diagnostic_test.cpp
  LIBS hrisk_diagnostics hrisk_api hrisk_workcell hrisk_models)
