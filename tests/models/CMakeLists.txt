hrisk_test(models_test
  SOURCES dtmc_test.cpp prism_explicit_test.cpp prism_rewards_test.cpp storm_drn_test.cpp
    fuzz_regression_test.cpp reading_test.cpp
  LIBS hrisk_models)
