hrisk_test(checker_test
  SOURCES next_test.cpp bounded_until_test.cpp until_test.cpp linear_solve_test.cpp rewards_test.cpp reward_reference_test.cpp check_test.cpp reference_test.cpp doc_examples_test.cpp collision_predictor_test.cpp predictor_abstraction_test.cpp differential_test.cpp
  LIBS hrisk_checker hrisk_lang hrisk_abstraction hrisk_models nlohmann_json::nlohmann_json)
