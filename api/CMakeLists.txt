# The library front end (include/habanero/habanero.h): one shared library, libhabanero.so,
# whose public header shows standard C++ types only; the layers below link into it privately.
add_library(habanero_api SHARED habanero.cpp)
set_target_properties(habanero_api PROPERTIES
  OUTPUT_NAME habanero
  EXPORT_NAME habanero
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
# The static layers inside export nothing: the library's symbols are the header's.
target_link_options(habanero_api PRIVATE "LINKER:--exclude-libs,ALL")
target_include_directories(habanero_api PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(habanero_api PUBLIC cxx_std_20)
target_link_libraries(habanero_api PRIVATE habanero_physics_app ${CMAKE_DL_LIBS})
target_compile_definitions(habanero_api PRIVATE HABANERO_VERSION="${PROJECT_VERSION}")
add_library(Habanero::habanero ALIAS habanero_api)
