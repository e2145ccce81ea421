add_library(habanero_app
  evaluate.cpp
  mission_run.cpp
  model_set.cpp
  render.cpp
  simulate.cpp
)
target_include_directories(habanero_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_app PUBLIC habanero_epuck habanero_automode habanero_photochromic nlohmann_json::nlohmann_json
                      opencv_videoio)

add_executable(habanero main.cpp)
target_link_libraries(habanero PRIVATE habanero_app CLI11::CLI11)
