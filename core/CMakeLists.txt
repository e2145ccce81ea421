add_library(habanero_core
  model.cpp
  random.cpp
  atomic_file.cpp
  simd.cpp
  allocator.cpp
)
target_include_directories(habanero_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_core PUBLIC tinyxml2::tinyxml2 Eigen3::Eigen PRIVATE Boost::headers)
target_compile_definitions(habanero_core PUBLIC
  HABANERO_MODELS_DIR="${HABANERO_MODELS_DIR}")
