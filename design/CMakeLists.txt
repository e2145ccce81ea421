# The design algorithms: Iterated F-race over the Habanero parameter space, its statistics
# (Friedman, Conover, Wilcoxon), EvoStick for EvoPheromone's networks, resumption by replay.
# They ask the caller for simulation runs in batches and never run one themselves.
add_library(habanero_design
  evostick.cpp
  iterated_race.cpp
  param_space.cpp
  race_stats.cpp
)
target_include_directories(habanero_design PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_design PUBLIC habanero_automode habanero_core
                      PRIVATE Boost::headers)
