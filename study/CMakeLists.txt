# Reality-gap studies: perturbation files and their draws (docs/perturbations.md).
add_library(habanero_study
  perturbation.cpp
)
target_include_directories(habanero_study PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_study PUBLIC habanero_core)
