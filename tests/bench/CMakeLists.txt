find_package(benchmark REQUIRED)
add_executable(gfo_bench gfo_bench.cpp)
target_include_directories(gfo_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(gfo_bench PRIVATE handsim_gfo benchmark::benchmark_main)
