hrisk_test(models_test
  SOURCES dtmc_test.cpp prism_explicit_test.cpp prism_rewards_test.cpp storm_drn_test.cpp
    fuzz_regression_test.cpp
  LIBS hrisk_models)
hrisk_test(robot_test
  SOURCES robot_test.cpp occupancy_test.cpp scenario_test.cpp task_program_test.cpp environment_test.cpp robot_motion_test.cpp
  LIBS hrisk_models)
