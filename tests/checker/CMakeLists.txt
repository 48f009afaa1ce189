hrisk_test(checker_test
  SOURCES next_test.cpp bounded_until_test.cpp until_test.cpp linear_solve_test.cpp rewards_test.cpp reward_reference_test.cpp check_test.cpp reference_test.cpp doc_examples_test.cpp
  LIBS hrisk_checker hrisk_lang hrisk_models nlohmann_json::nlohmann_json)
