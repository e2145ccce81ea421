add_library(habanero_epuck
  epuck_model.cpp
  epuck.cpp
  swarm.cpp
)
target_include_directories(habanero_epuck PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_epuck PUBLIC habanero_world habanero_optics)
