add_executable(test_photochromic test_photochromic.cpp)
target_link_libraries(test_photochromic PRIVATE habanero_photochromic GTest::gmock
                      GTest::gtest_main)
gtest_discover_tests(test_photochromic)
