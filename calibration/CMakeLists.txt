# Calibration: fits the photochromic floor and the e-puck's motion to recorded data with Ceres,
# writes model files the simulator loads and a report with plots (docs/calibration.md).
# Sits above the simulation layers: photochromic/ and robots/ know nothing of it.
find_package(Ceres 2 REQUIRED)
# (OpenCV is found by the root CMakeLists.txt.)

# The data tables (CSV reader, tracking logs) without Ceres or OpenCV: `habanero score` reads
# tracking logs too.
add_library(habanero_tables
  csv.cpp
  motion_data.cpp
)
target_include_directories(habanero_tables PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_tables PUBLIC habanero_core)

add_library(habanero_calibration
  command.cpp
  estimation.cpp
  fit_file.cpp
  fit_motion.cpp
  fit_photochromic.cpp
  floor_data.cpp
  plot.cpp
  report.cpp
  samples.cpp
)
target_include_directories(habanero_calibration PUBLIC ${PROJECT_SOURCE_DIR})
# SYSTEM: OpenCV 4.6's headers warn under C++20.
target_include_directories(habanero_calibration SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# habanero_optics: the UV LED model and point-source law for pwm + distance data;
# habanero_epuck: the robot model loader, to check the model file a motion fit writes.
target_link_libraries(habanero_calibration
  PUBLIC habanero_tables habanero_photochromic habanero_core Ceres::ceres nlohmann_json::nlohmann_json
  PRIVATE habanero_optics habanero_epuck opencv_core opencv_imgproc opencv_imgcodecs
          opencv_videoio Boost::headers)

# Regenerates the shipped sample data (models/data/, see models/data/README.md).
add_executable(habanero_make_samples tools/make_samples.cpp)
target_link_libraries(habanero_make_samples PRIVATE habanero_calibration)
