# AutoMoDe-Habanero's control software: behaviours and conditions (modules), probabilistic FSMs
# and their strings, controllers, EvoPheromone's network. It sees the robot through RM 4.1 only.
add_library(habanero_automode
  controller.cpp
  evopheromone.cpp
  fsm_spec.cpp
  fsm_string.cpp
  modules.cpp
)
target_include_directories(habanero_automode PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_automode PUBLIC habanero_rm41 habanero_core Eigen3::Eigen)
