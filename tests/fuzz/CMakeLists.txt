# libFuzzer targets (clang): cmake -DHANDSIM_FUZZ=ON with CXX=clang++-14; see tools/fuzz.sh.
foreach(target grasp_file_fuzz solver_fuzz scenario_fuzz)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE handsim_scenario)
endforeach()
