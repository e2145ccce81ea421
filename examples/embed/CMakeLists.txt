# A program embedding Habanero through its installed CMake package:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=<Habanero's install prefix>
#   cmake --build build-embed && build-embed/embed
cmake_minimum_required(VERSION 3.25)
project(habanero_embed LANGUAGES CXX)
find_package(Habanero 0.1 REQUIRED)
add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE Habanero::habanero)
