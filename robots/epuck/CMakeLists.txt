# RM 4.1, the robot's control interface (rm41.h): what every profile fills and every controller
# reads.
add_library(habanero_rm41 rm41.cpp)
target_include_directories(habanero_rm41 PUBLIC ${PROJECT_SOURCE_DIR})

add_library(habanero_epuck
  epuck_model.cpp
  epuck.cpp
  swarm.cpp
)
target_include_directories(habanero_epuck PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_epuck PUBLIC habanero_rm41 habanero_world habanero_optics)
