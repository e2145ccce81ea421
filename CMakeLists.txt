cmake_minimum_required(VERSION 3.25)
project(habanero VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HABANERO_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(HABANERO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HABANERO_BUILD_BENCH "Build the benchmarks" ON)

# Determinism: no fused multiply-add contraction, so results do not depend on the compiler's
# choice of instruction (Box2D v3 does the same).
add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                    -ffp-contract=off)
# GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-restrict)
endif()
if(HABANERO_SANITIZE)
  # Any UBSan report fails the run (by default it prints and goes on).
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tinyxml2 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)

# Where the shipped model files live; the command line can point elsewhere with --models.
set(HABANERO_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")

add_subdirectory(core)
add_subdirectory(photochromic)
add_subdirectory(optics)
add_subdirectory(world)
add_subdirectory(robots/epuck)
add_subdirectory(automode)
add_subdirectory(calibration)
add_subdirectory(study)
add_subdirectory(apps)

if(HABANERO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(HABANERO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
