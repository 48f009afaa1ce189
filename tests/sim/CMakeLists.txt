hrisk_test(sim_test
  SOURCES baselines_test.cpp matched_test.cpp operators_test.cpp study_test.cpp working_day_test.cpp
  LIBS hrisk_sim hrisk_workcell hrisk_abstraction hrisk_checker hrisk_models nlohmann_json::nlohmann_json)
