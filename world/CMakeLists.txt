add_library(habanero_world
  arena.cpp
  physics_model.cpp
  scenario.cpp
  argos_start.cpp
  world.cpp
)
target_include_directories(habanero_world PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_world PUBLIC habanero_core habanero_photochromic PkgConfig::ODE Threads::Threads)
