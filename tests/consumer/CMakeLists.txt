# A project that uses an installed gfo, as a user's controller would:
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B && B/consumer
# tests/consumer/consumer_test.sh builds gfo alone, installs it and runs this.
cmake_minimum_required(VERSION 3.20)
project(handsim_consumer LANGUAGES CXX)
# No language standard set here: handsim::gfo brings the one its headers need.

find_package(handsim 0.1 REQUIRED COMPONENTS gfo)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE handsim::gfo)
target_compile_definitions(consumer PRIVATE PACKAGE_VERSION="${handsim_VERSION}")
