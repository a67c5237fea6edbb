# libFuzzer targets (clang): cmake -DHANDSIM_FUZZ=ON with CXX=clang++-14; see tools/fuzz.sh.
set(HANDSIM_FUZZ_TARGETS grasp_file_fuzz solver_fuzz scenario_fuzz run_fuzz compare_fuzz set_fuzz
  mesh_fuzz urdf_fuzz)
foreach(target ${HANDSIM_FUZZ_TARGETS})
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE handsim_scenario nlohmann_json::nlohmann_json)
  target_compile_definitions(${target} PRIVATE HANDSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
# The mesh and URDF readers are private to the scenario layer.
target_include_directories(mesh_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src/scenario)
target_include_directories(urdf_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src/scenario)
