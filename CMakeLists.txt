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
# The Python package (pybind11, Debian pybind11-dev): build/python/handsim.
option(HANDSIM_PYTHON "Build the Python module" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer (use with clang: CXX=clang++-14).
option(HANDSIM_SANITIZE "Build with ASan and UBSan" OFF)
option(HANDSIM_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
if(HANDSIM_FUZZ)
  # Coverage instrumentation in every library, so that the fuzzer is guided through them.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(HANDSIM_SANITIZE OR HANDSIM_FUZZ)
  # Line tables are what a sanitizer's report needs (function, file and line of each
  # frame, inlined ones too); full debug information costs the build a fifth more.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer
                      $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=address,undefined)
endif()

# Only the grasp-force library: Eigen is then the one dependency looked for.
option(HANDSIM_GFO_ONLY "Build and install only the gfo library" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
if(HANDSIM_PYTHON AND NOT HANDSIM_GFO_ONLY)
  # The libraries are linked into the module as well as into the executable. Position-
  # independent code alone keeps GCC from inlining a library's own global functions into
  # their callers (they could be interposed); nothing here is interposed.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

# The project's own code builds warning-free; -Werror keeps it so (HANDSIM_WERROR=OFF for
# a compiler newer than the one CI uses).
option(HANDSIM_WERROR "Treat the project's warnings as errors" ON)
set(HANDSIM_WARNINGS -Wall -Wextra -Wpedantic $<$<BOOL:${HANDSIM_WERROR}>:-Werror>)

# Eigen's headers take most of a source's compile time before its own code does; each
# target parses them once (and GoogleTest's, tests/CMakeLists.txt), not once per source.
# Clang only: GCC 12 loses the system-header status of what a precompiled header holds and
# warns inside the standard library (-Warray-bounds in std::string's operator+).
option(HANDSIM_PCH "Precompile Eigen's (and the tests' GoogleTest) headers per target (clang)" ON)
function(handsim_precompile target)
  if(HANDSIM_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    target_precompile_headers(${target} PRIVATE <Eigen/Dense> <Eigen/Geometry> ${ARGN})
  endif()
endfunction()

# One version number: this project() call. The CLI and the package config read it.
configure_file(tools/cmake/version.h.in ${PROJECT_BINARY_DIR}/generated/handsim/version.h @ONLY)

# Layers. Each layer's public headers are include/handsim/<layer>/; a target sees the
# headers of the layers it links and no others, through a per-layer include root in the
# build tree (a symbolic link to include/handsim/<layer>). tests/layers_test.py checks the
# #include lines against the same rules.
#   handsim_layer(NAME SOURCES ... [PUBLIC deps] [PRIVATE deps])
function(handsim_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(handsim_${name} ${L_SOURCES})
  add_library(handsim::${name} ALIAS handsim_${name})
  set_target_properties(handsim_${name} PROPERTIES EXPORT_NAME ${name})
  set(root ${PROJECT_BINARY_DIR}/layers/${name})
  file(MAKE_DIRECTORY ${root}/handsim)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/handsim/${name} ${root}/handsim/${name} SYMBOLIC)
  target_include_directories(handsim_${name} PUBLIC $<BUILD_INTERFACE:${root}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(handsim_${name} PRIVATE ${HANDSIM_WARNINGS})
  target_link_libraries(handsim_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
  handsim_precompile(handsim_${name})
endfunction()
include(GNUInstallDirs)

# gfo: grasp-force math. Eigen only, so a real hand's controller can link it alone.
handsim_layer(gfo
  SOURCES src/gfo/contact.cpp src/gfo/exact_solver.cpp src/gfo/exact_setup.cpp
          src/gfo/exact_kkt.cpp src/gfo/exact_iteration.cpp src/gfo/grasp_matrix.cpp
          src/gfo/margin.cpp src/gfo/problem_check.cpp src/gfo/sigma_solver.cpp
  PUBLIC Eigen3::Eigen)
target_include_directories(handsim_gfo PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_compile_features(handsim_gfo PUBLIC cxx_std_20)  # its headers use std::span
# The interior-point kernel is many tiny fixed-size products and solves, which -O3 unrolls.
set_source_files_properties(src/gfo/exact_solver.cpp src/gfo/exact_setup.cpp src/gfo/exact_kkt.cpp
  src/gfo/exact_iteration.cpp PROPERTIES COMPILE_OPTIONS "$<$<CONFIG:Release>:-O3>")

# cmake --install: gfo's headers, library and the package config (find_package(handsim
# COMPONENTS gfo), target handsim::gfo).
include(CMakePackageConfigHelpers)
install(TARGETS handsim_gfo EXPORT handsim-gfo-targets COMPONENT gfo)
install(DIRECTORY include/handsim/gfo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/handsim COMPONENT gfo)
install(FILES ${PROJECT_BINARY_DIR}/generated/handsim/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/handsim COMPONENT gfo)
set(HANDSIM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/handsim)
install(EXPORT handsim-gfo-targets NAMESPACE handsim:: DESTINATION ${HANDSIM_CMAKE_DIR} COMPONENT gfo)
configure_package_config_file(tools/cmake/handsim-config.cmake.in
  ${PROJECT_BINARY_DIR}/handsim-config.cmake INSTALL_DESTINATION ${HANDSIM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/handsim-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/handsim-config.cmake
        ${PROJECT_BINARY_DIR}/handsim-config-version.cmake DESTINATION ${HANDSIM_CMAKE_DIR}
        COMPONENT gfo)

if(HANDSIM_GFO_ONLY)
  return()
endif()

find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(PNG REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(RE2 REQUIRED IMPORTED_TARGET re2)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)  # hands from URDF files
find_package(Threads REQUIRED)

# model: what describes the hand, the object and the world, finger kinematics, and what a
# controller senses. Eigen only: shared by the simulator and the controllers.
handsim_layer(model
  SOURCES src/model/finger_kinematics.cpp src/model/hand_model.cpp src/model/link_clearance.cpp
    src/model/object_model.cpp
  PUBLIC Eigen3::Eigen)

# sim: the ODE world (bodies, joints, contacts, sensor readings).
handsim_layer(sim SOURCES src/sim/world.cpp src/sim/world_build.cpp src/sim/world_contacts.cpp PUBLIC handsim_model PRIVATE PkgConfig::ODE)

# render: scene description to pixels, off screen, and PNG. The drawing itself is a module
# (handsim_render_gl: OSMesa, and through it LLVM) that the layer loads when a program
# first renders, so that a headless run, `solve` or `--help` never maps GL.
handsim_layer(render
  SOURCES src/render/renderer.cpp
  PUBLIC Eigen3::Eigen PRIVATE PNG::PNG ${CMAKE_DL_LIBS})
add_library(handsim_render_gl MODULE src/render/gl_renderer.cpp src/render/gl_context.cpp)
set_target_properties(handsim_render_gl PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_include_directories(handsim_render_gl PRIVATE ${PROJECT_BINARY_DIR}/layers/render)
target_compile_options(handsim_render_gl PRIVATE ${HANDSIM_WARNINGS})
target_link_libraries(handsim_render_gl PRIVATE Eigen3::Eigen PkgConfig::OSMESA)
handsim_precompile(handsim_render_gl)
file(RELATIVE_PATH HANDSIM_RENDER_MODULE_RELATIVE ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/handsim)
target_compile_definitions(handsim_render PRIVATE
  HANDSIM_RENDER_MODULE_RELATIVE="${HANDSIM_RENDER_MODULE_RELATIVE}"
  HANDSIM_RENDER_MODULE_BUILD="$<TARGET_FILE:handsim_render_gl>")
# Whatever renders needs the module built.
add_dependencies(handsim_render handsim_render_gl)
install(TARGETS handsim_render_gl LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/handsim COMPONENT cli)

# control: controllers called once per control period. No ODE: they see the model layer.
handsim_layer(control
  SOURCES src/control/hold_press.cpp src/control/grasp_controller.cpp src/control/gait_planner.cpp
          src/control/grasp_monitor.cpp src/control/object_motion.cpp
          src/control/force_distribution.cpp src/control/finger_command.cpp
          src/control/finger_state.cpp src/control/grasp_model.cpp src/control/contact_placement.cpp
  PUBLIC handsim_model handsim_gfo)

# The 3D replay of report.html: src/scenario/replay/viewer.js and three.js, bundled by
# esbuild (both pinned by src/scenario/replay/package-lock.json, installed by
# tools/setup.sh with npm ci) and compiled in as a text that every run's page inlines.
option(HANDSIM_REPLAY "Build the 3D replay into report.html (needs Node.js and npm ci)" ON)
set(HANDSIM_REPLAY_DIR ${PROJECT_SOURCE_DIR}/src/scenario/replay)
set(HANDSIM_REPLAY_SOURCE ${PROJECT_BINARY_DIR}/generated/replay_script.cpp)
if(HANDSIM_REPLAY)
  find_program(HANDSIM_NODE node)
  if(NOT HANDSIM_NODE OR NOT EXISTS ${HANDSIM_REPLAY_DIR}/node_modules/esbuild/package.json
     OR NOT EXISTS ${HANDSIM_REPLAY_DIR}/node_modules/three/package.json)
    message(FATAL_ERROR "The 3D replay needs Node.js and the packages of "
      "src/scenario/replay/package-lock.json: run tools/setup.sh (or npm ci in "
      "src/scenario/replay), or configure with -DHANDSIM_REPLAY=OFF for pages without it.")
  endif()
  set(bundle ${PROJECT_BINARY_DIR}/generated/replay_bundle.js)
  add_custom_command(OUTPUT ${bundle}
    COMMAND ${HANDSIM_NODE} ${HANDSIM_REPLAY_DIR}/bundle.mjs ${bundle}
    DEPENDS ${HANDSIM_REPLAY_DIR}/viewer.js ${HANDSIM_REPLAY_DIR}/bundle.mjs
            ${HANDSIM_REPLAY_DIR}/package-lock.json
    COMMENT "Bundling the 3D replay (three.js and viewer.js)")
else()
  set(bundle "")
endif()
add_custom_command(OUTPUT ${HANDSIM_REPLAY_SOURCE}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${bundle} -DOUTPUT=${HANDSIM_REPLAY_SOURCE}
          -DSYMBOL=kReplayScript -P ${PROJECT_SOURCE_DIR}/tools/cmake/embed_text.cmake
  DEPENDS ${bundle} ${PROJECT_SOURCE_DIR}/tools/cmake/embed_text.cmake
  COMMENT "Embedding the 3D replay's script")

# One literal of the whole script: longer than ISO C++ asks compilers to support, not GCC's
# or clang's limit.
set_source_files_properties(${HANDSIM_REPLAY_SOURCE} PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)

# scenario: scenario and grasp files, the runner, its outputs and log comparison.
handsim_layer(scenario
  SOURCES src/scenario/yaml_reader.cpp src/scenario/fields.cpp src/scenario/grasp_file.cpp src/scenario/scene_file.cpp
    src/scenario/mesh_file.cpp src/scenario/urdf_hand.cpp src/scenario/bounded_read.cpp
          src/scenario/runner.cpp src/scenario/simulation_loop.cpp src/scenario/run_dir.cpp src/scenario/video.cpp src/scenario/frame_writer.cpp
          src/scenario/csv.cpp src/scenario/log_compare.cpp src/scenario/scene_view.cpp
          src/scenario/report.cpp src/scenario/criteria.cpp src/scenario/replay.cpp src/scenario/base64.cpp
          ${HANDSIM_REPLAY_SOURCE}
  PUBLIC handsim_gfo handsim_model handsim_sim handsim_control handsim_render
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json PkgConfig::RE2 PkgConfig::URDFDOM Threads::Threads)

# cli: the handsim executable. Its headers are private (src/cli/).
add_library(handsim_cli STATIC
  src/cli/solve_command.cpp src/cli/margin_command.cpp src/cli/run_command.cpp
  src/cli/compare_command.cpp src/cli/sweep_command.cpp src/cli/report_command.cpp
  src/cli/args.cpp)
target_compile_options(handsim_cli PRIVATE ${HANDSIM_WARNINGS})
target_link_libraries(handsim_cli PUBLIC handsim_scenario PRIVATE nlohmann_json::nlohmann_json)
handsim_precompile(handsim_cli)

add_executable(handsim src/cli/main.cpp)
target_compile_options(handsim PRIVATE ${HANDSIM_WARNINGS})
target_link_libraries(handsim PRIVATE handsim_cli)
install(TARGETS handsim COMPONENT cli)

if(HANDSIM_PYTHON)
  # Debian's interpreter, the one whose numpy, yaml and dask the package uses.
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The interpreter the module is built for")
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 REQUIRED CONFIG)
  set(HANDSIM_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/handsim)
  pybind11_add_module(handsim_python MODULE src/python/module.cpp src/python/gfo_bindings.cpp
                      src/python/run_bindings.cpp)
  set_target_properties(handsim_python PROPERTIES OUTPUT_NAME _core
                        LIBRARY_OUTPUT_DIRECTORY ${HANDSIM_PYTHON_DIR})
  target_compile_options(handsim_python PRIVATE ${HANDSIM_WARNINGS})
  target_link_libraries(handsim_python PRIVATE handsim_scenario)
  # The pure-Python part, copied beside the module (a change re-runs the copy).
  set(HANDSIM_PYTHON_SOURCES __init__.py screwing_report.py sweep.py _sweep_spec.py _sweep_point.py
      _sweep_results.py _sweep_page.py)
  foreach(f ${HANDSIM_PYTHON_SOURCES})
    configure_file(src/python/handsim/${f} ${HANDSIM_PYTHON_DIR}/${f} COPYONLY)
  endforeach()
  # cmake --install: into the interpreter's version-specific site directory under the
  # prefix, which Debian's python3 searches for /usr/local.
  set(HANDSIM_PYTHON_INSTALL_DIR
      ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
      CACHE PATH "Where cmake --install puts the handsim package, under the prefix")
  install(TARGETS handsim_python LIBRARY DESTINATION ${HANDSIM_PYTHON_INSTALL_DIR}/handsim
          COMPONENT python)
  list(TRANSFORM HANDSIM_PYTHON_SOURCES PREPEND src/python/handsim/)
  install(FILES ${HANDSIM_PYTHON_SOURCES} DESTINATION ${HANDSIM_PYTHON_INSTALL_DIR}/handsim
          COMPONENT python)
  # `handsim sweep` runs the package: where it is installed relative to the executable,
  # and where the build tree has it.
  file(RELATIVE_PATH HANDSIM_PYTHON_RELATIVE ${CMAKE_INSTALL_FULL_BINDIR}
       ${CMAKE_INSTALL_PREFIX}/${HANDSIM_PYTHON_INSTALL_DIR})
  target_compile_definitions(handsim_cli PRIVATE
    HANDSIM_PYTHON_RELATIVE="${HANDSIM_PYTHON_RELATIVE}"
    HANDSIM_PYTHON_BUILD="${PROJECT_BINARY_DIR}/python"
    HANDSIM_PYTHON_EXECUTABLE="${Python_EXECUTABLE}")
else()
  target_compile_definitions(handsim_cli PRIVATE HANDSIM_PYTHON_RELATIVE="" HANDSIM_PYTHON_BUILD=""
                             HANDSIM_PYTHON_EXECUTABLE="/usr/bin/python3")
endif()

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
