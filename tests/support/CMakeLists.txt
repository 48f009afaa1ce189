hrisk_test(support_test SOURCES shared_data_test.cpp)
