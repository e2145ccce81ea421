# The program's commands. What needs ODE or OpenCV (the physics profile, pictures, replays,
# reports) is in habanero_physics_app below, which the program reaches through the physics
# plug-in (apps/physics_plugin.h); recordings' ZIP archives go through the ZIP plug-in.
add_library(habanero_app
  design.cpp
  evaluate.cpp
  gap.cpp
  irace.cpp
  journal.cpp
  mission_run.cpp
  validate.cpp
  mpi_backend.cpp
  physics_plugin.cpp
  plugin.cpp
  model_draws.cpp
  realities.cpp
  score.cpp
  recording.cpp
  simulate.cpp
  threads.cpp
)
target_include_directories(habanero_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(habanero_app PUBLIC habanero_epuck habanero_automode habanero_sim habanero_design habanero_photochromic habanero_study habanero_tables nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS})

# The physics plug-in's code (apps/physics_plugin.h): linked into the plug-in, and directly
# into the programs that need it anyway (the web server, the library front end).
add_library(habanero_physics_app STATIC
  media.cpp
  physics_linked.cpp
  render.cpp
  replay.cpp
  report.cpp
  run_pictures.cpp
)
target_link_libraries(habanero_physics_app PUBLIC habanero_app habanero_study opencv_core
                      opencv_imgproc PRIVATE ZLIB::ZLIB)
target_include_directories(habanero_physics_app SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
add_library(habanero_physics MODULE physics_module.cpp)
target_link_libraries(habanero_physics PRIVATE habanero_physics_app)
# The plug-in carries the layers it uses, but where the program has a function or object of
# its own (it exports its symbols, ENABLE_EXPORTS below), the plug-in binds to the program's:
# one set of state for the process (the temporary files a signal removes, the SIMD choice).
set_target_properties(habanero_physics PROPERTIES PREFIX "lib")
target_compile_definitions(habanero_app PRIVATE
  HABANERO_PHYSICS_PLUGIN="$<TARGET_FILE:habanero_physics>")
# Recordings' ZIP archives: a plug-in loaded on demand (apps/zip_plugin.cpp says why).
add_library(habanero_zip MODULE zip_plugin.cpp)
target_link_libraries(habanero_zip PRIVATE PkgConfig::LIBZIP)
set_target_properties(habanero_zip PROPERTIES PREFIX "lib")
target_compile_definitions(habanero_app PRIVATE HABANERO_ZIP_PLUGIN="$<TARGET_FILE:habanero_zip>")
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
target_compile_definitions(habanero_physics_app PRIVATE
  HABANERO_MEDIA_PLUGIN="$<TARGET_FILE:habanero_media>")
add_dependencies(habanero_physics_app habanero_media)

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
target_link_libraries(habanero_serve PUBLIC habanero_physics_app PRIVATE PkgConfig::HTTPLIB Threads::Threads)

add_executable(habanero main.cpp cli.cpp commands.cpp)
if(HABANERO_SANITIZE)
  target_sources(habanero PRIVATE asan_options.cpp)
endif()
target_link_libraries(habanero PRIVATE habanero_app CLI11::CLI11)
# Only the shared libraries the program's own code calls: ODE, OpenCV and libzip are the
# plug-ins' (test HabaneroStart.NoPhysicsLibrariesAtStart checks it).
target_link_options(habanero PRIVATE "LINKER:--as-needed")
set_target_properties(habanero PROPERTIES ENABLE_EXPORTS ON)
# Programs that link habanero_app load the plug-ins: they are built with them.
add_dependencies(habanero habanero_physics habanero_zip)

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
