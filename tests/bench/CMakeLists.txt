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
