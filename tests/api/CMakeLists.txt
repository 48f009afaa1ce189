hrisk_test(api_test
  SOURCES monitor_test.cpp facade_test.cpp cell_test.cpp
  LIBS hrisk_api hrisk_workcell hrisk_checker hrisk_models)
