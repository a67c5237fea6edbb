find_package(GTest REQUIRED)
include(GoogleTest)

# Labels, for running a tier: unit (one layer, in process), e2e (the executable on files),
# oracle (against an independent solver), golden (against committed logs and images:
# exact to the compiler), install (gfo built alone and used by another project).
#   ctest -L unit      ctest -LE 'oracle|install'

# Every test's scratch files go to build/tests/scratch, not /tmp: TMPDIR is what gtest's
# TempDir(), Python's tempfile and pytest's tmp_path read. The scratch_dir test, which
# every other test requires (ctest runs it first, whatever tests are chosen), empties it,
# so a test run leaves nothing behind outside the build tree.
set(HANDSIM_SCRATCH ${CMAKE_CURRENT_BINARY_DIR}/scratch)
add_test(NAME scratch_dir COMMAND ${CMAKE_COMMAND} -DDIR=${HANDSIM_SCRATCH}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/scratch_dir.cmake)
set_tests_properties(scratch_dir PROPERTIES FIXTURES_SETUP scratch)
set(SCRATCH FIXTURES_REQUIRED scratch ENVIRONMENT TMPDIR=${HANDSIM_SCRATCH})

# The size rules over every source file (tests/sizes_test.py): files, functions, classes.
add_test(NAME sizes COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sizes_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(sizes PROPERTIES LABELS unit ${SCRATCH})

# The layer rules over every #include line (tests/layers_test.py).
add_test(NAME layers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.py ${PROJECT_SOURCE_DIR})
set_tests_properties(layers PROPERTIES LABELS unit ${SCRATCH})

# gfo configured with Eigen only, installed, and found by a separate project.
add_test(NAME gfo_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/consumer_test.sh
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/consumer-scratch)
set_tests_properties(gfo_consumer PROPERTIES LABELS install TIMEOUT 300 ${SCRATCH})

# One binary per layer; tests/<layer>/ mirrors src/<layer>/.
add_executable(gfo_test
  gfo/sigma_solver_test.cpp
  gfo/exact_solver_test.cpp
  gfo/grasp_matrix_test.cpp
  gfo/small_cholesky_test.cpp
  gfo/readme_example_test.cpp
  gfo/margin_test.cpp)
target_link_libraries(gfo_test PRIVATE handsim_gfo GTest::gtest_main)
target_compile_definitions(gfo_test PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(gfo_test PROPERTIES LABELS unit ${SCRATCH})

# Separate binary: it replaces global operator new to count allocations.
add_executable(gfo_alloc_test gfo/sigma_solver_alloc_test.cpp)
target_link_libraries(gfo_alloc_test PRIVATE handsim_gfo GTest::gtest_main)
target_include_directories(gfo_alloc_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(gfo_alloc_test PROPERTIES LABELS unit ${SCRATCH})

# Separate binary: it replaces malloc, which the sanitizers' runtime owns.
if(NOT HANDSIM_SANITIZE)
  add_executable(gfo_out_of_memory_test gfo/solver_out_of_memory_test.cpp)
  target_link_libraries(gfo_out_of_memory_test PRIVATE handsim_gfo GTest::gtest_main)
  gtest_discover_tests(gfo_out_of_memory_test PROPERTIES LABELS unit ${SCRATCH})
endif()

add_executable(scenario_test scenario/grasp_file_test.cpp scenario/csv_test.cpp
  scenario/yaml_reader_test.cpp scenario/fields_test.cpp scenario/mesh_file_test.cpp)
target_link_libraries(scenario_test PRIVATE handsim_scenario GTest::gtest_main yaml-cpp)
# The YAML reader and the field lists are private to the scenario layer.
target_include_directories(scenario_test PRIVATE ${PROJECT_SOURCE_DIR}/src/scenario)
target_compile_definitions(scenario_test PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(scenario_test PROPERTIES LABELS unit ${SCRATCH})

# End-to-end tests of the executable; they run it from the source tree. Extra arguments go
# to gtest_discover_tests.
function(handsim_cli_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE handsim_scenario GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
  target_compile_definitions(${name} PRIVATE
    HANDSIM_EXE="$<TARGET_FILE:handsim>" HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} handsim)
  gtest_discover_tests(${name} ${ARGN})
endfunction()

handsim_cli_test(cli_test cli/solve_cli_test.cpp PROPERTIES LABELS e2e ${SCRATCH})

# The argument reader of the CLI, in process (its header is private to src/cli/).
add_executable(args_test cli/args_test.cpp)
target_link_libraries(args_test PRIVATE handsim_cli GTest::gtest_main)
target_include_directories(args_test PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
gtest_discover_tests(args_test PROPERTIES LABELS unit ${SCRATCH})

# Control's units and controllers on made-up sensor readings and the paper's hand built in
# code (tests/support/paper_hand.h): no ODE, no YAML, no layer above control.
add_executable(control_test control/grasp_controller_test.cpp control/gait_planner_test.cpp
  control/grasp_monitor_test.cpp control/object_motion_test.cpp
  control/force_distribution_test.cpp control/finger_command_test.cpp
  control/finger_state_test.cpp control/grasp_model_test.cpp control/hold_press_test.cpp)
target_include_directories(control_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(control_test PRIVATE handsim_control GTest::gtest_main)
gtest_discover_tests(control_test PROPERTIES LABELS unit ${SCRATCH})

add_executable(model_test model/object_model_test.cpp model/hand_model_test.cpp
  model/link_clearance_test.cpp)
target_link_libraries(model_test PRIVATE handsim_model GTest::gtest_main)
gtest_discover_tests(model_test PROPERTIES LABELS unit ${SCRATCH})

add_executable(sim_test sim/world_test.cpp sim/contacts_test.cpp sim/friction_test.cpp)
target_link_libraries(sim_test PRIVATE handsim_scenario GTest::gtest_main)
target_include_directories(sim_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim)
target_compile_definitions(sim_test PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(sim_test PROPERTIES LABELS unit ${SCRATCH})

add_executable(scenario_run_test scenario/scene_file_test.cpp scenario/scene_file_hand_test.cpp
  scenario/scene_file_gait_test.cpp scenario/scene_file_contacts_test.cpp
  scenario/paper_hand_test.cpp
  scenario/runner_test.cpp
  scenario/scene_view_test.cpp scenario/report_test.cpp scenario/replay_test.cpp)
target_link_libraries(scenario_run_test PRIVATE handsim_scenario GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_include_directories(scenario_run_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim
                           ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(scenario_run_test PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(scenario_run_test PROPERTIES LABELS unit ${SCRATCH})

handsim_cli_test(run_cli_test cli/run_cli_test.cpp PROPERTIES LABELS e2e ${SCRATCH})

# The bad-input suite: every rejected file or command line, and runs that fail midway.
# A time limit: some of its inputs once made the loader loop for ever.
handsim_cli_test(bad_input_test cli/bad_input_test.cpp
  PROPERTIES LABELS e2e TIMEOUT 300 ${SCRATCH})

# What a run may write, replace and delete; compare on hostile logs; limits.
handsim_cli_test(safe_outputs_test cli/safe_outputs_test.cpp
  PROPERTIES LABELS e2e TIMEOUT 300 ${SCRATCH})

# The exact solver against CVXOPT (python3-cvxopt, installed by tools/setup.sh) on 240
# random grasps, feasible and infeasible.
add_test(NAME exact_vs_cvxopt
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/gfo/exact_oracle_test.py $<TARGET_FILE:handsim>)
set_tests_properties(exact_vs_cvxopt PROPERTIES LABELS oracle TIMEOUT 300 ${SCRATCH})

# The screwing task's criteria on the scene and its variants. Debian's interpreter: it has
# python3-yaml whatever python3 comes first on PATH.
add_test(NAME screwing_task
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scenario/screwing_test.py
          $<TARGET_FILE:handsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(screwing_task PROPERTIES LABELS e2e TIMEOUT 300 ${SCRATCH})

# report.html's 3D replay in headless Chromium (Debian chromium, from tools/setup.sh),
# driven through the DevTools protocol; skipped where Chromium is absent.
if(HANDSIM_REPLAY)
  set(sweep_index "")  # the sweep's index page needs the Python package
  if(HANDSIM_PYTHON)
    set(sweep_index --sweep-index)
  endif()
  add_test(NAME replay_browser
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scenario/replay_browser_test.py
            $<TARGET_FILE:handsim> ${PROJECT_SOURCE_DIR} ${sweep_index})
  set_tests_properties(replay_browser PROPERTIES LABELS e2e TIMEOUT 300 SKIP_RETURN_CODE 77
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;TMPDIR=${HANDSIM_SCRATCH}"
    FIXTURES_REQUIRED scratch)
endif()

# The shipped grasping runs against their golden logs (tests/golden/README.md: tolerance,
# regeneration): the paper's box, the other shapes, and the hands from URDF files.
foreach(scene screwing cylinder capsule cup gripper_cylinder allegro_cup allegro_sphere gaiting)
  add_test(NAME ${scene}_golden
    COMMAND ${PROJECT_SOURCE_DIR}/tests/golden/golden_test.sh $<TARGET_FILE:handsim>
      ${PROJECT_SOURCE_DIR} ${scene})
  set_tests_properties(${scene}_golden PROPERTIES LABELS golden TIMEOUT 300 ${SCRATCH})
endforeach()

# The behaviour lock (tests/lock/lock_test.py): every variant the tests run, byte for byte.
add_test(NAME behaviour_lock
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/lock/lock_test.py $<TARGET_FILE:handsim>
    ${PROJECT_SOURCE_DIR})
set_tests_properties(behaviour_lock PROPERTIES LABELS golden TIMEOUT 300 ${SCRATCH})

# The Python package (tests/python/, pytest from Debian python3-pytest), from the build
# tree: handsim.gfo, scenarios and runs, a force method in the loop, sweeps.
if(HANDSIM_PYTHON)
  foreach(suite gfo run sweep make_hand)
    add_test(NAME python_${suite}
      COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
              ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py
              --handsim $<TARGET_FILE:handsim> --source ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_${suite} PROPERTIES LABELS python TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;TMPDIR=${HANDSIM_SCRATCH}"
    FIXTURES_REQUIRED scratch)
  endforeach()
  # cmake --install puts the package where Debian's python3 finds it under a prefix.
  add_test(NAME python_install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/python/install_test.sh
           ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python-install-scratch)
  set_tests_properties(python_install PROPERTIES LABELS install TIMEOUT 300
                       ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;TMPDIR=${HANDSIM_SCRATCH}" FIXTURES_REQUIRED scratch)
endif()

# Start-up: GL is loaded by rendering runs only.
add_test(NAME gl_loading
  COMMAND ${PROJECT_SOURCE_DIR}/tests/cli/gl_loading_test.sh $<TARGET_FILE:handsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(gl_loading PROPERTIES LABELS e2e TIMEOUT 120 ${SCRATCH})

add_executable(render_test render/renderer_test.cpp)
target_link_libraries(render_test PRIVATE handsim_render PNG::PNG GTest::gtest_main)
gtest_discover_tests(render_test PROPERTIES LABELS unit ${SCRATCH})

add_executable(render_golden_test render/golden_image_test.cpp)
target_link_libraries(render_golden_test PRIVATE handsim_render PNG::PNG GTest::gtest_main)
target_compile_definitions(render_golden_test PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(render_golden_test PROPERTIES LABELS golden ${SCRATCH})

# Separate binary: it replaces global operator new to count allocations.
add_executable(step_alloc_test sim/world_alloc_test.cpp)
target_link_libraries(step_alloc_test PRIVATE handsim_scenario GTest::gtest_main)
target_include_directories(step_alloc_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim ${PROJECT_SOURCE_DIR}/tests
                           ${PROJECT_SOURCE_DIR}/src/scenario)
target_compile_definitions(step_alloc_test PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(step_alloc_test PROPERTIES LABELS unit ${SCRATCH})

# Every test program here parses GoogleTest and Eigen once (handsim_precompile()).
get_property(handsim_test_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
foreach(target ${handsim_test_targets})
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    handsim_precompile(${target} <gtest/gtest.h>)
  endif()
endforeach()
