hrisk_test(workcell_test
  SOURCES robot_test.cpp occupancy_test.cpp scenario_test.cpp task_program_test.cpp environment_test.cpp robot_motion_test.cpp
    collision_predictor_test.cpp predictor_abstraction_test.cpp differential_test.cpp in_step_test.cpp
    in_step_tables_test.cpp calibration_test.cpp predictor_trace_test.cpp
  LIBS hrisk_workcell hrisk_checker hrisk_lang hrisk_abstraction hrisk_models nlohmann_json::nlohmann_json)
