# The missions: arenas, start regions, lights and objectives of models/missions/*.xml.
add_library(habanero_missions mission.cpp objective.cpp)
target_include_directories(habanero_missions PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_missions PUBLIC habanero_world habanero_core)
