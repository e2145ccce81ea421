# Optics: the UV ring's ray-traced footprint and swept dose; the omnidirectional camera
# (rendering and perception). Uses OpenCV; knows nothing of ODE (docs/architecture.md, layers).
add_library(habanero_optics
  camera_floor.cpp
  camera_mirror.cpp
  camera_model.cpp
  camera_render.cpp
  camera_scene.cpp
  perception_blobs.cpp
  uv_dose.cpp
  uv_footprint.cpp
  uv_module.cpp
)
target_include_directories(habanero_optics PUBLIC ${PROJECT_SOURCE_DIR})
# SYSTEM: OpenCV 4.6's headers warn under C++20.
target_include_directories(habanero_optics SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# Only the modules used: linking all of OpenCV costs tens of ms of dynamic relocation at every
# start of the program (irace starts one per evaluation).
target_link_libraries(habanero_optics PUBLIC habanero_photochromic habanero_core opencv_core
                      opencv_imgproc)
