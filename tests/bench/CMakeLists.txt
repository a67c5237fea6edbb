find_package(benchmark REQUIRED)
add_executable(gfo_bench gfo_bench.cpp)
target_include_directories(gfo_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(gfo_bench PRIVATE handsim_gfo benchmark::benchmark_main)

add_executable(sim_bench sim_bench.cpp)
target_link_libraries(sim_bench PRIVATE handsim_scenario benchmark::benchmark_main)
target_compile_definitions(sim_bench PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(render_bench render_bench.cpp)
target_link_libraries(render_bench PRIVATE handsim_scenario benchmark::benchmark_main)
target_compile_definitions(render_bench PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# ODE against MuJoCo on the same model (Debian libmujoco-dev, needed by this benchmark
# alone). Found by header and library: Debian's mujocoConfig.cmake names an include
# directory (libqhull_r) that the package does not install.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  add_executable(physics_peer_bench physics_peer_bench.cpp)
  target_include_directories(physics_peer_bench SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_include_directories(physics_peer_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
  target_link_libraries(physics_peer_bench PRIVATE handsim_scenario ${MUJOCO_LIBRARY})
  target_compile_definitions(physics_peer_bench PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
else()
  message(STATUS "MuJoCo not found: no physics_peer_bench (tools/setup.sh installs libmujoco-dev)")
endif()
