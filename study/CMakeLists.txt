# Reality-gap studies: perturbation files and their draws (docs/perturbations.md); the
# statistics and figures of their reports (box plots, Friedman ranks).
add_library(habanero_study
  perturbation.cpp
  plots.cpp
  statistics.cpp
)
target_include_directories(habanero_study PUBLIC ${PROJECT_SOURCE_DIR})
# SYSTEM: OpenCV 4.6's headers warn under C++20.
target_include_directories(habanero_study SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# habanero_design for design/race_stats.h (the Friedman test and Conover's post-hoc).
target_link_libraries(habanero_study PUBLIC habanero_core habanero_design nlohmann_json::nlohmann_json opencv_core
                      opencv_imgproc)
