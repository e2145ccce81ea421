# Calibration tests. The fast suite runs in a few seconds; the statistical coverage tests
# (50 random ground truths per fit) are labelled "slow": ctest -L slow runs them, -LE slow
# leaves them out. Every test here also carries the directory's label "calibration".
set_property(DIRECTORY PROPERTY LABELS calibration)
habanero_test(test_calibration
              SOURCES test_data.cpp test_fit_photochromic.cpp test_fit_motion.cpp
                      test_command.cpp test_samples.cpp synthetic.cpp
              LIBS habanero_calibration habanero_epuck opencv_videoio opencv_imgproc
              LABELS calibration)
habanero_test(test_calibration_statistics
              SOURCES test_statistics.cpp synthetic.cpp
              LIBS habanero_calibration
              LABELS slow)
