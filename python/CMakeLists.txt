# The Python binding: module `habanero` over the library front end (docs/library.md). Built into
# build/<preset>/python; PYTHONPATH=build/release/python python3 -c "import habanero".
# NO_EXTRAS: no link-time optimisation (the rest of the build has none either).
pybind11_add_module(habanero_python NO_EXTRAS habanero_module.cpp)
set_target_properties(habanero_python PROPERTIES
  OUTPUT_NAME habanero
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(habanero_python PRIVATE habanero_api)
