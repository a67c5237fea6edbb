# Empties the tests' scratch directory (tests/CMakeLists.txt: HANDSIM_SCRATCH) at the start
# of a test run: cmake -DDIR=<dir> -P scratch_dir.cmake
if(NOT DIR)
  message(FATAL_ERROR "scratch_dir.cmake: give -DDIR=<directory>")
endif()
file(REMOVE_RECURSE "${DIR}")
file(MAKE_DIRECTORY "${DIR}")
