# Benchmarks: plain timed executables that print per-unit costs; not run as tests.
add_executable(bench_physics bench_physics.cpp)
target_link_libraries(bench_physics PRIVATE habanero_app)
add_executable(bench_uv bench_uv.cpp)
target_link_libraries(bench_uv PRIVATE habanero_optics)
add_executable(bench_camera bench_camera.cpp)
target_link_libraries(bench_camera PRIVATE habanero_optics opencv_imgcodecs)
add_executable(bench_swarm bench_swarm.cpp)
target_link_libraries(bench_swarm PRIVATE habanero_app)
