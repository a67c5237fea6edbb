cmake_minimum_required(VERSION 3.20)
project(handsim VERSION 0.1.0 LANGUAGES CXX)

# Release by default: users and CI get an optimised, portable build (no -march=native).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HANDSIM_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(HANDSIM_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer (use with clang: CXX=clang++-14).
option(HANDSIM_SANITIZE "Build with ASan and UBSan" OFF)
option(HANDSIM_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
if(HANDSIM_FUZZ)
  # Coverage instrumentation in every library, so that the fuzzer is guided through them.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(HANDSIM_SANITIZE OR HANDSIM_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)

# gfo: grasp-force math. Eigen only, so a real hand's controller can link it alone.
add_library(handsim_gfo
  src/gfo/contact.cpp
  src/gfo/exact_solver.cpp
  src/gfo/grasp_matrix.cpp
  src/gfo/margin.cpp
  src/gfo/problem_check.cpp
  src/gfo/sigma_solver.cpp)
target_include_directories(handsim_gfo PUBLIC include)
# The interior-point kernel is many tiny fixed-size products and solves: -O3 unrolls them
# (about 25% fewer instructions per solve than -O2, measured with callgrind).
set_source_files_properties(src/gfo/exact_solver.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")
target_link_libraries(handsim_gfo PUBLIC Eigen3::Eigen)

# sim: the ODE world (bodies, joints, contacts, sensors) and finger kinematics.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
add_library(handsim_sim
  src/sim/finger_kinematics.cpp
  src/sim/hand_model.cpp
  src/sim/world.cpp)
target_include_directories(handsim_sim PUBLIC include)
target_link_libraries(handsim_sim PUBLIC Eigen3::Eigen PRIVATE PkgConfig::ODE)

# render: scene description to pixels, off screen (OSMesa), and PNG.
find_package(PNG REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
add_library(handsim_render src/render/renderer.cpp src/render/gl_context.cpp)
target_include_directories(handsim_render PUBLIC include)
target_link_libraries(handsim_render PUBLIC Eigen3::Eigen PRIVATE PkgConfig::OSMESA PNG::PNG)

# control: controllers called once per control period.
add_library(handsim_control src/control/hold_press.cpp src/control/grasp_controller.cpp)
target_include_directories(handsim_control PUBLIC include)
target_link_libraries(handsim_control PUBLIC handsim_sim handsim_gfo)

pkg_check_modules(RE2 REQUIRED IMPORTED_TARGET re2)
# scenario: YAML schema and loading (grasp files now; scenes later).
add_library(handsim_scenario
  src/scenario/yaml_reader.cpp
  src/scenario/grasp_file.cpp
  src/scenario/scene_file.cpp
  src/scenario/runner.cpp
  src/scenario/run_dir.cpp
  src/scenario/video.cpp
  src/scenario/csv.cpp
  src/scenario/log_compare.cpp
  src/scenario/scene_view.cpp)
target_include_directories(handsim_scenario PUBLIC include PRIVATE src)
target_link_libraries(handsim_scenario PUBLIC handsim_gfo handsim_sim handsim_control handsim_render yaml-cpp
                      PRIVATE nlohmann_json::nlohmann_json PkgConfig::RE2)

# cli: the handsim executable.
add_library(handsim_cli STATIC
  src/cli/solve_command.cpp
  src/cli/margin_command.cpp
  src/cli/run_command.cpp
  src/cli/compare_command.cpp
  src/cli/args.cpp)
target_include_directories(handsim_cli PUBLIC include src)
target_link_libraries(handsim_cli PUBLIC handsim_scenario nlohmann_json::nlohmann_json)

add_executable(handsim src/cli/main.cpp)
target_link_libraries(handsim PRIVATE handsim_cli)

if(HANDSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HANDSIM_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()
if(HANDSIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
