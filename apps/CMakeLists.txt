add_library(habanero_app
  design.cpp
  evaluate.cpp
  gap.cpp
  irace.cpp
  journal.cpp
  media.cpp
  mission_run.cpp
  validate.cpp
  mpi_backend.cpp
  plugin.cpp
  model_draws.cpp
  realities.cpp
  report.cpp
  score.cpp
  recording.cpp
  render.cpp
  replay.cpp
  simulate.cpp
  threads.cpp
)
target_include_directories(habanero_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_app PRIVATE ZLIB::ZLIB PkgConfig::LIBZIP)
target_link_libraries(habanero_app PUBLIC habanero_epuck habanero_automode habanero_sim habanero_design habanero_photochromic habanero_study habanero_tables nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS})
# MPI: a plug-in loaded when mpirun started the program (apps/mpi_plugin.cpp says why).
add_library(habanero_mpi MODULE mpi_plugin.cpp)
target_link_libraries(habanero_mpi PRIVATE MPI::MPI_CXX)
set_target_properties(habanero_mpi PROPERTIES PREFIX "lib")
target_compile_definitions(habanero_app PRIVATE HABANERO_MPI_PLUGIN="$<TARGET_FILE:habanero_mpi>")
add_dependencies(habanero_app habanero_mpi)
# Pictures and videos: a plug-in loaded on demand (apps/media_plugin.cpp says why).
add_library(habanero_media MODULE media_plugin.cpp)
target_link_libraries(habanero_media PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
target_include_directories(habanero_media SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
set_target_properties(habanero_media PROPERTIES PREFIX "lib")
target_compile_definitions(habanero_app PRIVATE
  HABANERO_MEDIA_PLUGIN="$<TARGET_FILE:habanero_media>")
add_dependencies(habanero_app habanero_media)

# `habanero serve`: the web server and the browser viewer's files, built into it.
set(web_files index.html app.js style.css)
list(TRANSFORM web_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/web/ OUTPUT_VARIABLE web_paths)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/web
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp -DFILES=index.html,app.js,style.css
          -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake
  DEPENDS ${web_paths} ${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake
  COMMENT "Building the browser viewer's files into habanero serve")
add_library(habanero_serve STATIC serve.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
target_link_libraries(habanero_serve PUBLIC habanero_app PRIVATE PkgConfig::HTTPLIB Threads::Threads)

add_executable(habanero main.cpp cli.cpp commands.cpp)
target_link_libraries(habanero PRIVATE habanero_app CLI11::CLI11)

# `habanero serve` runs this program (the web server's libraries stay out of `habanero`).
add_executable(habanero-serve serve_main.cpp)
target_link_libraries(habanero-serve PRIVATE habanero_serve CLI11::CLI11)
target_compile_definitions(habanero PRIVATE HABANERO_SERVE_BINARY="$<TARGET_FILE:habanero-serve>")
add_dependencies(habanero habanero-serve)

# `habanero calibrate` runs this program (Ceres and OpenCV's codecs stay out of `habanero`).
add_executable(habanero-calibrate calibrate_main.cpp)
target_link_libraries(habanero-calibrate PRIVATE habanero_calibration CLI11::CLI11)
target_compile_definitions(habanero PRIVATE
  HABANERO_CALIBRATE_BINARY="$<TARGET_FILE:habanero-calibrate>")
add_dependencies(habanero habanero-calibrate)
