# Simulated runs: the two fidelity profiles behind one interface (simulation.h) — physics (ODE
# e-pucks, photochromic floor, rendered camera) and abstract (the original ARGoS abstraction) —
# and the mission loop that runs controllers and observes the objective (run.h).
add_library(habanero_sim
  abstract_sim.cpp
  model_set.cpp
  physics_sim.cpp
  run.cpp
)
target_include_directories(habanero_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_sim PUBLIC habanero_automode habanero_missions habanero_epuck
                      habanero_world)
