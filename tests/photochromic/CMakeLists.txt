habanero_test(test_photochromic SOURCES test_photochromic.cpp LIBS habanero_photochromic
              LABELS photochromic)
