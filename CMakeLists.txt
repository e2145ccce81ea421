cmake_minimum_required(VERSION 3.25)
project(habanero VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# The layers are static libraries linked into the programs and into the shared library of the
# front end (api/), so they are compiled position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HABANERO_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(HABANERO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HABANERO_BUILD_BENCH "Build the benchmarks" ON)
# A sanitized module would need the sanitizer runtime preloaded into Python: off there.
if(HABANERO_SANITIZE)
  option(HABANERO_BUILD_PYTHON "Build the Python binding (pybind11)" OFF)
else()
  option(HABANERO_BUILD_PYTHON "Build the Python binding (pybind11)" ON)
endif()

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
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)  # run recordings (ZIP archives)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)  # habanero serve
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Math's distributions

# Where the shipped model files live; the command line can point elsewhere with --models.
set(HABANERO_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")

add_subdirectory(core)
add_subdirectory(photochromic)
add_subdirectory(optics)
add_subdirectory(world)
add_subdirectory(robots/epuck)
add_subdirectory(automode)
add_subdirectory(missions)
add_subdirectory(sim)
add_subdirectory(design)
add_subdirectory(calibration)
add_subdirectory(study)
add_subdirectory(apps)
add_subdirectory(api)
if(HABANERO_BUILD_PYTHON)
  # Debian's interpreter, which python3-numpy and python3-pytest install into (a python3 of
  # pyenv or a virtualenv earlier in PATH would lack them); -DPython3_EXECUTABLE=... chooses
  # another.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  add_subdirectory(python)
endif()

# Installation: the front end's library and header, its CMake package (find_package(Habanero),
# target Habanero::habanero) and the shipped models, which the library finds beside itself
# (share/habanero/models). docs/library.md.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS habanero_api EXPORT HabaneroTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/habanero DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/habanero/models)
install(EXPORT HabaneroTargets NAMESPACE Habanero::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Habanero)
configure_package_config_file(cmake/HabaneroConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/HabaneroConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Habanero)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/HabaneroConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/HabaneroConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/HabaneroConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Habanero)

if(HABANERO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(HABANERO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
