# AutoMoDe-Habanero: RM 4.1, modules, probabilistic FSMs and their strings, missions.
add_library(habanero_automode
  abstract_sim.cpp
  evopheromone.cpp
  controller.cpp
  fsm_spec.cpp
  fsm_string.cpp
  iterated_race.cpp
  mission.cpp
  modules.cpp
  param_space.cpp
  physics_sim.cpp
  race_stats.cpp
  run.cpp
)
target_include_directories(habanero_automode PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_automode PUBLIC habanero_epuck habanero_world Eigen3::Eigen)
