# The photochromic floor: material model, exact kinetics, sparse field, appearance.
# Pure C++ and Eigen: no ODE, no OpenCV (docs/architecture.md, layers).
add_library(habanero_photochromic
  material.cpp
  kinetics.cpp
  field.cpp
)
target_include_directories(habanero_photochromic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_photochromic PUBLIC habanero_core)
